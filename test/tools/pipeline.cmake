# medskel_pipeline end to end: outputs, report, configuration errors, batch with a failing
# item, skipping of complete items, shards.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/meshes)
macro(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
endmacro()
macro(expect)
  if(NOT (${ARGN}))
    message(FATAL_ERROR "expectation failed: ${ARGN}\nrc=${rc}\nstdout=${out}\nstderr=${err}")
  endif()
endmacro()

run(${MAKE_SHAPE} ellipsoid ${WORK}/meshes/ellipsoid.ply --resolution 3)
run(${MAKE_SHAPE} torus ${WORK}/meshes/torus.off --resolution 6)
file(WRITE ${WORK}/meshes/broken.off "OFF\n3 1 0\n0 0 0\n1 0 0\n")

# One mesh: every output, and a report with the input's statistics and the graph's cycles.
run(${PIPELINE} ${WORK}/meshes/torus.off ${WORK}/single --no-render --quiet)
expect(rc EQUAL 0)
foreach(f surface.ply medial_points.ply surface_skeleton.ply curve_skeleton_mesh.ply curve_skeleton.ply report.json)
  expect(EXISTS ${WORK}/single/${f})
endforeach()
file(READ ${WORK}/single/report.json report)
string(FIND "${report}" "\"genus\": 1" has_genus)
string(FIND "${report}" "\"graph_cycles\": 1" has_cycles)
string(FIND "${report}" "\"peak_rss_mib\"" has_memory)
expect(NOT has_genus EQUAL -1 AND NOT has_cycles EQUAL -1 AND NOT has_memory EQUAL -1)

# Configuration errors stop before any work: non-zero, one line, nothing written.
file(WRITE ${WORK}/bad.yaml "curve:\n  node_spacing: 0.01\n  nodespacing: 2\n")
run(${PIPELINE} ${WORK}/meshes/torus.off ${WORK}/badconfig --config ${WORK}/bad.yaml)
expect(NOT rc EQUAL 0)
string(FIND "${err}" "bad.yaml:3: unknown key 'curve.nodespacing'" named)
expect(NOT named EQUAL -1)
expect(NOT EXISTS ${WORK}/badconfig)
run(${PIPELINE} ${WORK}/meshes/torus.off ${WORK}/badset --set curve.max_iterations=-3)
expect(NOT rc EQUAL 0)
string(FIND "${err}" "curve.max_iterations = -3 is out of range" named)
expect(NOT named EQUAL -1)
expect(NOT EXISTS ${WORK}/badset)

# Batch over a folder: continues past the broken mesh, exits 1, summary has a row each.
run(${PIPELINE} --batch ${WORK}/meshes ${WORK}/batch --no-render --quiet)
expect(rc EQUAL 1)
file(STRINGS ${WORK}/batch/summary.csv rows)
list(LENGTH rows n)
expect(n EQUAL 4)
list(GET rows 1 broken)
list(GET rows 2 ellipsoid)
list(GET rows 3 torus)
string(FIND "${broken}" ",failed," f1)
string(FIND "${broken}" "ends inside" f2)
string(FIND "${ellipsoid}" ",ok,," f3)
string(FIND "${torus}" ",ok,," f4)
expect(NOT f1 EQUAL -1 AND NOT f2 EQUAL -1 AND NOT f3 EQUAL -1 AND NOT f4 EQUAL -1)
# Re-running skips the complete items; --force redoes them.
run(${PIPELINE} --batch ${WORK}/meshes ${WORK}/batch --no-render --quiet)
string(FIND "${out}" "2 skipped" skipped)
expect(NOT skipped EQUAL -1)
run(${PIPELINE} --batch ${WORK}/meshes ${WORK}/batch --no-render --quiet --force)
string(FIND "${out}" "3 run" forced)
expect(NOT forced EQUAL -1)

# Shards: 1/2 and 2/2 of a manifest are disjoint and together complete.
file(WRITE ${WORK}/manifest.yaml "- meshes/ellipsoid.ply\n- input: meshes/torus.off\n  set:\n    curve.node_spacing: 0.02\n")
run(${PIPELINE} --batch ${WORK}/manifest.yaml ${WORK}/sharded --shard 1/2 --no-render --quiet)
expect(rc EQUAL 0)
expect(EXISTS ${WORK}/sharded/ellipsoid/report.json AND NOT EXISTS ${WORK}/sharded/torus)
run(${PIPELINE} --batch ${WORK}/manifest.yaml ${WORK}/sharded --shard 2/2 --no-render --quiet)
expect(rc EQUAL 0)
expect(EXISTS ${WORK}/sharded/torus/report.json)
file(READ ${WORK}/sharded/torus/report.json report)
string(FIND "${report}" "\"node_spacing\": 0.02" override)
expect(NOT override EQUAL -1)
file(STRINGS ${WORK}/sharded/summary.csv rows)
list(GET rows 1 r1)
list(GET rows 2 r2)
string(FIND "${r1}" ",ok," ok1)
string(FIND "${r2}" ",ok," ok2)
expect(NOT ok1 EQUAL -1 AND NOT ok2 EQUAL -1)
run(${PIPELINE} --batch ${WORK}/manifest.yaml ${WORK}/sharded --shard 3/2)
expect(rc EQUAL 2)

# ---- Hostile inputs and unlucky runs (issue 15).

# Batch folder names stay inside OUT_ROOT: stems "..", "" and "." once wrote into OUT_ROOT's
# parent or into OUT_ROOT itself; equal stems from two folders get distinct folders.
file(MAKE_DIRECTORY ${WORK}/dots ${WORK}/other ${WORK}/dots_out/inner)
file(COPY_FILE ${WORK}/meshes/torus.off ${WORK}/dots/...off)
file(COPY_FILE ${WORK}/meshes/torus.off ${WORK}/dots/.off)
file(COPY_FILE ${WORK}/meshes/torus.off ${WORK}/dots/..off)
file(COPY_FILE ${WORK}/meshes/torus.off ${WORK}/other/torus.off)
file(WRITE ${WORK}/dots/manifest.yaml "- ...off\n- .off\n- ..off\n- ../meshes/torus.off\n- ../other/torus.off\n")
run(${PIPELINE} --batch ${WORK}/dots/manifest.yaml ${WORK}/dots_out/inner --no-render --quiet)
expect(rc EQUAL 0)
expect(NOT EXISTS ${WORK}/dots_out/report.json AND NOT EXISTS ${WORK}/dots_out/inner/report.json)
foreach(folder _.. _ _. torus torus-2)
  expect(EXISTS ${WORK}/dots_out/inner/${folder}/report.json)
endforeach()
file(STRINGS ${WORK}/dots_out/inner/summary.csv rows)
list(LENGTH rows n)
expect(n EQUAL 6)

# A re-run into a used folder: the previous run's report.json is gone before anything new is
# written, so a run that fails while saving (here: an output name taken by a non-empty folder,
# as a full disk would) never leaves the old report vouching for a mix of files.
file(MAKE_DIRECTORY ${WORK}/reuse)
run(${PIPELINE} ${WORK}/meshes/torus.off ${WORK}/reuse --no-render --quiet)
expect(rc EQUAL 0 AND EXISTS ${WORK}/reuse/report.json)
file(WRITE ${WORK}/reuse/surface_skeleton.png "stale picture")
file(WRITE ${WORK}/reuse/curve_skeleton.ply.tmp4242 "killed run")
run(${PIPELINE} ${WORK}/meshes/torus.off ${WORK}/reuse --no-render --quiet)
expect(rc EQUAL 0 AND EXISTS ${WORK}/reuse/report.json)
expect(NOT EXISTS ${WORK}/reuse/surface_skeleton.png AND NOT EXISTS ${WORK}/reuse/curve_skeleton.ply.tmp4242)
file(REMOVE ${WORK}/reuse/curve_skeleton.ply)
file(MAKE_DIRECTORY ${WORK}/reuse/curve_skeleton.ply/blocker)
run(${PIPELINE} ${WORK}/meshes/torus.off ${WORK}/reuse --no-render --quiet)
expect(NOT rc EQUAL 0 AND NOT EXISTS ${WORK}/reuse/report.json)
string(FIND "${err}" "${WORK}/reuse/curve_skeleton.ply" named)
expect(NOT named EQUAL -1)

# A stage that fails leaves no output folder behind.
file(WRITE ${WORK}/triangle.off "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
run(${PIPELINE} ${WORK}/triangle.off ${WORK}/failed_stage --no-render --quiet)
expect(NOT rc EQUAL 0 AND NOT EXISTS ${WORK}/failed_stage)

# --force on an item that now fails keeps none of its old outputs beside error.txt.
file(MAKE_DIRECTORY ${WORK}/forced)
file(COPY_FILE ${WORK}/meshes/torus.off ${WORK}/forced/item.off)
run(${PIPELINE} --batch ${WORK}/forced ${WORK}/forced_out --no-render --quiet)
expect(rc EQUAL 0 AND EXISTS ${WORK}/forced_out/item/curve_skeleton.ply)
file(WRITE ${WORK}/forced/item.off "OFF\n3 1 0\n0 0 0\n")
run(${PIPELINE} --batch ${WORK}/forced ${WORK}/forced_out --no-render --quiet --force)
expect(rc EQUAL 1 AND EXISTS ${WORK}/forced_out/item/error.txt)
file(GLOB left ${WORK}/forced_out/item/*.ply ${WORK}/forced_out/item/report.json)
list(LENGTH left n_left)
expect(n_left EQUAL 0)

# Blocking inputs: a FIFO as the mesh, the configuration or the manifest; /dev/zero behind a
# .ply name. Each is one line naming the path, at once.
execute_process(COMMAND mkfifo ${WORK}/fifo.ply ${WORK}/fifo.yaml)
foreach(args "${WORK}/fifo.ply;${WORK}/fifo_out" "${WORK}/meshes/torus.off;${WORK}/fifo_out;--config;${WORK}/fifo.yaml"
        "--batch;${WORK}/fifo.yaml;${WORK}/fifo_out")
  execute_process(COMMAND ${PIPELINE} ${args} --no-render --quiet RESULT_VARIABLE rc ERROR_VARIABLE err
                  OUTPUT_QUIET TIMEOUT 60)
  expect(NOT rc EQUAL 0)
  string(FIND "${err}" "not a regular file" said)
  expect(NOT said EQUAL -1)
endforeach()
file(CREATE_LINK /dev/zero ${WORK}/zero.ply SYMBOLIC)
execute_process(COMMAND ${PIPELINE} ${WORK}/zero.ply ${WORK}/zero_out --no-render RESULT_VARIABLE rc
                ERROR_VARIABLE err OUTPUT_QUIET TIMEOUT 60)
string(FIND "${err}" "${WORK}/zero.ply: not a regular file" said)
expect(NOT rc EQUAL 0 AND NOT said EQUAL -1 AND NOT EXISTS ${WORK}/zero_out)

# report.json always parses as JSON: a file name with bytes that are not UTF-8, infinity refused.
string(ASCII 255 bad_byte)
set(odd_name "${WORK}/odd${bad_byte}name.off")
file(COPY_FILE ${WORK}/meshes/torus.off "${odd_name}")
run(${PIPELINE} "${odd_name}" ${WORK}/odd --no-render --quiet)
expect(rc EQUAL 0)
file(READ ${WORK}/odd/report.json report)
string(JSON genus ERROR_VARIABLE json_error GET "${report}" input genus)
if(NOT json_error STREQUAL "NOTFOUND" OR NOT genus EQUAL 1)
  message(FATAL_ERROR "report.json with an odd file name does not parse: ${json_error}")
endif()
string(FIND "${report}" "odd\\ufffdname.off" replaced)
expect(NOT replaced EQUAL -1)
run(${PIPELINE} ${WORK}/meshes/torus.off ${WORK}/inf --set geodesic.exact_max_mvisits=inf)
expect(NOT rc EQUAL 0 AND NOT EXISTS ${WORK}/inf)

# Pictures with no display and no xvfb-run: the tool starts a private Xvfb and stops it.
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY ${PIPELINE} ${WORK}/meshes/torus.off ${WORK}/headless
                --quiet RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
expect(rc EQUAL 0)
foreach(png surface_skeleton.png medial_points.png curve_skeleton.png)
  expect(EXISTS ${WORK}/headless/${png})
  file(SIZE ${WORK}/headless/${png} png_size)
  expect(png_size GREATER 10000)
endforeach()
string(FIND "${err}" "no pictures" no_pictures)
expect(no_pictures EQUAL -1)

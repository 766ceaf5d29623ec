# The stage tools take the pipeline's options (--config, --set, --print-config, --quiet,
# --threads), write a report, and give the pipeline's results.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
include(${CMAKE_CURRENT_LIST_DIR}/test_macros.cmake)

run(${MAKE_SHAPE} torus ${WORK}/torus.ply --resolution 5)
expect(rc EQUAL 0)

foreach(tool ${MEDIAL_AXIS} ${SURFACE_SKELETON} ${CURVE_SKELETON} ${PIPELINE})
  # --print-config without inputs, with a preset, a --set, --threads and a shortcut.
  run(${tool} --print-config --config fast --set curve.node_spacing=0.02 --threads 3)
  expect(rc EQUAL 0)
  expect_in("${out}" "node_spacing: 0.02")
  expect_in("${out}" "threads: 3")
  expect_in("${out}" "euclidean_guidance: true")  # from the fast preset
  expect_in("${out}" "warm_start: true")
  # A bad key: exit 2 or 1, one line naming it, nothing else.
  run(${tool} --print-config --set medial.bogus=1)
  expect(NOT rc EQUAL 0)
  expect_in("${err}" "unknown key 'medial.bogus'")
  run(${tool} --version)
  expect(rc EQUAL 0)
  expect_in("${out}" "medskel_")
endforeach()
run(${MEDIAL_AXIS} --print-config --max-iterations 9 --warm-start 0)
expect_in("${out}" "max_iterations: 9")
expect_in("${out}" "warm_start: false")
run(${MEDIAL_AXIS} --print-config --warm-start 2)
expect(rc EQUAL 2)

# Stage 1: the points and a report beside them; --quiet prints nothing.
run(${MEDIAL_AXIS} ${WORK}/torus.ply ${WORK}/points.ply --quiet --threads 1)
expect(rc EQUAL 0)
expect("x${out}" STREQUAL "x")
expect(EXISTS ${WORK}/points.ply AND EXISTS ${WORK}/points.report.json)
file(READ ${WORK}/points.report.json report)
expect_in("${report}" "\"tool\": \"medskel_medial_axis\"")
expect_in("${report}" "\"last_stage\": \"medial\"")
expect_in("${report}" "\"genus\": 1")
expect_in("${report}" "\"files\": [\"${WORK}/points.ply\"]")

# Stages 1-3 and 1-4 into folders, with reports; the same outputs as the pipeline's.
run(${SURFACE_SKELETON} ${WORK}/torus.ply ${WORK}/surface --quiet)
expect(rc EQUAL 0)
file(READ ${WORK}/surface/report.json report)
expect_in("${report}" "\"tool\": \"medskel_surface_skeleton\"")
expect_in("${report}" "\"last_stage\": \"surface_skeleton\"")
expect_in("${report}" "\"surface_skeleton_faces\"")
expect(EXISTS ${WORK}/surface/surface_skeleton.ply AND NOT EXISTS ${WORK}/surface/curve_skeleton.ply)
run(${CURVE_SKELETON} ${WORK}/torus.ply ${WORK}/curve --set curve.node_spacing=0.02)
expect(rc EQUAL 0)
expect_in("${out}" "advection")  # stage lines without --quiet
file(READ ${WORK}/curve/report.json report)
expect_in("${report}" "\"last_stage\": \"curve_skeleton\"")
expect_in("${report}" "\"node_spacing\": 0.02")
expect_in("${report}" "\"graph_cycles\": 1")
run(${PIPELINE} ${WORK}/torus.ply ${WORK}/pipeline --set curve.node_spacing=0.02 --no-render --quiet)
expect(rc EQUAL 0)
foreach(f medial_points.ply surface_skeleton.ply curve_skeleton_mesh.ply curve_skeleton.ply surface.ply)
  file(SHA256 ${WORK}/curve/${f} a)
  file(SHA256 ${WORK}/pipeline/${f} b)
  expect(a STREQUAL b)
endforeach()
file(SHA256 ${WORK}/surface/surface_skeleton.ply a)
file(SHA256 ${WORK}/pipeline/surface_skeleton.ply b)
expect(a STREQUAL b)

# A failing input: one line naming the file, no report.
file(WRITE ${WORK}/broken.off "OFF\n3 1 0\n0 0 0\n1 0 0\n")
run(${MEDIAL_AXIS} ${WORK}/broken.off ${WORK}/broken.ply)
expect(rc EQUAL 1)
expect_in("${err}" "broken.off")
expect(NOT EXISTS ${WORK}/broken.ply AND NOT EXISTS ${WORK}/broken.report.json)

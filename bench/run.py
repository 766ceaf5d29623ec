#!/usr/bin/env python3
"""medskel benchmark: the full pipeline and CGAL's mean-curvature-flow skeletonisation on the
shared meshes and on tori of growing size, with speed and quality side by side.
Run through scripts/bench.sh (which builds the tools). Standard library only."""
import json, math, os, subprocess, sys, time, datetime, platform

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
build = os.environ.get("MEDSKEL_BUILD_DIR", os.path.join(root, "build"))
tools = os.path.join(build, "tools")
bench_bin = os.path.join(build, "bench")
work = os.environ.get("MEDSKEL_BENCH_DIR", os.path.join(root, "out", "bench"))
mesh_dir = os.environ.get("MEDSKEL_MESH_DIR", os.path.join(root, "..", "shared", "data", "meshes"))
sizes = [int(s) for s in os.environ.get("MEDSKEL_BENCH_SIZES", "10000 50000 200000 1000000").split()]
cgal_timeout = float(os.environ.get("MEDSKEL_BENCH_CGAL_TIMEOUT", "1800"))
extra = os.environ.get("MEDSKEL_BENCH_SET", "").split()  # e.g. geodesic.anchor_spacing=0.01
os.makedirs(work, exist_ok=True)

def run(cmd, timeout=None):
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=timeout)
    return p, time.time() - t0

def medskel(path, out, what):
    """medskel_pipeline on path into out: (report, stage seconds, peak MiB, wall s), or None."""
    p, wall = run([os.path.join(tools, "medskel_pipeline"), path, out, "--no-render", "--quiet"] +
                  sum((["--set", e] for e in extra), []))
    if p.returncode != 0:
        print("medskel failed on %s: %s" % (what, p.stderr.strip()), file=sys.stderr)
        return None
    rep = json.load(open(os.path.join(out, "report.json")))
    return (rep, {s["name"]: s["seconds"] for s in rep["stages"]},
            max(s["peak_rss_mib"] for s in rep["stages"]), wall)

def quality(surface, skeleton, medial, other=None):
    """medskel_bench_quality's figures of a graph (with the distance to `other`), or None."""
    p = run([os.path.join(bench_bin, "medskel_bench_quality"), surface, skeleton, medial] + ([other] if other else []))[0]
    return json.loads(p.stdout) if p.returncode == 0 else None

meshes = []
if os.path.isdir(mesh_dir):
    for name in sorted(os.listdir(mesh_dir)):
        if name.lower().endswith((".off", ".obj", ".ply", ".stl")):
            meshes.append((name.rsplit(".", 1)[0], os.path.join(mesh_dir, name), False))
for n in sizes:
    res = max(1, round(math.sqrt(n / 64.0)))  # torus: 16 res x 4 res vertices
    path = os.path.join(work, "torus_%d.ply" % (64 * res * res))
    if not os.path.exists(path):
        run([os.path.join(tools, "medskel_make_shape"), "torus", path, "--resolution", str(res), "--r", "0.3"])
    meshes.append(("torus_%d" % (64 * res * res), path, "torus"))
# The slow classes of real inputs: a genus-2 shape straight from marching tetrahedra (slivers,
# needles, noisy normals; about 92 n^2 vertices at resolution n) at 50K, 200K and 1M vertices,
# and a torus whose ring segments vary 100:1 in length. MEDSKEL_BENCH_MC sets the sizes.
for n in [int(s) for s in os.environ.get("MEDSKEL_BENCH_MC", "50000 200000 1000000").split()]:
    res = max(1, round(math.sqrt(n / 92.0)))
    path = os.path.join(work, "mc_double_torus_r%d.ply" % res)
    if not os.path.exists(path):
        run([os.path.join(tools, "medskel_make_shape"), "double_torus", path, "--resolution", str(res), "--raw"])
    meshes.append(("mc_double_torus_r%d" % res, path, "mc"))
if os.environ.get("MEDSKEL_BENCH_GRADED", "200000"):
    n = int(os.environ.get("MEDSKEL_BENCH_GRADED", "200000"))
    res = max(1, round(math.sqrt(n / 64.0)))
    path = os.path.join(work, "graded_torus_%d.ply" % (64 * res * res))
    if not os.path.exists(path):
        run([os.path.join(tools, "medskel_make_shape"), "torus", path, "--resolution", str(res), "--r", "0.3",
             "--grading", "100"])
    meshes.append(("graded_torus_%d" % (64 * res * res), path, "graded"))

rows = []
for name, path, generated in meshes:
    out = os.path.join(work, name)
    done = medskel(path, out, name)
    if done is None:
        continue
    rep, stages, peak, wall = done
    q = quality(path, os.path.join(out, "curve_skeleton.ply"), os.path.join(out, "medial_points.ply"))
    anchors = [w for w in rep.get("warnings", []) if "anchors" in w]
    spacing = rep.get("parameters", {}).get("geodesic", {}).get("anchor_spacing", 0)
    mode = "anchors 0.02" if anchors else ("anchors %g" % spacing if spacing else "exact")
    row = {"mesh": name, "path": path, "vertices": rep["input"]["vertices"], "genus": rep["input"]["genus"], "stages": stages, "mode": mode,
           "total": sum(stages.values()), "peak_mib": peak, "quality": q, "generated": generated}
    cgal_file = os.path.join(out, "cgal_skeleton.ply")
    try:
        pc, _ = run([os.path.join(bench_bin, "medskel_bench_cgal"), path, cgal_file], timeout=cgal_timeout)
        if pc.returncode == 0:
            row["cgal"] = json.loads(pc.stdout)
            row["cgal_quality"] = quality(path, cgal_file, os.path.join(out, "medial_points.ply"))
        else:
            row["cgal_error"] = pc.stderr.strip()[:200]
    except subprocess.TimeoutExpired:
        row["cgal_error"] = "timeout after %.0f s" % cgal_timeout
    rows.append(row)
    print("%-22s %8d V  medskel %8.2f s  cgal %s" % (name, row["vertices"], row["total"],
          "%.2f s" % row["cgal"]["seconds"] if "cgal" in row else row.get("cgal_error", "-")), flush=True)

names = ["shrinking balls", "geodesic importance", "surface skeleton", "advection", "skeleton graph"]
lines = ["Measured %s on %s (%d cores), medskel defaults%s." % (
    datetime.date.today().isoformat(), platform.node() or "this machine", os.cpu_count(),
    (" with " + " ".join(extra)) if extra else ""), "",
    "| mesh | V | genus | rho | balls s | geodesic s | M_S s | advection s | graph s | total s | peak MiB | CGAL s | CGAL MiB | medskel/CGAL | cycles medskel / CGAL | inside medskel / CGAL | centredness medskel / CGAL |",
    "|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|---|"]
for r in rows:
    s = r["stages"]
    c = r.get("cgal")
    cq = r.get("cgal_quality", {})
    lines.append("| %s | %d | %d | %s | %.2f | %.2f | %.3f | %.2f | %.2f | %.2f | %.0f | %s | %s | %s | %d / %s | %.1f%% / %s | %.4f / %s |" % (
        r["mesh"], r["vertices"], r["genus"], r["mode"], s.get(names[0], 0), s.get(names[1], 0), s.get(names[2], 0),
        s.get(names[3], 0), s.get(names[4], 0), r["total"], r["peak_mib"],
        "%.2f" % c["seconds"] if c else r.get("cgal_error", "-"), "%.0f" % c["peak_rss_mib"] if c else "-",
        "%.1f" % (r["total"] / c["seconds"]) if c and c["seconds"] > 0 else "-",
        r["quality"]["cycles"], str(cq.get("cycles", "-")), 100 * r["quality"]["inside_share"],
        "%.1f%%" % (100 * cq["inside_share"]) if cq else "-", r["quality"]["mean_distance_to_medial_rel"],
        "%.4f" % cq["mean_distance_to_medial_rel"] if cq else "-"))
def growth(series, title):
    out = []
    if len(series) < 2:
        return out
    out += ["", "Growth exponent k in seconds ~ V^k over the %s series (least squares in log-log):" % title, ""]
    for st in names + ["total"]:
        xs = [math.log(r["vertices"]) for r in series]
        ys = [math.log(max(1e-4, r["total"] if st == "total" else r["stages"].get(st, 1e-4))) for r in series]
        mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
        k = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
        out.append("- %s: %.2f" % (st, k))
    out += ["", "Local exponents between consecutive sizes (rho mode in brackets):", "",
            "| from -> to | " + " | ".join(names) + " | total |", "|---|" + "---:|" * (len(names) + 1)]
    for a, b in zip(series, series[1:]):
        def slope(st):
            ya = a["total"] if st == "total" else a["stages"].get(st, 1e-4)
            yb = b["total"] if st == "total" else b["stages"].get(st, 1e-4)
            return math.log(max(yb, 1e-4) / max(ya, 1e-4)) / math.log(b["vertices"] / a["vertices"])
        out.append("| %d (%s) -> %d (%s) | " % (a["vertices"], a["mode"], b["vertices"], b["mode"]) +
                   " | ".join("%.2f" % slope(st) for st in names + ["total"]) + " |")
    big = series[-1]
    out.append("- peak memory at %d vertices: %.0f MiB = %.2f KiB per vertex" % (
        big["vertices"], big["peak_mib"], big["peak_mib"] * 1024 / big["vertices"]))
    return out
lines += growth([r for r in rows if r["generated"] == "torus"], "torus")
lines += growth([r for r in rows if r["generated"] == "mc"], "marching-tetrahedra genus-2")
# Point clouds: a genus-2 shape sampled without normals, end to end (clean-up, normals and the
# surface included). MEDSKEL_BENCH_CLOUDS sets the sizes.
clouds = [int(s) for s in os.environ.get("MEDSKEL_BENCH_CLOUDS", "100000 1000000").split()]
# ... each clean and with Gaussian noise (x diagonal per coordinate; a depth sensor's scan is
# dense and noisy). MEDSKEL_BENCH_CLOUD_NOISE sets the levels.
cloud_noise = [float(s) for s in os.environ.get("MEDSKEL_BENCH_CLOUD_NOISE", "0 0.005").split()]
cloud_steps = ["cloud clean-up", "cloud normals", "surface reconstruction"] + names + ["cut ends"]
if clouds:
    lines += ["", "Point clouds (double torus R 1, r 0.35, no normals; seconds per step from report.json):", "",
              "| points | noise | " + " | ".join(cloud_steps) + " | total s | wall s | peak MiB | KiB/point | normals k | surface V | genus | cycles |",
              "|---:|---:|" + "---:|" * (len(cloud_steps) + 8)]
for n in clouds:
    for noise in cloud_noise:
        tag = "" if noise == 0 else "_noise%g" % noise
        path = os.path.join(work, "cloud_double_torus_%d%s.pcd" % (n, tag))
        if not os.path.exists(path):
            run([os.path.join(tools, "medskel_make_shape"), "double_torus", path, "--resolution", "16",
                 "--cloud", str(n), "--no-normals"] + (["--noise", str(noise)] if noise else []))
        out = os.path.join(work, "cloud_%d%s" % (n, tag))
        done = medskel(path, out, "the %d-point cloud%s" % (n, " with noise %g" % noise if noise else ""))
        if done is None:
            continue
        rep, st, peak, wall = done
        lines.append("| %d | %g | " % (n, noise) + " | ".join("%.2f" % st.get(k, 0) for k in cloud_steps) +
                     " | %.2f | %.2f | %.0f | %.2f | %d | %d | %d | %d |" % (
                         sum(st.values()), wall, peak, peak * 1024 / n, rep["cloud"].get("normal_neighbours", 0),
                         rep["cloud"]["surface_vertices"], rep["cloud"]["surface_genus"], rep["outputs"]["graph_cycles"]))
        print("cloud %8d points noise %g  medskel %8.2f s" % (n, noise, sum(st.values())), flush=True)
# Stability: the graph of each shared mesh against the graph of the same mesh decimated to a
# share of its faces (quadric edge collapse, medskel_make_shape --decimate), for medskel and for
# CGAL. A skeleton is a property of the shape, not of its triangles: how far the graph moves
# when only the tessellation changes bounds how close any other input of the shape (a cloud, a
# rescan) can be expected to come. MEDSKEL_BENCH_STABILITY sets the share ("" = off).
share = os.environ.get("MEDSKEL_BENCH_STABILITY", "0.5")
stable = [r for r in rows if r["generated"] is False] if share else []
if stable:
    lines += ["", "Stability under re-tessellation: symmetric Hausdorff distance (edges densified at 0.2%% of the "
              "diagonal, / diagonal) between the graph of each shared mesh and the graph of the mesh decimated "
              "to %s of its faces:" % share, "",
              "| mesh | V | V decimated | medskel | CGAL | cycles medskel / CGAL (decimated) |", "|---|---:|---:|---:|---:|---|"]
for r in stable:
    name, path = r["mesh"], r["path"]
    half = os.path.join(work, "%s_decimated.ply" % name)
    if not os.path.exists(half):
        run([os.path.join(tools, "medskel_make_shape"), path, half, "--decimate", share])
    out, out_half = os.path.join(work, name), os.path.join(work, name + "_decimated")
    done = medskel(half, out_half, name + " decimated")
    if done is None:
        continue
    medial = os.path.join(out, "medial_points.ply")
    mq = quality(path, os.path.join(out, "curve_skeleton.ply"), medial, os.path.join(out_half, "curve_skeleton.ply"))
    cq = hc = None
    cgal_half = os.path.join(out_half, "cgal_skeleton.ply")
    if "cgal" in r:
        try:
            pc, _ = run([os.path.join(bench_bin, "medskel_bench_cgal"), half, cgal_half], timeout=cgal_timeout)
            if pc.returncode == 0:
                cq = quality(path, os.path.join(out, "cgal_skeleton.ply"), medial, cgal_half)
                hc = quality(half, cgal_half, os.path.join(out_half, "medial_points.ply"))
        except subprocess.TimeoutExpired:
            pass
    moved = lambda q: "%.4f" % q["hausdorff_to_other_rel"] if q else "-"
    lines.append("| %s | %d | %d | %s | %s | %d / %s |" % (
        name, r["vertices"], done[0]["input"]["vertices"], moved(mq), moved(cq),
        done[0]["outputs"]["graph_cycles"], str(hc["cycles"]) if hc else "-"))
    print("stability %-16s medskel %s  cgal %s" % (name, moved(mq), moved(cq)), flush=True)
# The shared meshes as clouds (30,000 points sampled from each, the variants): graph
# cycles against the mesh's genus, share of nodes inside the mesh, and the distance to the mesh's
# own graph. MEDSKEL_BENCH_CLOUD_VARIANTS picks the variants ("" = off).
cloud_variants = {"exact": ("exact", []), "nonorm": ("no normals", ["--no-normals"]),
                  "noise": ("noise 0.5%", ["--no-normals", "--noise", "0.005"]),
                  "uneven": ("uneven 8x", ["--no-normals", "--dense", "8"]),
                  "holes": ("holes 10%", ["--no-normals", "--holes", "0.1"])}
variants = [v for v in os.environ.get("MEDSKEL_BENCH_CLOUD_VARIANTS", "exact nonorm noise uneven holes").split()
            if v in cloud_variants]
shared = [r for r in rows if r["generated"] is False] if variants else []
if shared:
    lines += ["", "Shared meshes as clouds (30,000 points, `medskel_make_shape MESH OUT.ply --cloud 30000 ...`, "
              "defaults; per variant: graph cycles / genus, nodes inside the mesh, Hausdorff distance to the "
              "mesh's own graph / diagonal, seconds):", "",
              "| mesh | " + " | ".join(cloud_variants[v][0] for v in variants) + " |", "|---|" + "---|" * len(variants)]
for r in shared:
    name, path = r["mesh"], r["path"]
    cells = []
    for v in variants:
        label, flags = cloud_variants[v]
        cloud = os.path.join(work, "cloud_%s_%s.ply" % (name, v))
        if not os.path.exists(cloud):
            run([os.path.join(tools, "medskel_make_shape"), path, cloud, "--cloud", "30000"] + flags)
        out = os.path.join(work, "cloud_%s_%s" % (name, v))
        done = medskel(cloud, out, "%s as a cloud (%s)" % (name, label))
        q = done and quality(path, os.path.join(out, "curve_skeleton.ply"), os.path.join(work, name, "medial_points.ply"),
                             os.path.join(work, name, "curve_skeleton.ply"))
        if not q:
            cells.append("failed" if done is None else "-")
            continue
        parts = ", %d parts" % q["components"] if q["components"] != 1 else ""
        cells.append("%d/%d, %.1f%%, %.4f%s, %.1f s" % (q["cycles"], r["genus"], 100 * q["inside_share"],
                                                       q["hausdorff_to_other_rel"], parts, sum(done[1].values())))
    lines.append("| %s | " % name + " | ".join(cells) + " |")
    print("clouds of %-16s %s" % (name, "  ".join(cells)), flush=True)
lines += ["", "centredness: mean distance from the graph's nodes to the nearest medial point, / diagonal;",
          "inside: share of nodes inside the surface (winding number)."]
text = "\n".join(lines) + "\n"
open(os.path.join(work, "results.md"), "w").write(text)
print()
print(text)

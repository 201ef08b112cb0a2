"""Gmsh's Relocate3D against hexframe on Gmsh subdivision meshes of CAD parts.

For each part and mesh size, in one process and one run:
  1. Gmsh generates the all-hex mesh by subdivision (Mesh.SubdivisionAlgorithm=2),
     timed;
  2. Gmsh's best built-in hex optimizer in 4.8.4,
     gmsh.model.mesh.optimize("Relocate3D", False, 5), timed;
  3. the nodes are put back to the generated mesh (setNode with the original
     coordinates and parameters), then hexframe_gmsh.optimize() with default
     options, timed.
Quality is measured the same way for the input and both outputs: each state is
written with gmsh.write and read by `hexframe quality --json` (Verdict scaled
Jacobian). "on CAD" is the largest distance from a curve/surface node to its
entity (getClosestPoint), relative to the bounding-box diagonal.

    PYTHONPATH=build/python /usr/bin/python3 bench/gmsh_compare.py [--build build]
        [--parts bracket,block,flange] [--sizes bracket=8,4 ...] [--update-docs]
        [--from-json]

--update-docs writes the table between <!-- gmsh:begin --> and
<!-- gmsh:end --> in docs/BENCHMARKS.md. Results also go to
bench/results/gmsh_compare.json.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "gmsh_plugin", "examples"))

import gmsh  # noqa: E402
from cad_parts import build_block, build_bracket, build_flange  # noqa: E402


PARTS = {
    # Default sizes give about 10k, 100k and 500k hexes per part (measured:
    # block 0.15 -> 12.3k, 0.07 -> 108.5k; bracket 8 -> 10.7k, 2.0 -> 159k;
    # flange 9 -> 10.6k, 2.75 -> 107k, 1.58 -> 497k).
    "block": (build_block, "2 x 1 x 1 block minus a D0.5 cylinder", [0.15, 0.07, 0.042]),
    "bracket": (build_bracket, "plate with R8 corners, 4 holes, boss with bore and R3 root fillet",
                [8, 2.4, 1.35]),
    "flange": (build_flange, "D100 flange, hub with R4 root fillet, bore, 6 bolt holes", [9, 2.75, 1.58]),
}


def quality(cli, path):
    out = subprocess.run([cli, "quality", path, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def on_cad_deviation():
    x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(-1, -1)
    diag = math.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2 + (z1 - z0) ** 2)
    worst = 0.0
    for dim in (1, 2):
        for _, tag in gmsh.model.getEntities(dim):
            tags, xyz, _ = gmsh.model.mesh.getNodes(dim, tag, False, False)
            if len(tags) == 0:
                continue
            closest, _ = gmsh.model.getClosestPoint(dim, tag, xyz)
            for i in range(0, len(xyz), 3):
                d = math.sqrt(sum((closest[i + k] - xyz[i + k]) ** 2 for k in range(3)))
                worst = max(worst, d / diag)
    return worst


def snapshot():
    """Node coordinates and parameters per entity, to restore the mesh."""
    saved = []
    for dim in range(4):
        for _, tag in gmsh.model.getEntities(dim):
            tags, xyz, par = gmsh.model.mesh.getNodes(dim, tag, False, True)
            saved.append((dim, list(tags), list(xyz), list(par)))
    return saved


def restore(saved):
    for dim, tags, xyz, par in saved:
        npar = len(par) // len(tags) if tags else 0
        for i, t in enumerate(tags):
            gmsh.model.mesh.setNode(t, xyz[3 * i:3 * i + 3], par[npar * i:npar * (i + 1)])


def run_case(cli, tmp, name, size):
    import hexframe_gmsh
    build, _, _ = PARTS[name]
    gmsh.model.add("%s_%g" % (name, size))
    build()
    gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 2)
    gmsh.option.setNumber("Mesh.MeshSizeMax", size)
    t0 = time.time()
    gmsh.model.mesh.generate(3)
    t_gen = time.time() - t0
    saved = snapshot()
    path_in = os.path.join(tmp, "in.msh")
    gmsh.write(path_in)
    q_in = quality(cli, path_in)

    t0 = time.time()
    gmsh.model.mesh.optimize("Relocate3D", False, 5)
    t_rel = time.time() - t0
    path_rel = os.path.join(tmp, "relocate.msh")
    gmsh.write(path_rel)
    q_rel = quality(cli, path_rel)
    dev_rel = on_cad_deviation()

    restore(saved)
    t0 = time.time()
    report = hexframe_gmsh.optimize()
    t_hf = time.time() - t0
    path_hf = os.path.join(tmp, "hexframe.msh")
    gmsh.write(path_hf)
    q_hf = quality(cli, path_hf)
    dev_hf = on_cad_deviation()
    gmsh.model.remove()
    return {"part": name, "size": size, "hexes": q_in["hexes"], "generate_s": t_gen, "input": q_in,
            "relocate3d": {"seconds": t_rel, "quality": q_rel, "on_cad": dev_rel},
            "hexframe": {"seconds": t_hf, "quality": q_hf, "on_cad": dev_hf,
                         "kept_input": report["kept_input"], "stages": [
                             {"name": s["name"], "seconds": s["seconds"], "note": s["note"]}
                             for s in report["stages"]], "gmsh": report["gmsh"]}}


def cond(q):
    c = q["max_condition"]
    return "inf" if c >= 1e30 else "%.3g" % c  # 1e30: the JSON's infinity (an inverted frame)


def q_cells(q):
    return "%.3f | %.3f | %d | %d | %.3g / %d / %s" % (
        q["min_sj"], q["avg_sj"], q["inverted"], q["below_0_2"], q["min_edge_ratio"], q["collapsed"],
        cond(q))


def table(results):
    lines = ["| part | hexes | Gmsh generation (s) | input min / mean SJ, edge ratio / cond. | Relocate3D s | min SJ | mean SJ | inv. | <0.2 | edge ratio / coll. / cond. | "
             "hexframe s | min SJ | mean SJ | inv. | <0.2 | edge ratio / coll. / cond. | on CAD (rel.) |",
             "|---|---:|---:|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---|---:|"]
    for r in results:
        rel, hf, inp = r["relocate3d"], r["hexframe"], r["input"]
        lines.append("| %s | %d | %.2f | %.3f / %.3f, %.3g / %s | %.2f | %s | %.2f | %s | %.1e |" % (
            r["part"], r["hexes"], r["generate_s"], inp["min_sj"], inp["avg_sj"], inp["min_edge_ratio"],
            cond(inp), rel["seconds"], q_cells(rel["quality"]), hf["seconds"], q_cells(hf["quality"]),
            hf["on_cad"]))
    lines.append("")
    lines.append("Targets (per row: met / rows):")
    n = len(results)

    def count(pred):
        return "%d / %d" % (sum(1 for r in results if pred(r)), n)
    lines.append("- zero inverted: " + count(lambda r: r["hexframe"]["quality"]["inverted"] == 0))
    lines.append("- min SJ at least twice Relocate3D's: " + count(
        lambda r: r["hexframe"]["quality"]["min_sj"] >= 2 * r["relocate3d"]["quality"]["min_sj"]))
    lines.append("- no hex below min(input's edge ratio, 0.05), none collapsed (< 1e-3): " + count(
        lambda r: r["hexframe"]["quality"]["min_edge_ratio"] >= min(r["input"]["min_edge_ratio"], 0.05)
        and r["hexframe"]["quality"]["collapsed"] == 0))
    lines.append("- mean SJ at least 0.6: " + count(lambda r: r["hexframe"]["quality"]["avg_sj"] >= 0.6))
    lines.append("- nodes on the CAD (below 1e-9 of the diagonal): " + count(lambda r: r["hexframe"]["on_cad"] < 1e-9))
    lines.append("- hexframe's time at most Gmsh's generation time: " + count(
        lambda r: r["hexframe"]["seconds"] <= r["generate_s"]))
    lines.append("")
    meta = results[0].get("meta", {}) if results else {}
    lines.append("Notes: rows whose Relocate3D result is inverted meet the min-SJ target trivially. "
                 "Sizes run: %s hexes. Times are wall-clock seconds in one process (Gmsh with its "
                 "default single thread; hexframe with its default 2 threads)%s." % (
                     ", ".join(str(r["hexes"]) for r in results),
                     "; measured %s at commit %s, load average %s before the run" % (
                         meta["date"], meta["commit"], meta["load"]) if meta else ""))
    return "\n".join(lines)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--parts", default="block,bracket,flange")
    ap.add_argument("--sizes", nargs="*", default=[], help="part=s1,s2 overrides")
    ap.add_argument("--update-docs", action="store_true")
    ap.add_argument("--from-json", action="store_true",
                    help="only render bench/results/gmsh_compare.json (no run)")
    args = ap.parse_args(argv)
    sys.path.insert(0, os.path.join(args.build, "python"))
    cli = os.path.join(args.build, "bin", "hexframe")
    sizes = {k: v[2] for k, v in PARTS.items()}
    for s in args.sizes:
        k, v = s.split("=")
        sizes[k] = [float(x) for x in v.split(",")]

    results_path = os.path.join(HERE, "results", "gmsh_compare.json")
    if args.from_json:
        with open(results_path) as f:
            results = json.load(f)
        return render(results, args.update_docs)

    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip() or "unknown"
    meta = {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "commit": commit,
            "load": "%.1f" % os.getloadavg()[0]}
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.parts.split(","):
            for size in sizes[name]:
                r = run_case(cli, tmp, name, size)
                r["meta"] = meta
                results.append(r)
                print("%-8s size %-6g %7d hexes: gen %.2f s | Relocate3D %.2f s min %.3f mean %.3f | "
                      "hexframe %.2f s min %.3f mean %.3f inv %d on-CAD %.1e" % (
                          name, size, r["hexes"], r["generate_s"], r["relocate3d"]["seconds"],
                          r["relocate3d"]["quality"]["min_sj"], r["relocate3d"]["quality"]["avg_sj"],
                          r["hexframe"]["seconds"], r["hexframe"]["quality"]["min_sj"],
                          r["hexframe"]["quality"]["avg_sj"], r["hexframe"]["quality"]["inverted"],
                          r["hexframe"]["on_cad"]), flush=True)
    gmsh.finalize()
    os.makedirs(os.path.join(HERE, "results"), exist_ok=True)
    with open(results_path, "w") as f:
        json.dump(results, f, indent=1)
    return render(results, args.update_docs)


def render(results, update_docs):
    text = table(results)
    print(text)
    if update_docs:
        doc = os.path.join(ROOT, "docs", "BENCHMARKS.md")
        with open(doc) as f:
            md = f.read()
        block = "<!-- gmsh:begin -->\n" + text + "\n<!-- gmsh:end -->"
        if "<!-- gmsh:begin -->" in md:
            head, rest = md.split("<!-- gmsh:begin -->", 1)
            md = head + block + rest.split("<!-- gmsh:end -->", 1)[1]
        else:
            md += ("\n## Gmsh: Relocate3D vs hexframe (`bench/gmsh_compare.py`)\n\n"
                   "`PYTHONPATH=build/python /usr/bin/python3 bench/gmsh_compare.py --update-docs` meshes "
                   "three OpenCASCADE parts by subdivision and compares Gmsh 4.8.4's "
                   "`optimize(\"Relocate3D\", False, 5)` with `hexframe_gmsh.optimize()` (defaults) on the "
                   "same mesh, all measured by `hexframe quality`.\n\n" + block + "\n")
        with open(doc, "w") as f:
            f.write(md)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

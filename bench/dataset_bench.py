#!/usr/bin/python3
"""The optimizer on the published hex meshes: the table of docs/BENCHMARKS.md.

Usage: dataset_bench.py [--data DIR] [--cli PATH] [--only NAME ...] [--no-perturbed]

For every mesh in DIR (default ../shared/data/hex) that hexframe reads:
input quality; `hexframe optimize` (method auto, default options) with its
per-stage report; the published edge-cone output (`*_out.mesh` beside
`*_in.mesh`) and a plain Laplacian smoothing (bench/laplacian_baseline.py),
both measured with the same `hexframe quality`. For each valid mesh, perturbed
copies at amounts 0.3 and 0.6 (seed 1, boundary untouched, the paper's
protocol; meshes up to --perturb-max-hexes only): the frame stage alone with every boundary vertex a corner and
alpha = 10000 (the paper's setting), limited to 2 iterations, and the full
pipeline. Writes bench/results/dataset.json, the markdown tables between the
dataset markers of docs/BENCHMARKS.md, and docs/img/sj_histograms.png.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
EDGE_CONE = ["block", "block_stresstest", "bunny", "cap", "dragon", "hanger_stresstest"]


def run(cmd, check=True):
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    if check and p.returncode not in (0, 3):
        raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}): {p.stderr.strip()}")
    return p, time.time() - t0


def quality(cli, path):
    p, _ = run([cli, "quality", "--json", path])
    return json.loads(p.stdout)


def optimize(cli, src, dst, extra, tmp):
    report = os.path.join(tmp, "report.json")
    p, wall = run([cli, "optimize", src, "-o", dst, "--quiet", "--report", report] + extra)
    with open(report) as f:
        r = json.load(f)
    r["wall_seconds"] = wall
    r["exit_code"] = p.returncode
    return r


def bench_mesh(cli, data, name, tmp, perturbed, perturb_max_hexes):
    src = os.path.join(data, name)
    stem, ext = os.path.splitext(name)
    row = {"mesh": name, "input": quality(cli, src)}
    out = os.path.join(tmp, "out" + ext)
    row["hexframe"] = optimize(cli, src, out, [], tmp)
    lap = os.path.join(tmp, "laplacian.vtk")
    p, _ = run(["/usr/bin/python3", os.path.join(HERE, "laplacian_baseline.py"), src, lap], check=False)
    row["laplacian"] = quality(cli, lap) if p.returncode == 0 else None
    if stem.endswith("_in") and os.path.exists(os.path.join(data, stem[:-3] + "_out" + ext)):
        row["edge_cone"] = quality(cli, os.path.join(data, stem[:-3] + "_out" + ext))
    if (perturbed and row["input"]["inverted"] == 0 and 1 < row["input"]["hexes"] <= perturb_max_hexes):
        row["perturbed"] = []
        for amount in (0.3, 0.6):
            pert = os.path.join(tmp, "pert" + ext)
            run([cli, "perturb", src, "-o", pert, "--amount", str(amount), "--seed", "1"])
            entry = {"amount": amount, "input": quality(cli, pert)}
            entry["frame_paper"] = optimize(
                cli, pert, out, ["--method", "frame", "--boundary", "corners", "--alpha", "10000",
                                 "--max-iter", "2"], tmp)
            entry["auto"] = optimize(cli, pert, out, [], tmp)
            row["perturbed"].append(entry)
    return row


def fmt(x, digits=3):
    return "-" if x is None else f"{x:.{digits}f}"


def cond(q):
    """Largest condition number; the JSON's 1e30 stands for infinity (an inverted frame)."""
    c = q.get("max_condition")
    return "-" if c is None else ("inf" if c >= 1e30 else f"{c:.3g}")


def edges(q):
    """Lowest edge ratio (shortest/longest edge), collapsed hexes (< 1e-3), max condition."""
    return f"{q['min_edge_ratio']:.3g} / {q['collapsed']} / {cond(q)}"


def markdown(rows):
    lines = ["| mesh | hexes | input min / mean SJ | inv. | input edge ratio / coll. / cond. | hexframe min / mean SJ | inv. | hexframe edge ratio / coll. / cond. | bnd. dev. | time s | stages (iterations) | edge-cone min / mean, edge ratio / cond. | Laplacian min / mean (inv.), edge ratio |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        i, h = r["input"], r["hexframe"]
        o = h["output"]
        stages = ", ".join(f"{s['name']} ({s['iterations']})" for s in h["stages"] if s["iterations"] > 0)
        ec = r.get("edge_cone")
        lap = r.get("laplacian")
        lines.append(
            f"| {r['mesh']} | {i['hexes']} | {fmt(i['min_sj'])} / {fmt(i['avg_sj'])} | {i['inverted']} | {edges(i)} | "
            f"{fmt(o['min_sj'])} / {fmt(o['avg_sj'])} | {o['inverted']} | {edges(o)} | {h['boundary_deviation']:.2e} | "
            f"{h['seconds']:.2f} | {stages or '-'}{' (kept input)' if h['kept_input'] else ''} | "
            f"{(fmt(ec['min_sj']) + ' / ' + fmt(ec['avg_sj']) + ', ' + format(ec['min_edge_ratio'], '.3g') + ' / ' + cond(ec)) if ec else ''} | "
            f"{(fmt(lap['min_sj']) + ' / ' + fmt(lap['avg_sj']) + ' (' + str(lap['inverted']) + '), ' + format(lap['min_edge_ratio'], '.3g')) if lap else 'n/a'} |")
    return "\n".join(lines)


def perturbed_markdown(rows):
    lines = ["| mesh | amount | input min SJ | inv. | frame alone, paper setting (<= 2 it.): min SJ / inv. / it. | full pipeline: min / mean SJ / inv. |",
             "|---|---|---|---|---|---|"]
    held = total = 0
    for r in rows:
        for e in r.get("perturbed", []):
            f, a = e["frame_paper"], e["auto"]
            if e["input"]["inverted"] > 0:  # the claim is about copies the noise tangled
                total += 1
                held += f["output"]["inverted"] == 0
            lines.append(
                f"| {r['mesh']} | {e['amount']} | {fmt(e['input']['min_sj'])} | {e['input']['inverted']} | "
                f"{fmt(f['output']['min_sj'])} / {f['output']['inverted']} / {f['stages'][0]['iterations'] if f['stages'] else 0} | "
                f"{fmt(a['output']['min_sj'])} / {fmt(a['output']['avg_sj'])} / {a['output']['inverted']} |")
    return "\n".join(lines), held, total


# The best minimum published for each edge-cone input by any method
# ../shared/paper/PEERS.md lists (edge-cone itself, or a later method), and
# HexOpt's mid2Fem minimum (Tong & Zhang 2024): issue 17's bar.
BEST_PUBLISHED_MIN = {"block_in.mesh": 0.253, "block_stresstest_in.mesh": 0.250, "bunny_in.mesh": 0.651,
                      "cap_in.mesh": 0.114, "dragon_in.mesh": 0.102, "hanger_stresstest_in.mesh": 0.723,
                      "mid2Fem.mesh": 0.48}


def targets(rows, held, total):
    inv = [r["mesh"] for r in rows if r["hexframe"]["output"]["inverted"] > 0]
    lines = [f"- Zero inverted hexes on every mesh of the set: **{'met' if not inv else 'not met'}**"
             + ("" if not inv else f" (inverted remain in: {', '.join(inv)})") + "."]
    ec_rows = [r for r in rows if "edge_cone" in r]
    for r in ec_rows:
        h = r["hexframe"]
        o = h["output"]
        ratio_ok = o["min_edge_ratio"] >= min(r["input"]["min_edge_ratio"], 0.05) and o["collapsed"] == 0
        best = max(r["edge_cone"]["min_sj"], BEST_PUBLISHED_MIN.get(r["mesh"], 0.0))
        met = (o["min_sj"] >= best and o["avg_sj"] >= r["edge_cone"]["avg_sj"]
               and h["boundary_deviation"] <= 0.005 and ratio_ok)
        lines.append(f"- {r['mesh']}: min SJ {o['min_sj']:.3f} vs best published {best:.3f}, "
                     f"mean {o['avg_sj']:.3f} vs edge-cone {r['edge_cone']['avg_sj']:.3f}, "
                     f"edge ratio {o['min_edge_ratio']:.3f} (bound {min(r['input']['min_edge_ratio'], 0.05):.3f}), "
                     f"deviation {h['boundary_deviation']:.2e}: **{'met' if met else 'not met'}**.")
    for r in rows:
        if r["mesh"] == "mid2Fem.mesh":
            o = r["hexframe"]["output"]
            bar = BEST_PUBLISHED_MIN["mid2Fem.mesh"]
            lines.append(f"- mid2Fem.mesh: min SJ {o['min_sj']:.3f} vs HexOpt's {bar:.2f}: "
                         f"**{'met' if o['min_sj'] >= bar else 'not met'}**.")
    coll = [r["mesh"] for r in rows if r["hexframe"]["output"]["collapsed"] > r["input"]["collapsed"]]
    lines.append(f"- No collapsed hex (edge ratio < 1e-3) that the input did not have: **{'met' if not coll else 'not met'}**"
                 + ("" if not coll else f" ({', '.join(coll)})") + ".")
    lines.append(f"- The paper's claim (frame stage alone, <= 2 iterations, makes perturbed valid meshes inversion-free): "
                 f"holds for **{held} of {total}** perturbed copies that the noise left with inverted hexes.")
    slow = [r for r in rows if r["input"]["hexes"] <= 12000 and r["hexframe"]["seconds"] > 5]
    lines.append(f"- A few seconds for 10k hexes: **{'met' if not slow else 'not met'}**"
                 + ("" if not slow else f" ({', '.join(r['mesh'] + ' ' + format(r['hexframe']['seconds'], '.1f') + ' s' for r in slow)})") + ".")
    return "\n".join(lines)


def plot(rows, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    chosen = [r for r in rows if "edge_cone" in r] or rows[:6]
    fig, axes = plt.subplots(2, (len(chosen) + 1) // 2, figsize=(4 * ((len(chosen) + 1) // 2), 6), squeeze=False)
    edges = [-1 + 0.1 * i for i in range(21)]
    for ax, r in zip(axes.flat, chosen):
        centers = [e + 0.05 for e in edges[:-1]]
        ax.bar(centers, r["input"]["histogram"], width=0.09, alpha=0.5, label="input")
        ax.bar(centers, r["hexframe"]["output"]["histogram"], width=0.09, alpha=0.5, label="hexframe")
        if "edge_cone" in r:
            ax.step(edges[:-1], r["edge_cone"]["histogram"], where="post", color="k", label="edge-cone")
        ax.set_yscale("log")
        ax.set_title(r["mesh"], fontsize=9)
        ax.set_xlabel("scaled Jacobian")
    axes.flat[0].legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.savefig(path, dpi=80)
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default=os.path.join(ROOT, "..", "shared", "data", "hex"))
    ap.add_argument("--cli", default=os.path.join(ROOT, "build", "bin", "hexframe"))
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--no-perturbed", action="store_true")
    ap.add_argument("--perturb-max-hexes", type=int, default=50000,
                    help="perturb only meshes up to this size (default 50000)")
    ap.add_argument("--no-docs", action="store_true", help="save bench/results/dataset.json and print, do not rewrite docs/")
    ap.add_argument("--from-json", action="store_true",
                    help="render the tables from bench/results/dataset.json without running")
    ap.add_argument("--note", default="", help="a line about the run (machine load) for the docs")
    a = ap.parse_args()
    names = sorted(n for n in os.listdir(a.data) if re.search(r"\.(msh|mesh|vtk)$", n) and not n.endswith("_out.mesh"))
    if a.only:
        names = [n for n in names if any(o in n for o in a.only)]
    rows = []
    if a.from_json:
        with open(os.path.join(HERE, "results", "dataset.json")) as f:
            rows = json.load(f)
        names = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in names:
            print(f"{n} ...", file=sys.stderr, flush=True)
            try:
                rows.append(bench_mesh(a.cli, a.data, n, tmp, not a.no_perturbed, a.perturb_max_hexes))
            except RuntimeError as e:
                print(f"  skipped: {e}", file=sys.stderr)
    main_table = markdown(rows)
    pert_table, held, total = perturbed_markdown(rows)
    text = "\n\n".join(([a.note] if a.note else []) + [main_table, "Perturbed copies of the valid meshes (seed 1):", pert_table,
                        "Targets:", targets(rows, held, total)])
    print(text)
    if not a.from_json:
        os.makedirs(os.path.join(HERE, "results"), exist_ok=True)
        with open(os.path.join(HERE, "results", "dataset.json"), "w") as f:
            json.dump(rows, f, indent=1)
    if a.no_docs:
        return 0
    plot(rows, os.path.join(ROOT, "docs", "img", "sj_histograms.png"))
    doc = os.path.join(ROOT, "docs", "BENCHMARKS.md")
    body = open(doc).read() if os.path.exists(doc) else "# Benchmarks\n\n<!-- dataset:begin -->\n<!-- dataset:end -->\n"
    body = re.sub(r"<!-- dataset:begin -->.*<!-- dataset:end -->",
                  lambda _: "<!-- dataset:begin -->\n" + text + "\n<!-- dataset:end -->", body, flags=re.S)
    with open(doc, "w") as f:
        f.write(body)
    return 0


if __name__ == "__main__":
    sys.exit(main())

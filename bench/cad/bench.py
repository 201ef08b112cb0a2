"""Real CAD parts through hexframe-gmsh: bench/cad/manifest.json's parts, each
at its three --size values, with `--generate subdivision`.

Per run: Gmsh's generation time, hexframe's time (read + core + write-back,
as hexframe-gmsh reports them), inverted hexes before and after, min and mean
scaled Jacobian after, CAD deviation (largest distance of a written boundary
node from its CAD entity, relative to the bounding-box diagonal), nodes left
off the CAD, the CAD queries made, the wall and CPU time of the whole command
(user + system, all threads), the load average, and its exit code. Results: bench/results/cad_parts.json; with --markdown, the
table for docs/BENCHMARKS.md on stdout.

usage: /usr/bin/python3 bench/cad/bench.py [--bin build/bin/hexframe-gmsh]
           [--only NAME,...] [--sizes-index 0,1,2] [--timeout 600] [--markdown] [--from-json]
Run bench/cad/fetch_parts.py first.
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
RESULTS = os.path.join(ROOT, "bench", "results", "cad_parts.json")


def run_one(binary, path, size, timeout, extra):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out.msh")
        rep = os.path.join(tmp, "report.json")
        cmd = [binary, path, "--generate", "subdivision", "-o", out, "--report", rep, "--quiet"]
        if size > 0:
            cmd += ["--size", repr(size)]
        cmd += extra
        t0 = time.time()
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return {"exit": "timeout", "wall_s": timeout}
        wall = time.time() - t0
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
        row = {"exit": p.returncode, "wall_s": round(wall, 2), "cpu_s": round(cpu, 2),
               "load_before": round(os.getloadavg()[0], 2)}
        if p.returncode not in (0, 3) or not os.path.exists(rep):
            row["stderr"] = p.stderr.strip()[-300:]
            return row
        with open(rep) as f:
            r = json.load(f)
        g = r.get("gmsh", {})
        row.update({
            "hexes": r["hexes"],
            "seconds_generate": round(r.get("seconds_generate", 0), 2),
            "seconds_hexframe": round(g.get("seconds_read", 0) + g.get("seconds_core", 0) +
                                      g.get("seconds_write", 0), 2),
            "inverted_before": r["input"]["inverted"],
            "inverted_after": r["output"]["inverted"],
            "min_sj_before": r["input"]["min_sj"],
            "min_sj_after": r["output"]["min_sj"],
            "mean_sj_after": r["output"]["avg_sj"],
            "edge_ratio_before": r["input"].get("min_edge_ratio"),
            "edge_ratio_after": r["output"].get("min_edge_ratio"),
            "collapsed_after": r["output"].get("collapsed"),
            "max_condition_after": r["output"].get("max_condition"),
            "cad_deviation": g.get("cad_deviation"),
            "nodes_off_cad": g.get("nodes_off_cad"),
            "cad_queries": g.get("cad_queries"),
            "kept_input": r["kept_input"],
            "message": r["message"],
        })
        return row


def fmt(x, spec):
    return "" if x is None else format(x, spec)


def cond(c):
    """1e30 is the report's infinity (an inverted frame)."""
    return "" if c is None else ("inf" if c >= 1e30 else format(c, ".3g"))


def markdown(rows):
    lines = ["| part | --size | hexes | Gmsh s | hexframe s | command wall / CPU s | "
             "inverted before -> after | min SJ after | mean SJ after | edge ratio before -> after "
             "/ collapsed / max cond. | CAD deviation | nodes off CAD |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        size = "default" if r["size"] == 0 else repr(r["size"])
        if "hexes" not in r:
            lines.append("| %s | %s | | | | | exit %s | | | | | |" % (r["part"], size, r["exit"]))
            continue
        lines.append("| %s | %s | %d | %.2f | %.2f | %.1f / %.1f | %d -> %d | %s | %s | %s -> %s / %s / %s | %s | %s |" % (
            r["part"], size, r["hexes"], r["seconds_generate"], r["seconds_hexframe"],
            r["wall_s"], r["cpu_s"],
            r["inverted_before"], r["inverted_after"], fmt(r["min_sj_after"], ".3f"),
            fmt(r["mean_sj_after"], ".3f"), fmt(r.get("edge_ratio_before"), ".3g"),
            fmt(r.get("edge_ratio_after"), ".3g"), r.get("collapsed_after", ""),
            cond(r.get("max_condition_after")), fmt(r["cad_deviation"], ".1e"),
            "" if r["nodes_off_cad"] is None else r["nodes_off_cad"]))
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin", "hexframe-gmsh"))
    ap.add_argument("--only", default="")
    ap.add_argument("--sizes-index", default="0,1,2")
    ap.add_argument("--timeout", type=float, default=600)
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--extra", default="", help="more hexframe-gmsh options, space-separated")
    ap.add_argument("--from-json", action="store_true",
                    help="print the table of bench/results/cad_parts.json without running")
    a = ap.parse_args()
    if a.from_json:
        with open(RESULTS) as f:
            print(markdown(json.load(f)["runs"]))
        return 0
    with open(os.path.join(HERE, "manifest.json")) as f:
        parts = json.load(f)["parts"]
    only = set(filter(None, a.only.split(",")))
    which = [int(i) for i in a.sizes_index.split(",") if i != ""]
    rows = []
    for part in parts:
        if only and part["name"] not in only:
            continue
        path = os.path.join(HERE, "parts", part["file"])
        if not os.path.exists(path):
            print("%s: missing, run bench/cad/fetch_parts.py" % path, file=sys.stderr)
            return 1
        for i in which:
            size = part["sizes"][i]
            row = {"part": part["name"], "size": size}
            row.update(run_one(a.bin, path, size, a.timeout, a.extra.split()))
            rows.append(row)
            print(json.dumps(row), file=sys.stderr, flush=True)
    os.makedirs(os.path.dirname(RESULTS), exist_ok=True)
    with open(RESULTS, "w") as f:
        json.dump({"binary": a.bin, "runs": rows}, f, indent=1)
    if a.markdown:
        print(markdown(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""hexframe at scale: time and memory per phase on 100k / 300k / 1M-hex Gmsh meshes.

Input: the flange meshes of bench/make_scale_meshes.py (bench/work/flange_<label>.msh,
binary MSH 4.1) and its record bench/work/scale_meshes.json (Gmsh's generation
time and Relocate3D's time of the same mesh, in the same Gmsh process).

Per size, every command under /usr/bin/time -v (wall, user+sys CPU, peak RSS):
  quality   `hexframe quality MESH --json`: read + validate + topology + quality
  convert   `hexframe convert MESH OUT.msh`: read + validate + topology + write
            (so write ~= convert - quality)
  optimize  `hexframe optimize MESH -o OUT --report R.json` with default options:
            end to end. From the report: each stage's seconds and iterations,
            and "setup" = report seconds - sum of stages (topology,
            boundary classification, reference surface, quality and deviation
            checks inside the pipeline); "io" = end-to-end wall - report seconds.
  frame probe  `hexframe optimize MESH --method frame --max-iter 2`: auto skips the
            frame stage on these meshes, so this measures it alone: seconds per
            iteration and the linear solver's CG iterations per solve.
The output and Relocate3D's result are measured with the same `hexframe quality`.

Results merge into bench/work/scale_bench.json (one entry per size, so sizes
can be run separately). --update-docs writes the table between
<!-- scale:begin --> and <!-- scale:end --> in the "## Scale" section of
docs/BENCHMARKS.md and the plot docs/img/scale.png (log-log time vs hexes).

    /usr/bin/python3 bench/scale_bench.py [--build build-scale] [--only 100k,300k]
        [--time-limit S] [--no-frame-probe] [--table-only | --refresh-gmsh] [--update-docs]

Cost: hexframe's run time per size (minutes at 1M); run the 1M case alone.
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
WORK = os.path.join(HERE, "work")
DOC = os.path.join(ROOT, "docs", "BENCHMARKS.md")
PLOT = os.path.join(ROOT, "docs", "img", "scale.png")
RESULTS = os.path.join(WORK, "scale_bench.json")
BEGIN, END = "<!-- scale:begin -->", "<!-- scale:end -->"
FRAME_PROBE_ITERS = 2


def timed(cmd):
    """Runs cmd under /usr/bin/time -v; returns (stdout, wall, cpu, rss_mb, returncode)."""
    with tempfile.NamedTemporaryFile("r", suffix=".time") as tf:
        p = subprocess.run(["/usr/bin/time", "-v", "-o", tf.name] + cmd, capture_output=True, text=True)
        text = tf.read()

    def field(name):
        m = re.search(r"^\s*" + re.escape(name) + r":\s*(.+)$", text, re.M)
        return m.group(1).strip() if m else None
    wall = field("Elapsed (wall clock) time (h:mm:ss or m:ss)")
    secs = 0.0
    for part in wall.split(":"):
        secs = secs * 60 + float(part)
    cpu = float(field("User time (seconds)")) + float(field("System time (seconds)"))
    rss = int(field("Maximum resident set size (kbytes)")) / 1024.0
    if p.returncode not in (0, 3):
        sys.stderr.write(p.stderr)
        raise RuntimeError("%s failed with %d" % (" ".join(cmd), p.returncode))
    return p.stdout, secs, cpu, rss, p.returncode


def gmsh_fields(mesh_rec):
    return {k: mesh_rec.get(k) for k in ("generate_s", "generate_cpu_s", "relocate_s", "relocate_cpu_s",
                                         "mesh_size", "loadavg_1min", "generated_at", "generate_runs_s", "timed_at",
                                         "timed_loadavg_1min")}


def refresh_gmsh(cli, r, mesh_rec):
    """Gmsh's figures of the same mesh from a later make_scale_meshes.py run."""
    if mesh_rec["hexes"] != r["hexes"]:
        raise RuntimeError("%s: the mesh now has %d hexes, the stored run %d" % (
            r["label"], mesh_rec["hexes"], r["hexes"]))
    r["gmsh"] = gmsh_fields(mesh_rec)
    if mesh_rec.get("relocate_path"):
        out, _, _, _, _ = timed([cli, "quality", os.path.join(HERE, mesh_rec["relocate_path"]), "--json"])
        r["relocate3d"] = json.loads(out)


def run_frame_probe(cli, label, mesh):
    """The frame stage alone for FRAME_PROBE_ITERS iterations (auto skips it on these meshes):
    its seconds per iteration and the linear solver's iterations per solve."""
    outp = os.path.join(WORK, "flange_%s_frame_probe.msh" % label)
    rep = os.path.join(WORK, "flange_%s_frame_probe.json" % label)
    _, w, c, m, _ = timed([cli, "optimize", mesh, "-o", outp, "--method", "frame", "--max-iter",
                           str(FRAME_PROBE_ITERS), "--report", rep, "--quiet"])
    with open(rep) as f:
        st = [s for s in json.load(f)["stages"] if s["name"] == "frame"][0]
    os.remove(outp)
    print("%s: frame probe %d it. in %.2f s, solver iterations %s" % (
        label, st["iterations"], st["seconds"], st["solver_iterations"]), flush=True)
    return {"wall": w, "cpu": c, "rss_mb": m, "iterations": st["iterations"], "seconds": st["seconds"],
            "solver_iterations": st["solver_iterations"], "solver_seconds": st["solver_seconds"]}


def run_size(cli, label, mesh_rec, time_limit, frame_probe=True):
    mesh = os.path.join(HERE, mesh_rec["path"])
    r = {"label": label, "hexes": mesh_rec["hexes"], "started_at": time.strftime("%Y-%m-%d %H:%M:%S"),
         "loadavg_before": os.getloadavg()[0], "gmsh": gmsh_fields(mesh_rec)}
    out, w, c, m, _ = timed([cli, "quality", mesh, "--json"])
    r["input"] = json.loads(out)
    r["quality_cmd"] = {"wall": w, "cpu": c, "rss_mb": m}
    print("%s: quality (read+topology+quality) %.2f s wall, %.2f s cpu, %.0f MB" % (label, w, c, m), flush=True)
    conv = os.path.join(WORK, "flange_%s_convert.msh" % label)
    _, w, c, m, _ = timed([cli, "convert", mesh, conv])
    r["convert_cmd"] = {"wall": w, "cpu": c, "rss_mb": m}
    print("%s: convert (read+topology+write) %.2f s wall, %.2f s cpu, %.0f MB" % (label, w, c, m), flush=True)
    os.remove(conv)
    outp = os.path.join(WORK, "flange_%s_hexframe.msh" % label)
    rep = os.path.join(WORK, "flange_%s_report.json" % label)
    cmd = [cli, "optimize", mesh, "-o", outp, "--report", rep, "--quiet"]
    if time_limit > 0:
        cmd += ["--time-limit", str(time_limit)]
    _, w, c, m, rc = timed(cmd)
    with open(rep) as f:
        report = json.load(f)
    r["optimize_cmd"] = {"wall": w, "cpu": c, "rss_mb": m, "exit": rc, "time_limit": time_limit}
    r["report"] = {"seconds": report["seconds"], "kept_input": report["kept_input"],
                   "cancelled": report["cancelled"], "message": report["message"],
                   "stages": [{k: s[k] for k in ("name", "iterations", "seconds", "note")}
                              for s in report["stages"]]}
    print("%s: optimize %.2f s wall, %.2f s cpu, %.0f MB; %s" % (label, w, c, m, report["message"]), flush=True)
    out, _, _, _, _ = timed([cli, "quality", outp, "--json"])
    r["output"] = json.loads(out)
    if mesh_rec.get("relocate_path"):
        out, _, _, _, _ = timed([cli, "quality", os.path.join(HERE, mesh_rec["relocate_path"]), "--json"])
        r["relocate3d"] = json.loads(out)
    if frame_probe:
        r["frame_probe"] = run_frame_probe(cli, label, mesh)
    r["loadavg_after"] = os.getloadavg()[0]
    r["git"] = subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"], capture_output=True,
                              text=True).stdout.strip()
    return r


def derived(r):
    """Phase times (wall seconds) from one size's record."""
    opt, rep = r["optimize_cmd"], r["report"]
    stages = {s["name"]: s for s in rep["stages"]}
    stage_sum = sum(s["seconds"] for s in rep["stages"])
    return {
        "read_topo_quality": r["quality_cmd"]["wall"],
        "write": max(0.0, r["convert_cmd"]["wall"] - r["quality_cmd"]["wall"]),
        "setup": rep["seconds"] - stage_sum,
        "io": opt["wall"] - rep["seconds"],
        "stages": stages,
        "total": opt["wall"],
        "cpu": opt["cpu"],
    }


def growth(rs, key):
    """Exponent p of t ~ n^p between the smallest and largest size, and n log n's."""
    if len(rs) < 2:
        return None
    a, b = rs[0], rs[-1]
    ta, tb = key(a), key(b)
    if ta <= 0 or tb <= 0:
        return None
    na, nb = a["hexes"], b["hexes"]
    p = math.log(tb / ta) / math.log(nb / na)
    pnl = math.log((nb * math.log(nb)) / (na * math.log(na))) / math.log(nb / na)
    return p, pnl


def fmt(x, d=2):
    return "-" if x is None else ("%.*f" % (d, x))


def edge_cells(q):
    """hexframe's lowest edge ratio / collapsed hexes / largest condition number (1e30: infinite)."""
    if "min_edge_ratio" not in q:
        return "-"
    c = q["max_condition"]
    return "%.3g / %d / %s" % (q["min_edge_ratio"], q["collapsed"], "inf" if c >= 1e30 else "%.3g" % c)


def table(rs):
    lines = [
        "| hexes | read+topo+quality s | write s | setup s | frame s (it.) | untangle s | polish s (it.) | "
        "total wall s | total CPU s | peak RSS MB | Gmsh generate s (CPU) | Relocate3D s (CPU) | "
        "min SJ / mean SJ / inverted: input | Relocate3D | hexframe | hexframe edge ratio / coll. / cond. |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|---|---|"]
    for r in rs:
        d = derived(r)
        st = d["stages"]

        def stage(name, it=True):
            s = st.get(name)
            if not s:
                return "-"
            if s["note"] == "not needed":
                return "not needed"
            return "%.1f (%d)" % (s["seconds"], s["iterations"]) if it else "%.1f" % s["seconds"]
        g = r["gmsh"]
        rel = r.get("relocate3d")
        lines.append("| %d | %.2f | %.2f | %.2f | %s | %s | %s | %.1f | %.1f | %.0f | %s (%s) | %s | %s | %s | %s | %s |" % (
            r["hexes"], d["read_topo_quality"], d["write"], d["setup"], stage("frame"), stage("untangle", False),
            stage("polish"), d["total"], d["cpu"], r["optimize_cmd"]["rss_mb"], fmt(g.get("generate_s")),
            fmt(g.get("generate_cpu_s")),
            "%s (%s)" % (fmt(g.get("relocate_s")), fmt(g.get("relocate_cpu_s"))) if g.get("relocate_s") else "not run",
            "%.3f / %.3f / %d" % (r["input"]["min_sj"], r["input"]["avg_sj"], r["input"]["inverted"]),
            "%.3f / %.3f / %d" % (rel["min_sj"], rel["avg_sj"], rel["inverted"]) if rel else "-",
            "%.3f / %.3f / %d" % (r["output"]["min_sj"], r["output"]["avg_sj"], r["output"]["inverted"]),
            edge_cells(r["output"])))
    lines.append("")
    notes = []
    for r in rs:
        extra = []
        if r["report"]["cancelled"]:
            extra.append("stopped by --time-limit %g s" % r["optimize_cmd"]["time_limit"])
        if r["report"]["kept_input"]:
            extra.append("kept the input")
        for s in r["report"]["stages"]:
            if s["note"] and s["note"] != "not needed":
                extra.append("%s: %s" % (s["name"], s["note"]))
        notes.append("- %d hexes (run %s, load average %.1f before, %.1f after): %s" % (
            r["hexes"], r["started_at"], r["loadavg_before"], r["loadavg_after"], "; ".join(extra)))
    lines += notes
    lines.append("")
    lines.append("Columns (seconds are wall unless marked CPU): read+topo+quality = `hexframe quality` end to "
                 "end; write = `hexframe convert` minus that; setup = the report's total minus its stages "
                 "(topology, classification, reference surface, quality and deviation checks); frame, "
                 "untangle, polish = the report's stage times (iterations); total = `hexframe optimize` "
                 "end to end under /usr/bin/time -v, with its user+sys CPU and peak RSS; Gmsh generate = "
                 "`generate(3)` of the same mesh; Relocate3D = `optimize(\"Relocate3D\", False, 5)` on it; "
                 "quality by `hexframe quality` of each written mesh.")
    lines.append("")
    probes = [r for r in rs if r.get("frame_probe")]
    if probes:
        lines.append("Linear solver (the frame stage alone, `--method frame --max-iter %d`, since auto "
                     "skips it on these meshes): CG iterations per solve, frame seconds per iteration, "
                     "peak RSS:" % FRAME_PROBE_ITERS)
        for r in probes:
            fp = r["frame_probe"]
            lines.append("- %d hexes: CG %s; %.1f s per iteration (solver %.1f s in all); %.0f MB" % (
                r["hexes"], "/".join(str(i) for i in fp["solver_iterations"]) or "none",
                fp["seconds"] / max(1, fp["iterations"]), fp["solver_seconds"], fp["rss_mb"]))
    else:
        lines.append("Linear solver: no frame-stage probe in these runs (run without --no-frame-probe).")
    lines.append("")
    lines.append("Targets:")
    big = [r for r in rs if r["hexes"] >= 900000]
    if big:
        r = big[-1]
        ok_t = r["optimize_cmd"]["wall"] < 60 and not r["report"]["cancelled"]
        ok_m = r["optimize_cmd"]["rss_mb"] < 4096
        lines.append("- 1M hexes end to end under 60 s: %s (%d hexes: %.1f s wall, %.1f s CPU%s)" % (
            "met" if ok_t else "NOT met", r["hexes"], r["optimize_cmd"]["wall"], r["optimize_cmd"]["cpu"],
            ", cut by the time limit" if r["report"]["cancelled"] else ""))
        lines.append("- peak memory under 4 GB at 1M: %s (%.0f MB)" % ("met" if ok_m else "NOT met",
                                                                  r["optimize_cmd"]["rss_mb"]))
    else:
        lines.append("- 1M hexes under 60 s and 4 GB: not measured")
    for r in rs:
        g = r["gmsh"]
        if g.get("generate_s") is None:
            continue
        # Wall time is what the user waits for; CPU time says whether the
        # second core is what makes the difference (Gmsh generates on one).
        ok_w = r["optimize_cmd"]["wall"] <= g["generate_s"]
        ok_c = r["optimize_cmd"]["cpu"] <= g["generate_cpu_s"]
        lines.append("- total at most Gmsh's generation time, %d hexes: wall %s (%.1f vs %.1f s); "
                     "CPU %s (%.1f vs %.1f s)" % (
                         r["hexes"], "met" if ok_w else "NOT met", r["optimize_cmd"]["wall"], g["generate_s"],
                         "met" if ok_c else "NOT met", r["optimize_cmd"]["cpu"], g["generate_cpu_s"]))
    full = [r for r in rs if not r["report"]["cancelled"]]
    gr = growth(full, lambda r: r["optimize_cmd"]["cpu"])
    if gr:
        p, pnl = gr
        lines.append("- growth no faster than n log n from %d to %d hexes (CPU time, runs not cut): %s "
                     "(t ~ n^%.2f; n log n is n^%.2f here)" % (full[0]["hexes"], full[-1]["hexes"],
                                                                "met" if p <= pnl + 0.05 else "NOT met", p, pnl))
    else:
        lines.append("- growth: not measured (fewer than two complete runs)")
    return "\n".join(lines)


def plot(rs):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = [r["hexes"] for r in rs]
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.loglog(n, [r["optimize_cmd"]["wall"] for r in rs], "o-", label="hexframe end to end (wall)")
    ax.loglog(n, [r["optimize_cmd"]["cpu"] for r in rs], "o--", label="hexframe end to end (CPU)")
    for name in ("frame", "polish"):
        ys = [derived(r)["stages"].get(name, {}).get("seconds", 0) for r in rs]
        if any(y > 0 for y in ys):
            ax.loglog(n, [max(y, 1e-3) for y in ys], ".-", label="hexframe %s stage (wall)" % name)
    ax.loglog(n, [r["quality_cmd"]["wall"] for r in rs], ".-", label="read+topology+quality (wall)")
    if all(r["gmsh"].get("generate_s") for r in rs):
        ax.loglog(n, [r["gmsh"]["generate_s"] for r in rs], "s-", label="Gmsh generate(3) (wall)")
        ax.loglog(n, [r["gmsh"]["generate_cpu_s"] for r in rs], "s--", label="Gmsh generate(3) (CPU)")
    rel = [(r["hexes"], r["gmsh"]["relocate_s"]) for r in rs if r["gmsh"].get("relocate_s")]
    if rel:
        ax.loglog([a for a, _ in rel], [b for _, b in rel], "^-", label="Gmsh Relocate3D (wall)")
    for r in rs:
        if r["report"]["cancelled"]:
            ax.annotate("cut by --time-limit", (r["hexes"], r["optimize_cmd"]["wall"]), fontsize=7,
                        xytext=(-90, 8), textcoords="offset points")
    ref = rs[0]["optimize_cmd"]["cpu"]
    ax.loglog(n, [ref * x / n[0] for x in n], "k:", lw=0.8, label="slope n")
    ax.loglog(n, [ref * x * math.log(x) / (n[0] * math.log(n[0])) for x in n], "k-.", lw=0.8, label="slope n log n")
    ax.axhline(60, color="r", lw=0.6)
    ax.set_xlabel("hexes")
    ax.set_ylabel("seconds")
    ax.set_title("hexframe on Gmsh subdivision flange meshes (2 shared cores)")
    ax.legend(fontsize=7)
    ax.grid(True, which="both", lw=0.3)
    os.makedirs(os.path.dirname(PLOT), exist_ok=True)
    fig.tight_layout()
    fig.savefig(PLOT, dpi=110)


def update_docs(rs, build):
    with open(DOC) as f:
        text = f.read()
    body = table(rs)
    block = BEGIN + "\n" + body + "\n" + END
    if BEGIN in text and END in text:
        text = text[:text.index(BEGIN)] + block + text[text.index(END) + len(END):]
    else:
        section = ("\n## Scale (`bench/scale_bench.py`)\n\n"
                   "`/usr/bin/python3 bench/make_scale_meshes.py` makes all-hex Gmsh subdivision meshes of a\n"
                   "flange with six bolt holes (about 100k, 300k and 1M hexes; binary MSH 4.1) and times\n"
                   "Gmsh's `generate(3)` and `optimize(\"Relocate3D\", False, 5)` on them in one process;\n"
                   "`/usr/bin/python3 bench/scale_bench.py --build %s --update-docs` times hexframe's CLI per\n"
                   "phase under `/usr/bin/time -v` (wall, user+sys CPU, peak RSS) with default options.\n"
                   "Quality is `hexframe quality` on each written mesh. The machine has 2 cores shared with\n"
                   "other jobs; the load average of each run is given, and CPU time is less sensitive\n"
                   "to load than wall time. Profile and design notes: [SCALING.md](SCALING.md).\n\n"
                   % os.path.basename(build) + block + "\n\n![time vs hexes](img/scale.png)\n")
        text = text.rstrip("\n") + "\n" + section
    with open(DOC, "w") as f:
        f.write(text)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build-scale"))
    ap.add_argument("--only", default="", help="labels to run (default all in scale_meshes.json)")
    ap.add_argument("--time-limit", type=float, default=0, help="hexframe --time-limit (0: none)")
    ap.add_argument("--table-only", action="store_true", help="no runs: table from the stored results")
    ap.add_argument("--refresh-gmsh", action="store_true",
                    help="no hexframe runs: take Gmsh's figures (and Relocate3D's quality) of the stored "
                         "sizes from scale_meshes.json again")
    ap.add_argument("--no-frame-probe", action="store_true",
                    help="skip the frame-stage probe (solver iterations; ~35 s CPU at 1M)")
    ap.add_argument("--update-docs", action="store_true")
    args = ap.parse_args(argv)
    cli = os.path.join(os.path.abspath(args.build), "bin", "hexframe")
    with open(os.path.join(WORK, "scale_meshes.json")) as f:
        meshes = json.load(f)
    results = {}
    if os.path.exists(RESULTS):
        with open(RESULTS) as f:
            results = json.load(f)
    if args.refresh_gmsh:
        for label, r in results.items():
            if label in meshes:
                refresh_gmsh(cli, r, meshes[label])
        with open(RESULTS + ".tmp", "w") as f:
            json.dump(results, f, indent=1)
        os.replace(RESULTS + ".tmp", RESULTS)
    elif not args.table_only:
        only = set(filter(None, args.only.split(",")))
        for label, rec in sorted(meshes.items(), key=lambda kv: kv[1]["hexes"]):
            if only and label not in only:
                continue
            r = run_size(cli, label, rec, args.time_limit, frame_probe=not args.no_frame_probe)
            # Merge with what other runs stored meanwhile (sizes run in parallel).
            if os.path.exists(RESULTS):
                with open(RESULTS) as f:
                    results = json.load(f)
            results[label] = r
            with open(RESULTS + ".tmp", "w") as f:
                json.dump(results, f, indent=1)
            os.replace(RESULTS + ".tmp", RESULTS)
    rs = sorted(results.values(), key=lambda r: r["hexes"])
    print(table(rs))
    if args.update_docs and rs:
        update_docs(rs, args.build)
        plot(rs)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

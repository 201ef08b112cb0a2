// The CLI's promises about data and work, through the hexframe binary:
// - outputs are written atomically (old file or complete new one, even when
//   the process is killed mid-write), no temporary is left by a normal run,
//   the input is never overwritten unless --in-place;
// - SIGINT during optimization stops with exit 130 and writes nothing;
// - --time-limit stops a long run, reports it, and the output is no worse;
// - results do not depend on scale (1e-5 and 1e5 against 1) and coincident
//   vertices produce no NaN;
// - --threads 1 runs on one thread.
// Meshes are grids written here as MEDIT text (cli_support.h).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.h"

namespace fs = std::filesystem;
using namespace hexframe::test;

namespace {

std::string opt(const std::string& in, const std::string& out, const std::string& flags = "") {
  return "optimize --quiet " + flags + (flags.empty() ? "" : " ") + quoted(in) + " -o " + quoted(out);
}

// Vertex coordinates of a MEDIT file written by hexframe.
std::vector<std::array<double, 3>> medit_points(const std::string& text) {
  std::istringstream in(text);
  std::string word;
  while (in >> word && word != "Vertices") {
  }
  std::size_t n = 0;
  in >> n;
  std::vector<std::array<double, 3>> pts(n);
  int ref;
  for (auto& p : pts) in >> p[0] >> p[1] >> p[2] >> ref;
  EXPECT_TRUE(in) << "could not read the vertices back";
  return pts;
}

Grid perturbed_grid(int n, double amount) {
  Grid g = grid(n);
  perturb_interior(g, n, amount);
  return g;
}

TEST(CliFiles, InputNeverOverwrittenWithoutInPlace) {
  TempDir dir;
  const Grid g = perturbed_grid(3, 0.35);
  const std::string in = dir.file("in.mesh"), text = medit(g.pts, g.hexes);
  write_text(in, text);
  for (const std::string& same : {in, dir.file("./in.mesh"), dir.file("sub/../in.mesh")}) {
    fs::create_directories(dir.file("sub"));
    const CliResult r = cli(opt(in, same));
    EXPECT_EQ(r.code, 2) << same << ": " << r.output;
    EXPECT_NE(r.output.find("in.mesh"), std::string::npos) << r.output;
    EXPECT_EQ(read_text(in), text);
  }
  // convert onto itself is refused too
  EXPECT_EQ(cli("convert " + quoted(in) + " " + quoted(in)).code, 2);
  EXPECT_EQ(read_text(in), text);
  // --in-place does overwrite, atomically, and leaves no temporary
  const CliResult r = cli(opt(in, in, "--in-place"));
  EXPECT_TRUE(r.code == 0 || r.code == 3) << r.output;
  EXPECT_NE(read_text(in), text);
  EXPECT_EQ(quality(in).code, 0);
  EXPECT_TRUE(temp_files(dir.path()).empty());
}

TEST(CliFiles, NormalRunsLeaveNoTemporaryAndReplaceTheOldOutput) {
  TempDir dir;
  const Grid g = perturbed_grid(3, 0.35);
  const std::string in = dir.file("in.mesh");
  write_text(in, medit(g.pts, g.hexes));
  for (const std::string out : {"out.mesh", "out.vtk", "out.msh"}) {
    write_text(dir.file(out), "old contents\n");
    const CliResult r = cli(opt(in, dir.file(out), "--report " + quoted(dir.file("report.json"))));
    EXPECT_TRUE(r.code == 0 || r.code == 3) << r.output;
    EXPECT_EQ(quality(dir.file(out)).code, 0) << out;
    EXPECT_EQ(cli("convert " + quoted(in) + " " + quoted(dir.file("c-" + out))).code, 0);
  }
  EXPECT_TRUE(temp_files(dir.path()).empty());
  // an output in a missing directory: exit 2, one line, nothing created
  const CliResult bad = cli(opt(in, dir.file("nowhere/out.mesh")));
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_EQ(bad.output.find('\n'), bad.output.size() - 1) << bad.output;
  EXPECT_FALSE(fs::exists(dir.file("nowhere")));
  // an output that is a directory is refused and stays an empty directory
  fs::create_directory(dir.file("d.mesh"));
  EXPECT_EQ(cli(opt(in, dir.file("d.mesh"))).code, 2);
  EXPECT_TRUE(fs::is_directory(dir.file("d.mesh")) && fs::is_empty(dir.file("d.mesh")));
  EXPECT_TRUE(temp_files(dir.path()).empty());
}

// A large grid converted over an existing file, killed mid-write: the target
// is the old file or the complete new one, never a mix or a prefix.
TEST(CliFiles, KilledMidWriteLeavesOldOrCompleteNewFile) {
  TempDir dir;
  const Grid g = perturbed_grid(40, 0.2);  // 68921 vertices, 64000 hexes, ~6 MB of VTK
  const std::string in = dir.file("big.mesh");
  write_text(in, medit(g.pts, g.hexes));
  const std::string reference = dir.file("reference.vtk");
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(cli("convert " + quoted(in) + " " + quoted(reference)).code, 0);
  // how long a whole run takes here: the kills below are spread over it
  const double run_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const std::string fresh = read_text(reference);
  const std::string old = "# vtk DataFile Version 3.0\nthe old file\n";
  const std::string target = dir.file("target.vtk");

  // 1. Deterministic: a file-size limit below the output's size kills the
  // writer with SIGXFSZ in the middle of writing its temporary.
  write_text(target, old);
  std::string output;
  const int code = run("ulimit -f 1024; exec " + quoted(HEXFRAME_CLI) + " convert " + quoted(in) + " " +
                           quoted(target),
                       &output);
  EXPECT_NE(code, 0) << output;
  EXPECT_EQ(read_text(target), old) << "a killed write touched the target";
  // the killed run's partial temporary is what a kill leaves; it is not the target
  for (const std::string& t : temp_files(dir.path())) {
    EXPECT_LT(fs::file_size(dir.file(t)), fresh.size());
    fs::remove(dir.file(t));
  }

  // 2. SIGKILL at a range of moments: before, during and after the write
  // (the output is written in the last part of a run).
  int old_seen = 0, new_seen = 0;
  for (double fraction : {0.0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 1.0, 1.1, 1.5}) {
    const int delay_ms = static_cast<int>(fraction * run_ms);
    write_text(target, old);
    const std::string script = quoted(HEXFRAME_CLI) + " convert " + quoted(in) + " " + quoted(target) +
                               " & pid=$!; sleep " + std::to_string(delay_ms / 1000.0) +
                               "; kill -9 $pid 2>/dev/null; wait $pid";
    run(script);
    const std::string now = read_text(target);
    EXPECT_TRUE(now == old || now == fresh) << "delay " << delay_ms << " ms: target has " << now.size()
                                            << " bytes, neither the old (" << old.size()
                                            << ") nor the new (" << fresh.size() << ") file";
    old_seen += now == old;
    new_seen += now == fresh;
    for (const std::string& t : temp_files(dir.path())) fs::remove(dir.file(t));
  }
  std::cout << "[kill] target was the old file " << old_seen << " times, the new one " << new_seen << " times\n";
  // 3. A normal run over the old file: the new file, no temporary.
  write_text(target, old);
  ASSERT_EQ(cli("convert " + quoted(in) + " " + quoted(target)).code, 0);
  EXPECT_EQ(read_text(target), fresh);
  EXPECT_TRUE(temp_files(dir.path()).empty());
}

// SIGINT while the optimizer runs: exit 130, "nothing written", the old
// output untouched, no temporary.
TEST(CliSignals, SigintStopsCleanlyWithNothingWritten) {
  TempDir dir;
  const Grid g = perturbed_grid(30, 0.45);
  const std::string in = dir.file("in.mesh"), out = dir.file("out.mesh"), err = dir.file("err.txt");
  write_text(in, medit(g.pts, g.hexes));
  write_text(out, "old output\n");
  // wait for the first progress line (the optimizer is running), then SIGINT
  const std::string script = quoted(HEXFRAME_CLI) + " optimize " + quoted(in) + " -o " + quoted(out) + " 2> " +
                             quoted(err) + " & pid=$!; i=0; while ! grep -q iteration " + quoted(err) +
                             " && kill -0 $pid 2>/dev/null && [ $i -lt 6000 ]; do sleep 0.05; i=$((i+1)); done;"
                             " kill -INT $pid; wait $pid; echo \"exit=$?\"";
  std::string output;
  run(script, &output);
  const std::string log = read_text(err);
  ASSERT_NE(log.find("iteration"), std::string::npos) << "the run never reported progress: " << log;
  EXPECT_NE(output.find("exit=130"), std::string::npos) << output << "\n" << log;
  EXPECT_NE(log.find("interrupted; nothing written"), std::string::npos) << log;
  EXPECT_EQ(read_text(out), "old output\n");
  EXPECT_TRUE(temp_files(dir.path()).empty());
}

// --time-limit: a run on a perturbed 30x30x30 grid with a tiny limit says it
// stopped, exits 0 or 3 by the output's inverted count, and is never worse.
TEST(CliLimits, TimeLimitStopsAndNeverWorse) {
  TempDir dir;
  const Grid g = perturbed_grid(30, 0.45);
  const std::string in = dir.file("in.mesh");
  write_text(in, medit(g.pts, g.hexes));
  const Quality before = quality(in);
  ASSERT_EQ(before.code, 0);
  for (const std::string limit : {"0.001", "0.5", "3"}) {
    SCOPED_TRACE(limit);
    const std::string out = dir.file("out-" + limit + ".mesh"), report = dir.file("r-" + limit + ".json");
    const CliResult r = cli(opt(in, out, "--time-limit " + limit + " --report " + quoted(report)));
    EXPECT_TRUE(r.code == 0 || r.code == 3) << r.output;
    const std::string rep = read_text(report);
    const bool cancelled = rep.find("\"cancelled\":true") != std::string::npos;
    // the run's total time follows the stages array
    const double total = json_number(rep, "seconds", "],\"boundary_deviation\"");
    ASSERT_TRUE(std::isfinite(total)) << rep;
    if (limit == "0.001") {
      EXPECT_TRUE(cancelled) << rep;
    }
    std::cout << "[time-limit " << limit << " s] ran " << total << " s, cancelled " << cancelled << "\n";
    if (cancelled) {
      EXPECT_NE(rep.find("stopped early"), std::string::npos) << rep;
    }
    const Quality after = quality(out);
    ASSERT_EQ(after.code, 0);
    EXPECT_GE(after.min_sj, before.min_sj);
    EXPECT_LE(after.inverted, before.inverted);
    EXPECT_EQ(r.code == 3, after.inverted > 0);
  }
  // a bad limit is a usage error
  EXPECT_EQ(cli(opt(in, dir.file("x.mesh"), "--time-limit soon")).code, 2);
  EXPECT_FALSE(fs::exists(dir.file("x.mesh")));
}

// The most threads an optimize run had at once, sampled from /proc as fast
// as the shell can (a thread of a few milliseconds may slip through; a
// thread that was seen did exist).
int peak_threads(const std::string& flags, const std::string& in, const std::string& out) {
  const std::string script = quoted(HEXFRAME_CLI) + " " + opt(in, out, flags) +
                             " & pid=$!; max=0; while kill -0 $pid 2>/dev/null; do t=0;"
                             " while read -r k v; do [ \"$k\" = Threads: ] && t=$v; done < /proc/$pid/status 2>/dev/null;"
                             " [ \"$t\" -gt $max ] && max=$t; done; wait $pid; echo \"peak $max\"";
  std::string output;
  run(script, &output);
  const std::size_t at = output.rfind("peak ");
  return at == std::string::npos ? -1 : std::stoi(output.substr(at + 5));
}

// --threads 1 means one thread in every part of the run (the quality pass
// and the surface's BVH build took two before, whatever --threads said).
TEST(CliLimits, ThreadsOneRunsOnOneThread) {
  if (!std::ifstream("/proc/self/status")) GTEST_SKIP() << "no /proc to sample threads from";
  TempDir dir;
  // 64000 hexes and 38400 boundary triangles: above the sizes from which
  // the quality pass and the BVH build use a second thread.
  const Grid g = perturbed_grid(40, 0.2);
  const std::string in = dir.file("in.mesh");
  write_text(in, medit(g.pts, g.hexes));
  EXPECT_EQ(peak_threads("--threads 1 --polish-max-iter 4", in, dir.file("one.mesh")), 1);
  // The sampler sees threads: with two allowed, polish's pool runs for the
  // whole stage.
  EXPECT_GE(peak_threads("--threads 2 --polish-max-iter 4", in, dir.file("two.mesh")), 2);
}

// Scale: the same perturbed grid at 1e-5, 1 and 1e5 gives the same
// optimized vertices up to scale (relative 1e-6 of the diagonal) and the
// same min SJ (1e-6).
TEST(CliNumerics, ResultsDoNotDependOnScale) {
  TempDir dir;
  const int n = 5;
  const Grid g = perturbed_grid(n, 0.45);
  std::vector<std::vector<std::array<double, 3>>> results;
  std::vector<double> min_sj;
  const double scales[] = {1.0, 1e-5, 1e5};
  for (double s : scales) {
    Grid scaled = g;
    for (auto& p : scaled.pts)
      for (double& c : p) c *= s;
    const std::string tag = std::to_string(results.size());
    const std::string in = dir.file("in" + tag + ".mesh"), out = dir.file("out" + tag + ".mesh");
    write_text(in, medit(scaled.pts, scaled.hexes));
    const CliResult r = cli(opt(in, out, "--threads 1"));
    ASSERT_TRUE(r.code == 0 || r.code == 3) << r.output;
    results.push_back(medit_points(read_text(out)));
    for (auto& p : results.back())
      for (double& c : p) c /= s;
    min_sj.push_back(quality(out).min_sj);
  }
  const double diagonal = std::sqrt(3.0) * n;
  for (std::size_t k = 1; k < results.size(); ++k) {
    SCOPED_TRACE(scales[k]);
    ASSERT_EQ(results[k].size(), results[0].size());
    double worst = 0;
    for (std::size_t v = 0; v < results[0].size(); ++v)
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(results[k][v][c] - results[0][v][c]));
    EXPECT_LE(worst, 1e-6 * diagonal);
    EXPECT_NEAR(min_sj[k], min_sj[0], 1e-6);
  }
  // the optimizer did something (the comparison is not of unchanged inputs)
  EXPECT_NE(results[0], g.pts);
}

// Coincident vertices (an interior vertex on its neighbour, a whole hex
// collapsed to a point) at several scales: finite output, no NaN in the file
// or the report.
TEST(CliNumerics, CoincidentVerticesGiveNoNan) {
  TempDir dir;
  int idx = 0;
  for (double s : {1e-5, 1.0, 1e5}) {
    Grid g = perturbed_grid(4, 0.3);
    g.pts[31] = g.pts[32];  // interior (1,1,1) and (2,1,1) of a 4-grid: 31 = 1 + 5 * (1 + 5 * 1)
    for (int i : {82, 86, 87}) g.pts[i] = g.pts[81];  // the top face of hex (1,1,2) to one point
    for (auto& p : g.pts)
      for (double& c : p) c *= s;
    const std::string in = dir.file("c" + std::to_string(idx) + ".mesh");
    const std::string out = dir.file("o" + std::to_string(idx) + ".mesh");
    const std::string rep = dir.file("r" + std::to_string(idx++) + ".json");
    write_text(in, medit(g.pts, g.hexes));
    const Quality before = quality(in);
    ASSERT_EQ(before.code, 0) << before.json;
    const CliResult r = cli(opt(in, out, "--report " + quoted(rep)));
    EXPECT_TRUE(r.code == 0 || r.code == 3) << r.output;
    const std::string text = read_text(out), report = read_text(rep);
    for (const std::string bad : {"nan", "NaN", "inf", "Inf"}) EXPECT_EQ(text.find(bad), std::string::npos) << s;
    EXPECT_EQ(report.find("null"), std::string::npos) << report;
    for (const auto& p : medit_points(text))
      for (double c : p) EXPECT_TRUE(std::isfinite(c));
    const Quality after = quality(out);
    EXPECT_GE(after.min_sj, before.min_sj);
    EXPECT_LE(after.inverted, before.inverted);
  }
}

}  // namespace

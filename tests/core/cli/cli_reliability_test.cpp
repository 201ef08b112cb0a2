// The exit-code and data contract of docs/RELIABILITY.md, one test per case
// of issue 21, through the hexframe binary (HEXFRAME_CLI):
// - no output path may be the input or another output (--report included);
// - every output path is checked before the run (unknown extension, missing
//   directory, a directory), so a bad one fails before any work;
// - convert and optimize never drop an element type silently: a target
//   format that cannot hold one is refused (exit 2) naming what would be lost;
// - SIGINT, SIGTERM and SIGHUP at any moment, and SIGXFSZ (ulimit -f), leave
//   no temporary file; 130 means exactly "nothing written" (the old target
//   untouched), and a run that wrote its outputs exits with its own code;
// - out of memory exits 4 naming the phase, and writes nothing;
// - echoed input in a message is cut to about 80 characters;
// - a binary MSH whose data do not match its endianness flag says so;
// - a mirrored mesh (every hex inverted the same way) is diagnosed, not
//   "optimized", and convert --reorient fixes it without moving a vertex;
// - a file with no hexahedra is refused with one message in every format;
// - the scaled Jacobian is the same at 1e-300 and 1e300 as at 1.
// Signals are sent by the tests themselves (kill from a shell script that
// watches for the run's temporary file and freezes it there with SIGSTOP).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.h"

namespace fs = std::filesystem;
using namespace hexframe::test;

namespace {

Grid perturbed_grid(int n, double amount) {
  Grid g = grid(n);
  perturb_interior(g, n, amount);
  return g;
}

std::string opt(const std::string& in, const std::string& out, const std::string& flags = "") {
  return "optimize --quiet " + flags + (flags.empty() ? "" : " ") + quoted(in) + " -o " + quoted(out);
}

bool one_line(const std::string& s) { return !s.empty() && s.find('\n') == s.size() - 1; }

// A 2.2 MSH with one hex (nodes 1-8) and, on separate nodes, one each of
// the element types in `extra` (Gmsh type numbers).
std::string msh_with(const std::vector<int>& extra) {
  std::string s = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n20\n";
  const double c[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (int v = 0; v < 8; ++v)
    s += std::to_string(v + 1) + " " + std::to_string(c[v][0]) + " " + std::to_string(c[v][1]) + " " +
         std::to_string(c[v][2]) + "\n";
  for (int v = 8; v < 20; ++v) s += std::to_string(v + 1) + " " + std::to_string(5 + v) + " 0 0\n";
  s += "$EndNodes\n$Elements\n" + std::to_string(1 + extra.size()) + "\n1 5 2 1 1 1 2 3 4 5 6 7 8\n";
  int id = 2;
  for (int type : extra) {
    const int nn = type == 15 ? 1 : type == 1 ? 2 : type == 2 ? 3 : type == 3 || type == 4 ? 4 : 5;
    s += std::to_string(id++) + " " + std::to_string(type) + " 2 1 1";
    for (int k = 0; k < nn; ++k) s += " " + std::to_string(9 + k);
    s += "\n";
  }
  return s + "$EndElements\n";
}

// --- 1. an output path is never the input or the other output -------------

TEST(CliOutputs, ReportNeverReplacesTheInputOrTheMesh) {
  TempDir dir;
  const Grid g = perturbed_grid(3, 0.35);
  const std::string in = dir.file("a.mesh"), out = dir.file("o.mesh"), text = medit(g.pts, g.hexes);
  write_text(in, text);
  CliResult r = cli(opt(in, out, "--report " + quoted(in)));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(one_line(r.output)) << r.output;
  EXPECT_EQ(read_text(in), text) << "the report replaced the input";
  EXPECT_FALSE(fs::exists(out));
  // the same file through another spelling
  r = cli(opt(in, out, "--report " + quoted(dir.file("./a.mesh"))));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_EQ(read_text(in), text);
  // --report OUT -o OUT (the file exists, and when it does not yet)
  for (bool exists : {false, true}) {
    if (exists) write_text(out, "old\n");
    r = cli(opt(in, out, "--report " + quoted(out)));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("o.mesh"), std::string::npos) << r.output;
    if (exists) EXPECT_EQ(read_text(out), "old\n");
    else EXPECT_FALSE(fs::exists(out));
  }
  EXPECT_TRUE(temp_files(dir.path()).empty());
}

// --- 9 and 4. output paths are checked before the run -----------------------

TEST(CliOutputs, BadOutputPathsFailBeforeTheRun) {
  TempDir dir;
  // big enough that a run prints progress lines before it ends
  const Grid g = perturbed_grid(12, 0.45);
  const std::string in = dir.file("in.mesh"), out = dir.file("out.mesh");
  write_text(in, medit(g.pts, g.hexes));
  fs::create_directory(dir.file("adir"));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"-o " + quoted(dir.file("out.xyz")), "out.xyz"},
      {"-o " + quoted(dir.file("nowhere/out.mesh")), "nowhere"},
      {"-o " + quoted(dir.file("adir")), "adir"},
      {"-o " + quoted(out) + " --report " + quoted(dir.file("nowhere/r.json")), "nowhere"},
      {"-o " + quoted(out) + " --report " + quoted(dir.file("adir")), "adir"},
  };
  for (const auto& [args, name] : cases) {
    SCOPED_TRACE(args);
    // no --quiet: progress lines would show that the run started
    std::string output;
    const int code = run(quoted(HEXFRAME_CLI) + " optimize " + quoted(in) + " " + args, &output);
    EXPECT_EQ(code, 2) << output;
    EXPECT_EQ(output.find("iteration"), std::string::npos) << "the run started before the check:\n" << output;
    EXPECT_NE(output.find(name), std::string::npos) << output;
    EXPECT_FALSE(fs::exists(out)) << "the mesh was written although the report cannot be";
    EXPECT_TRUE(fs::is_directory(dir.file("adir")) && fs::is_empty(dir.file("adir")));
  }
  // convert checks its output before reading too (an unknown extension)
  const CliResult c = cli("convert " + quoted(in) + " " + quoted(dir.file("x.stl")));
  EXPECT_EQ(c.code, 2);
  EXPECT_TRUE(one_line(c.output)) << c.output;
  EXPECT_TRUE(temp_files(dir.path()).empty());
}

// --- 9. echoed input is cut ---------------------------------------------------

TEST(CliMessages, EchoedInputIsCutToAboutEightyCharacters) {
  TempDir dir;
  const std::string junk(2'000'000, 'A');
  const std::vector<std::pair<std::string, std::string>> files = {
      {"long.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$" + junk},
      {"long2.msh", "$" + junk + "\n"},
      {"long.mesh", "MeshVersionFormatted 2\nDimension 3\n" + junk + "x 1 2 3\nEnd\n"},
      {"longnum.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n1" + std::string(100000, '7') + "\n"},
      {"long.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET " + junk + "\n"},
      {"longkw.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n" + junk + " 3\n"},
  };
  for (const auto& [name, text] : files) {
    SCOPED_TRACE(name);
    const std::string path = dir.file(name);
    write_text(path, text);
    const CliResult r = cli("quality " + quoted(path));
    EXPECT_EQ(r.code, 2) << r.output.substr(0, 300);
    EXPECT_TRUE(one_line(r.output)) << r.output.substr(0, 300);
    EXPECT_LT(r.output.size(), path.size() + 260) << r.output.substr(0, 300);
  }
  // an option value is echoed the same way (100 kB: one argument may not
  // exceed 128 kB on Linux)
  const CliResult r = cli("quality " + quoted(dir.file("long.msh")) + " --worst " + std::string(100'000, '9') + "x");
  EXPECT_EQ(r.code, 2);
  EXPECT_LT(r.output.size(), 400u) << r.output.substr(0, 300);
}

// --- 10. binary MSH byte order -------------------------------------------------

TEST(CliMessages, BinaryMshWithTheWrongEndiannessFlagSaysSo) {
  TempDir dir;
  const Grid g = grid(2);
  const std::string in = dir.file("g.mesh"), bin = dir.file("g.msh");
  write_text(in, medit(g.pts, g.hexes));
  for (const std::string version : {"41", "22"}) {
    SCOPED_TRACE(version);
    ASSERT_EQ(cli("convert " + quoted(in) + " " + quoted(bin) + " --binary --msh-version " + version).code, 0);
    std::string bytes = read_text(bin);
    // the int 1 after the "$MeshFormat\nV 1 8\n" line, written big-endian:
    // the flag now says the data are byte-swapped, which they are not
    const std::size_t at = bytes.find('\n', bytes.find("$MeshFormat\n") + 12) + 1;
    const std::uint32_t one = 1;
    ASSERT_EQ(std::memcmp(bytes.data() + at, &one, 4), 0) << "not a little-endian file";
    const char swapped[4] = {0, 0, 0, 1};
    std::memcpy(&bytes[at], swapped, 4);
    const std::string bad = dir.file("swapped" + version + ".msh");
    write_text(bad, bytes);
    const CliResult r = cli("quality " + quoted(bad));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_TRUE(one_line(r.output)) << r.output;
    EXPECT_NE(r.output.find("byte order"), std::string::npos) << r.output;
  }
}

// --- 12. no hexahedra ---------------------------------------------------------

TEST(CliInputs, NoHexahedraIsOneRuleForEveryFormat) {
  TempDir dir;
  const std::vector<std::pair<std::string, std::string>> files = {
      {"tets.mesh",
       "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n"
       "Tetrahedra\n1\n1 2 3 4 0\nEnd\n"},
      {"tets.msh",
       "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n$EndNodes\n"
       "$Elements\n1\n1 4 2 0 1 1 2 3 4\n$EndElements\n"},
      {"tets.vtk",
       "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 double\n0 0 0\n1 0 0\n"
       "0 1 0\n0 0 1\nCELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n"},
      {"empty-hexes.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n1\n0 0 0 0\nHexahedra\n0\nEnd\n"},
  };
  for (const auto& [name, text] : files) {
    SCOPED_TRACE(name);
    const std::string path = dir.file(name);
    write_text(path, text);
    for (const std::string& cmd : {"quality " + quoted(path), opt(path, dir.file("o-" + name)),
                                   "convert " + quoted(path) + " " + quoted(dir.file("c-" + name + ".msh"))}) {
      const CliResult r = cli(cmd);
      EXPECT_EQ(r.code, 2) << cmd << ": " << r.output;
      EXPECT_TRUE(one_line(r.output)) << r.output;
      EXPECT_NE(r.output.find("no hexahedra in " + path), std::string::npos) << r.output;
    }
    EXPECT_FALSE(fs::exists(dir.file("o-" + name)));
    EXPECT_FALSE(fs::exists(dir.file("c-" + name + ".msh")));
  }
}

// --- 2. element types are carried or refused ------------------------------------

TEST(CliConvert, NeverDropsAnElementTypeSilently) {
  TempDir dir;
  // .msh with tets, quads, lines and points (and a pyramid) beside a hex
  const std::string msh = dir.file("mixed.msh");
  write_text(msh, msh_with({4, 3, 1, 15, 7}));
  for (const std::string target : {"out.vtk", "out.mesh"}) {
    SCOPED_TRACE(target);
    const CliResult r = cli("convert " + quoted(msh) + " " + quoted(dir.file(target)));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_TRUE(one_line(r.output)) << r.output;
    for (const char* kind : {"tetrahedr", "line", "point", "pyramid"})
      EXPECT_NE(r.output.find(kind), std::string::npos) << kind << ": " << r.output;
    EXPECT_FALSE(fs::exists(dir.file(target)));
    // optimize refuses it before the run, too
    const CliResult o = cli(opt(msh, dir.file("o-" + target)));
    EXPECT_EQ(o.code, 2) << o.output;
    EXPECT_NE(o.output.find("tetrahedr"), std::string::npos) << o.output;
    EXPECT_FALSE(fs::exists(dir.file("o-" + target)));
  }
  // .vtk with a pyramid -> .msh and .mesh
  const std::string vtk = dir.file("pyr.vtk");
  write_text(vtk,
             "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 13 double\n"
             "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n5 0 0\n6 0 0\n6 1 0\n5 1 0\n5.5 .5 1\n"
             "CELLS 2 15\n8 0 1 2 3 4 5 6 7\n5 8 9 10 11 12\nCELL_TYPES 2\n12\n14\n");
  for (const std::string target : {"p.msh", "p.mesh"}) {
    const CliResult r = cli("convert " + quoted(vtk) + " " + quoted(dir.file(target)));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("pyramid"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir.file(target)));
  }
  // what a target can hold is carried: a hex with boundary quads goes
  // .msh -> .mesh -> .vtk -> .mesh with its quads every time
  const std::string quads = dir.file("quads.msh");
  write_text(quads, msh_with({3}));
  ASSERT_EQ(cli("convert " + quoted(quads) + " " + quoted(dir.file("q.mesh"))).code, 0);
  ASSERT_EQ(cli("convert " + quoted(dir.file("q.mesh")) + " " + quoted(dir.file("q.vtk"))).code, 0);
  ASSERT_EQ(cli("convert " + quoted(dir.file("q.vtk")) + " " + quoted(dir.file("q2.mesh"))).code, 0);
  EXPECT_NE(read_text(dir.file("q2.mesh")).find("Quadrilaterals\n1\n"), std::string::npos)
      << read_text(dir.file("q2.mesh"));
  // the same format keeps everything
  ASSERT_EQ(cli("convert " + quoted(msh) + " " + quoted(dir.file("same.msh"))).code, 0);
  EXPECT_EQ(read_text(dir.file("same.msh")), read_text(msh));
  // and dropping is possible when asked for by name
  const CliResult d = cli("convert --drop-unsupported " + quoted(msh) + " " + quoted(dir.file("d.vtk")));
  EXPECT_EQ(d.code, 0) << d.output;
  EXPECT_EQ(quality(dir.file("d.vtk")).hexes, 1);
}

// --- 3 and 6. signals: no temporary, 130 means nothing written --------------------

// Runs `command` in the background, waits until an output's temporary file
// appears in `dir` (the write has begun; the probe temporaries of the path
// checks, ".hexframe-probe-N.tmp", do not count), freezes the process there
// with SIGSTOP, sends `sig`, lets it go on with SIGCONT and prints "exit=N".
// "hit=0" when the run ended before any temporary was seen.
std::string signal_mid_write(const std::string& command, const fs::path& dir, const std::string& sig) {
  const std::string d = quoted(dir.string());
  const std::string script = command + " & pid=$!; hit=0; while kill -0 $pid 2>/dev/null; do"
                                        " for f in " + d + "/.*.hexframe-[0-9]*.tmp; do [ -e \"$f\" ] && hit=1; done;"
                                        " [ $hit = 1 ] && { kill -STOP $pid; kill -" + sig +
                             " $pid; kill -CONT $pid; break; }; done; wait $pid; echo \"exit=$? hit=$hit\"";
  std::string output;
  run(script, &output);
  return output;
}

TEST(CliSignals, InterruptDuringConvertsWriteLeavesNoTemporary) {
  TempDir dir;
  const Grid g = perturbed_grid(40, 0.2);  // 64000 hexes: a 6 MB VTK
  const std::string in = dir.file("big.mesh"), target = dir.file("target.vtk");
  write_text(in, medit(g.pts, g.hexes));
  const std::string old = "# vtk DataFile Version 3.0\nthe old file\n";
  int hits = 0;
  for (const std::string sig : {"TERM", "INT", "HUP"}) {
    for (int attempt = 0; attempt < 4; ++attempt) {
      SCOPED_TRACE(sig);
      write_text(target, old);
      const std::string out = signal_mid_write(
          quoted(HEXFRAME_CLI) + " convert " + quoted(in) + " " + quoted(target), dir.path(), sig);
      if (out.find("hit=1") == std::string::npos) continue;  // the write was too quick to catch
      ++hits;
      EXPECT_TRUE(temp_files(dir.path()).empty()) << sig << " left a temporary: " << out;
      EXPECT_NE(out.find("exit=130"), std::string::npos) << out;
      EXPECT_EQ(read_text(target), old) << "exit 130 but the target changed";
      for (const std::string& t : temp_files(dir.path())) fs::remove(dir.file(t));
      break;
    }
  }
  std::cout << "[signals] " << hits << " of 3 signals landed mid-write\n";
  EXPECT_EQ(hits, 3) << "the write was never caught; the test did not test";
}

TEST(CliSignals, InterruptDuringOptimizesWriteMeansNothingWritten) {
  TempDir dir;
  const Grid g = perturbed_grid(40, 0.05);
  const std::string in = dir.file("in.mesh"), out = dir.file("out.vtk"), rep = dir.file("r.json");
  write_text(in, medit(g.pts, g.hexes));
  write_text(out, "old output\n");
  int hits = 0;
  for (int attempt = 0; attempt < 4 && hits == 0; ++attempt) {
    const std::string res = signal_mid_write(
        quoted(HEXFRAME_CLI) + " " + opt(in, out, "--method polish --polish-max-iter 1 --report " + quoted(rep)),
        dir.path(), "TERM");
    if (res.find("hit=1") == std::string::npos) continue;
    ++hits;
    EXPECT_NE(res.find("exit=130"), std::string::npos) << res;
    EXPECT_EQ(read_text(out), "old output\n") << "exit 130 but the output changed";
    EXPECT_FALSE(fs::exists(rep)) << "exit 130 but the report was written";
    EXPECT_TRUE(temp_files(dir.path()).empty()) << res;
  }
  EXPECT_EQ(hits, 1) << "the write was never caught";
}

// SIGHUP, SIGTERM and SIGINT while reading the input: 130, nothing written.
// The input is a FIFO with no writer yet, so the run is certainly inside
// read_mesh (blocked opening it; /proc shows "wait_for_partner") when the
// signal comes. A run that ignores the signal is killed after 5 s.
TEST(CliSignals, InterruptWhileReadingExits130) {
  if (!fs::exists("/proc/self/wchan")) GTEST_SKIP() << "no /proc/PID/wchan to see the run block";
  TempDir dir;
  const std::string in = dir.file("in.mesh"), out = dir.file("out.mesh");
  for (const std::string sig : {"HUP", "TERM", "INT"}) {
    SCOPED_TRACE(sig);
    fs::remove(in);
    ASSERT_EQ(run("mkfifo " + quoted(in)), 0);
    std::string output;
    run(quoted(HEXFRAME_CLI) + " " + opt(in, out) + " 2>&1 & pid=$!; i=0; while [ $i -lt 400 ] &&" +
            " [ \"$(cat /proc/$pid/wchan 2>/dev/null)\" != wait_for_partner ]; do sleep 0.025; i=$((i+1)); done;" +
            " kill -" + sig + " $pid; i=0; while kill -0 $pid 2>/dev/null && [ $i -lt 200 ]; do sleep 0.025;" +
            " i=$((i+1)); done; kill -9 $pid 2>/dev/null; wait $pid; echo \"exit=$?\"",
        &output);
    EXPECT_NE(output.find("exit=130"), std::string::npos) << output;
    EXPECT_NE(output.find("nothing written"), std::string::npos) << output;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_TRUE(temp_files(dir.path()).empty());
  }
}

TEST(CliSignals, FileSizeLimitLeavesNoTemporary) {
  TempDir dir;
  const Grid g = perturbed_grid(40, 0.05);
  const std::string in = dir.file("big.mesh"), target = dir.file("target.vtk");
  write_text(in, medit(g.pts, g.hexes));
  const std::string old = "the old file\n";
  // ulimit -f is in blocks of 1024 bytes: 1 MB, below the 6 MB output
  for (const std::string& cmd : {"convert " + quoted(in) + " " + quoted(target),
                                opt(in, target, "--method polish --polish-max-iter 1")}) {
    SCOPED_TRACE(cmd);
    write_text(target, old);
    std::string output;
    const int code = run("ulimit -f 1024; exec " + quoted(HEXFRAME_CLI) + " " + cmd, &output);
    EXPECT_EQ(code, 2) << output;
    EXPECT_TRUE(one_line(output)) << output;
    EXPECT_EQ(read_text(target), old);
    EXPECT_TRUE(temp_files(dir.path()).empty()) << "SIGXFSZ left a temporary";
    for (const std::string& t : temp_files(dir.path())) fs::remove(dir.file(t));
  }
}

// --- 7. out of memory ---------------------------------------------------------

TEST(CliLimits, OutOfMemoryHasItsOwnCodeAndNamesThePhase) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "ulimit -v and ASan's shadow memory do not mix";
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  GTEST_SKIP() << "ulimit -v and ASan's shadow memory do not mix";
#endif
#endif
  TempDir dir;
  const Grid g = perturbed_grid(40, 0.2);
  const std::string in = dir.file("in.mesh"), out = dir.file("out.mesh");
  write_text(in, medit(g.pts, g.hexes));
  std::string seen;
  // The smallest cap (10 MB steps) under which the binary starts at all: its
  // shared libraries (more with Exodus II: netCDF, HDF5, ICU) need address
  // space before main runs, and a loader failure is not the out-of-memory path.
  int base = 20000;
  while (base < 400000 && run("ulimit -v " + std::to_string(base) + "; exec " + quoted(HEXFRAME_CLI) +
                                  " --version >/dev/null 2>&1") != 0)
    base += 10000;
  // address-space caps from too small to read the file to enough to read it
  for (const int kb : {base, base + 10000, base + 20000, base + 40000, base + 60000}) {
    std::string output;
    const int code = run("ulimit -v " + std::to_string(kb) + "; exec " + quoted(HEXFRAME_CLI) + " " +
                             opt(in, out, "--threads 1"),
                         &output);
    SCOPED_TRACE(std::to_string(kb) + " kB: " + output);
    if (code == 0 || code == 3) continue;
    EXPECT_EQ(code, 4);
    EXPECT_TRUE(one_line(output));
    EXPECT_NE(output.find("out of memory while"), std::string::npos);
    EXPECT_FALSE(fs::exists(out));
    EXPECT_TRUE(temp_files(dir.path()).empty());
    for (const char* phase : {"reading", "optimizing", "writing"})
      if (output.find(phase) != std::string::npos && seen.find(phase) == std::string::npos) seen += phase + std::string(" ");
  }
  std::cout << "[oom] phases seen: " << seen << "\n";
  EXPECT_FALSE(seen.empty()) << "no cap made the run run out of memory";
}

// --- 11. mirrored meshes ----------------------------------------------------------

TEST(CliInputs, MirroredMeshIsDiagnosedAndReorientFixesIt) {
  TempDir dir;
  Grid g = grid(3);
  for (auto& h : g.hexes) {
    std::swap(h[1], h[3]);
    std::swap(h[5], h[7]);
  }
  const std::string text = medit(g.pts, g.hexes);
  for (const std::string ext : {"mesh", "vtk", "msh"}) {
    SCOPED_TRACE(ext);
    const std::string in = dir.file("mirror.mesh"), src = dir.file("m." + ext), out = dir.file("o." + ext);
    write_text(in, text);
    if (ext != "mesh") ASSERT_EQ(cli("convert " + quoted(in) + " " + quoted(src)).code, 0);
    else write_text(src, text);
    const CliResult r = cli(opt(src, out));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_TRUE(one_line(r.output)) << r.output;
    EXPECT_NE(r.output.find("mirrored"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("--reorient"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
    // quality says so too (its text, not its JSON)
    const CliResult ql = cli("quality " + quoted(src));
    EXPECT_EQ(ql.code, 0);
    EXPECT_NE(ql.output.find("mirrored"), std::string::npos) << ql.output;
    // the fix: a connectivity relabel inside each hex, no vertex moves
    const std::string fixed = dir.file("fixed." + ext);
    const CliResult c = cli("convert --reorient " + quoted(src) + " " + quoted(fixed));
    ASSERT_EQ(c.code, 0) << c.output;
    const Quality q = quality(fixed);
    EXPECT_EQ(q.inverted, 0) << q.json;
    EXPECT_DOUBLE_EQ(q.min_sj, 1.0) << q.json;
    const CliResult o = cli(opt(fixed, out));
    EXPECT_EQ(o.code, 0) << o.output;
    EXPECT_DOUBLE_EQ(quality(out).min_sj, 1.0);
  }
  // a mesh that is not mirrored is left alone by --reorient (nothing to do)
  const Grid ok = grid(2);
  write_text(dir.file("ok.mesh"), medit(ok.pts, ok.hexes));
  const CliResult c = cli("convert --reorient " + quoted(dir.file("ok.mesh")) + " " + quoted(dir.file("ok2.mesh")));
  EXPECT_EQ(c.code, 2) << c.output;
  EXPECT_NE(c.output.find("not mirrored"), std::string::npos) << c.output;
}

// --- 5. scale invariance over the whole double range ------------------------------

TEST(CliNumerics, ScaledJacobianIsTheSameAtEveryScale) {
  TempDir dir;
  const Grid unit = perturbed_grid(3, 0.3);
  write_text(dir.file("unit.mesh"), medit(unit.pts, unit.hexes));
  const Quality ref = quality(dir.file("unit.mesh"));
  ASSERT_EQ(ref.code, 0);
  ASSERT_GT(ref.min_sj, 0.0);
  for (const double s : {1e-300, 1e-155, 1e-55, 1e55, 1e155, 1e300}) {
    SCOPED_TRACE(s);
    Grid g = unit;
    for (auto& p : g.pts)
      for (double& c : p) c *= s;
    const std::string in = dir.file("s.mesh"), out = dir.file("so.mesh");
    write_text(in, medit(g.pts, g.hexes));
    const Quality q = quality(in);
    ASSERT_EQ(q.code, 0) << q.json;
    EXPECT_NEAR(q.min_sj, ref.min_sj, 1e-12) << q.json;
    EXPECT_EQ(q.inverted, 0);
    // the optimizer sees the same mesh too: its result is no worse and valid
    const CliResult r = cli(opt(in, out, "--threads 1"));
    EXPECT_EQ(r.code, 0) << r.output;
    const Quality after = quality(out);
    EXPECT_GE(after.min_sj, ref.min_sj - 1e-12) << after.json;
  }
}

}  // namespace

// hexframe-gmsh: open a CAD or mesh file with Gmsh, mesh it all-hex when
// asked, optimize the hexes in place on the CAD, write the result with Gmsh.
//
//   hexframe-gmsh IN [-o OUT.msh] [--generate auto|subdivision|transfinite|none]
//                 [--size H] [--save-all] [optimizer options] [--report R.json]
//                 [--quiet] [--verbose] [--help]
// IN: .geo, .step/.stp, .brep, .iges/.igs or .msh. Optimizer options are the
// option registry's (hexframe/optimize/option_registry.h), the same as
// `hexframe optimize`'s (--alpha 10, --time-limit 60, --method frame, ...).
// Prints quality before and after.
// Exit codes: 0 done, 3 done but inverted hexes remain, 2 bad input or a Gmsh
// error (one line on stderr), 1 internal error.
#include <gmsh.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "hexframe/api.h"
#include "hexframe/optimize/option_registry.h"
#include "hexframe/util/huge_pages.h"
#include "hexframe_gmsh/gmsh_call.h"
#include "hexframe_gmsh/optimize.h"

namespace {

namespace hg = hexframe::gmsh;
using hexframe::Error;

const char* const kUsageHead =
    "usage: hexframe-gmsh IN [-o OUT.msh] [--generate auto|subdivision|transfinite|none]\n"
    "                     [--size H] [--save-all] [optimizer options] [--report R.json]\n"
    "                     [--quiet] [--verbose] [--help]\n"
    "\n"
    "Opens IN (.geo, .step/.stp, .brep, .iges/.igs, .msh) with Gmsh, meshes it all-hex\n"
    "when asked, optimizes the hexahedra in place keeping every boundary node on its\n"
    "CAD entity, and writes OUT with Gmsh (default: IN's name with .hexframe.msh).\n"
    "\n"
    "  -o, --output OUT  output file (.msh)\n"
    "  --generate M   auto (default: subdivision unless IN already has hexes),\n"
    "                 subdivision (tets split into hexes, Mesh.SubdivisionAlgorithm=2),\n"
    "                 transfinite (setTransfiniteAutomatic + recombine, 6-sided volumes),\n"
    "                 none (use the mesh in IN)\n"
    "  --size H       target element size (Mesh.MeshSizeMax) for generation\n"
    "  --save-all     Mesh.SaveAll=1 (write elements outside physical groups too)\n"
    "  --report F     write the report (JSON) to F\n"
    "  --quiet        print nothing but errors\n"
    "  --verbose      also print Gmsh's own log\n"
    "\n"
    "Optimizer options (the same as hexframe optimize's; in Python keywords with _\n"
    "for -, e.g. time_limit):\n"
    "\n";

const char* const kUsageTail =
    "\n"
    "exit: 0 done, 3 inverted hexes remain, 2 bad input or Gmsh error, 1 internal error\n";

// This command's own options, suggested with the registry's for a typo.
const std::vector<std::string> kOwnOptions = {"output", "generate", "size", "save-all",
                                              "report", "quiet", "verbose", "help"};

struct Args {
  std::string in, out, generate = "auto", report;
  double size = 0;
  bool quiet = false, save_all = false, verbose = false;
  hexframe::Options options;
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// IN must be an existing file of a kind Gmsh opens; OUT (default: IN's name
// with .hexframe.msh) a .msh file.
void check_paths(Args& a) {
  if (a.in.empty()) throw Error("no input file (see --help)");
  const std::string ext = lower(std::filesystem::path(a.in).extension().string());
  static const std::vector<std::string> known = {".geo", ".step", ".stp", ".brep", ".iges", ".igs", ".msh"};
  if (std::find(known.begin(), known.end(), ext) == known.end())
    throw Error(a.in + ": unsupported input (expected .geo, .step, .stp, .brep, .iges, .igs or .msh)");
  if (!std::filesystem::is_regular_file(a.in)) throw Error(a.in + ": no such file");
  if (a.out.empty()) {
    std::filesystem::path p(a.in);
    a.out = (p.parent_path() / (p.stem().string() + ".hexframe.msh")).string();
  }
  if (lower(std::filesystem::path(a.out).extension().string()) != ".msh")
    throw Error(a.out + ": the output must be a .msh file");
}

Args parse(int argc, char** argv) {
  Args a;
  auto value = [&](int& i) -> std::string {
    if (i + 1 >= argc) throw Error(std::string("option ") + argv[i] + " needs a value");
    return argv[++i];
  };
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-o" || arg == "--output") {
      a.out = value(i);
    } else if (arg == "--generate") {
      a.generate = value(i);
      if (a.generate != "auto" && a.generate != "subdivision" && a.generate != "transfinite" &&
          a.generate != "none")
        throw Error("--generate: expected auto, subdivision, transfinite or none, got \"" +
                    a.generate + "\"");
    } else if (arg == "--size") {
      const std::string v = value(i);
      char* end = nullptr;
      a.size = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end || !(a.size > 0)) throw Error("--size: expected a positive number");
    } else if (arg == "--report") {
      a.report = value(i);
    } else if (arg == "--quiet" || arg == "-q") {
      a.quiet = true;
    } else if (arg == "--verbose") {
      a.verbose = true;
    } else if (arg == "--save-all") {
      a.save_all = true;
    } else if (arg.rfind("--", 0) == 0) {
      // A registry option, as --name VALUE or --name=VALUE.
      const std::size_t eq = arg.find('=');
      const std::string name = arg.substr(0, eq);
      if (!hexframe::find_option(name))
        throw Error(hexframe::unknown_option_message(name, hexframe::OptionSpelling::Flag, kOwnOptions));
      hexframe::set_option(a.options, name, eq == std::string::npos ? value(i) : arg.substr(eq + 1));
    } else if (!arg.empty() && arg[0] == '-') {
      throw Error("unknown option " + arg + " (see --help)");
    } else if (a.in.empty()) {
      a.in = arg;
    } else {
      throw Error("more than one input: " + a.in + " and " + arg);
    }
  }
  check_paths(a);
  return a;
}

std::size_t count_hexes() {
  std::vector<std::size_t> etags, ntags;
  hg::gmsh_call("getElementsByType",
                [&] { ::gmsh::model::mesh::getElementsByType(5, etags, ntags, -1); });
  return etags.size();
}

// gmsh::model::mesh::generate(3), a failure of which is Gmsh's meshing of
// the CAD (e.g. TetGen's "PLC Error: A segment and a facet intersect"), not
// hexframe's: one line naming the file, Gmsh's message, and what to try.
void generate_or_explain(const std::string& in) {
  try {
    hg::gmsh_call("generate", [] { ::gmsh::model::mesh::generate(3); });
  } catch (const Error& e) {
    std::string why = e.what();
    const std::string prefix = "gmsh: generate: ";
    if (why.rfind(prefix, 0) == 0) why.erase(0, prefix.size());
    while (!why.empty() && (why.back() == ' ' || why.back() == '\n')) why.pop_back();
    std::replace(why.begin(), why.end(), '\n', ' ');
    if (why.size() > 200) why = why.substr(0, 200) + "...";
    throw Error(in + ": Gmsh's mesh generation failed, before hexframe ran (" + why +
                "); try another --size, or another 3D algorithm: a .geo with "
                "'Mesh.Algorithm3D = 10; Merge \"" +
                std::filesystem::path(in).filename().string() + "\";'");
  }
}

void print_row(const char* name, const hexframe::QualitySummary& q) {
  std::printf("  %-8s %9.4f %9.4f %9d %9d %9d %10.3g %9d\n", name, q.min_sj, q.mean_sj, q.inverted,
              q.below_0_2, q.below_0_5, q.min_edge_ratio, q.collapsed);
}

// Opens IN with Gmsh: refused when Gmsh reads no model from it.
void open_model(const Args& a) {
  ::gmsh::initialize(0, nullptr, false);
  // Gmsh's own log only with --verbose; its errors come back as exceptions
  // and are printed once, on one line.
  ::gmsh::option::setNumber("General.Terminal", a.verbose ? 1 : 0);
  ::gmsh::option::setNumber("General.Verbosity", a.verbose ? 5 : 0);
  hg::gmsh_call("open", [&] { ::gmsh::open(a.in); });
  ::gmsh::vectorpair entities;
  hg::gmsh_call("getEntities", [&] { ::gmsh::model::getEntities(entities); });
  if (entities.empty()) {
    const std::string last = hg::gmsh_last_error();
    throw Error(a.in + ": Gmsh read no model" + (last.empty() ? "" : " (" + last + ")"));
  }
}

// Meshes the model by `generate` (subdivision or transfinite; "none" leaves
// it); returns the seconds Gmsh took.
double generate_mesh(const Args& a, const std::string& generate) {
  if (generate == "none") return 0;
  if (a.size > 0) ::gmsh::option::setNumber("Mesh.MeshSizeMax", a.size);
  hg::gmsh_call("clear mesh", [] { ::gmsh::model::mesh::clear(); });
  if (generate == "subdivision") {
    ::gmsh::option::setNumber("Mesh.SubdivisionAlgorithm", 2);
  } else {
    hg::gmsh_call("setTransfiniteAutomatic", [] { ::gmsh::model::mesh::setTransfiniteAutomatic(); });
    ::gmsh::option::setNumber("Mesh.RecombineAll", 1);
  }
  const auto t0 = std::chrono::steady_clock::now();
  generate_or_explain(a.in);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The core's report JSON with the generation time and the Gmsh run's facts.
void write_report(const std::string& path, const hexframe::Report& report, const hg::RunInfo& info,
                  double seconds_generate) {
  std::string json = hexframe::report_json(report);
  json.pop_back();
  char extra[96];
  std::snprintf(extra, sizeof extra, ",\"seconds_generate\":%.6g", seconds_generate);
  json += extra + std::string(",\"gmsh\":") + hg::run_info_json(info) + "}\n";
  std::ofstream f(path, std::ios::binary);
  f << json;
  if (!f) throw Error(path + ": cannot write the report");
}

void print_summary(const Args& a, const std::string& generate, double seconds_generate,
                   const hexframe::Report& report, const hg::RunInfo& info) {
  std::printf("%s: %d hexes, %d nodes (%d corner, %d feature, %d surface, %d interior, %d fixed)%s\n",
              a.in.c_str(), info.nhexes, info.nverts, info.corners, info.features, info.surfaces,
              info.interior, info.fixed,
              info.discrete ? ", no CAD: mesh reference" : "");
  if (generate != "none") std::printf("  generated (%s) in %.2f s\n", generate.c_str(), seconds_generate);
  std::printf("  %-8s %9s %9s %9s %9s %9s %10s %9s\n", "", "min SJ", "mean SJ", "inverted", "SJ<0.2",
              "SJ<0.5", "edge ratio", "collapsed");
  print_row("before", report.input);
  print_row("after", report.output);
  for (const auto& s : report.stages)
    std::printf("  stage %-24s %4d it %8.2f s  min SJ %.4f%s%s\n", s.name.c_str(), s.iterations,
                s.seconds, s.quality.min_sj, s.note.empty() ? "" : "  ", s.note.c_str());
  std::printf("  optimized in %.2f s (read %.2f, core %.2f of which %ld CAD queries %.2f, "
              "write-back %.2f), %d nodes written\n",
              info.seconds_read + info.seconds_core + info.seconds_write, info.seconds_read,
              info.seconds_core, info.cad_queries, info.seconds_cad, info.seconds_write,
              info.nodes_written);
  if (report.kept_input || !report.message.empty()) std::printf("  %s\n", report.message.c_str());
  std::printf("wrote %s\n", a.out.c_str());
}

int run(const Args& a) {
  open_model(a);
  std::string generate = a.generate;
  if (generate == "auto") generate = count_hexes() > 0 ? "none" : "subdivision";
  const double seconds_generate = generate_mesh(a, generate);

  hexframe::ProgressFn progress;
  if (!a.quiet)
    progress = [](const hexframe::Progress& p) {
      std::fprintf(stderr, "  %-9s %3d/%-3d  min SJ %.4f  inverted %d\n", p.stage.c_str(), p.iteration,
                   p.max_iter, p.min_sj, p.inverted);
      return true;
    };
  hg::RunInfo info;
  const hexframe::Report report = hg::optimize(a.options, progress, &info);

  if (a.save_all) ::gmsh::option::setNumber("Mesh.SaveAll", 1);
  hg::gmsh_call("write", [&] { ::gmsh::write(a.out); });
  if (!a.report.empty()) write_report(a.report, report, info, seconds_generate);
  if (!a.quiet) print_summary(a, generate, seconds_generate, report, info);
  ::gmsh::finalize();
  return report.output.inverted > 0 ? 3 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  hexframe::set_batch_heap_policy();  // one job per process: util/huge_pages.h
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::fputs((kUsageHead + hexframe::options_help() + kUsageTail).c_str(), stdout);
      return 0;
    }
  }
  Args args;
  try {
    args = parse(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hexframe-gmsh: %s\n", e.what());
    return 2;
  }
  try {
    return run(args);
  } catch (const hexframe::Error& e) {
    std::fprintf(stderr, "hexframe-gmsh: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hexframe-gmsh: internal error: %s\n", e.what());
    return 1;
  }
}

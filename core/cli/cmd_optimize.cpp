// hexframe optimize IN -o OUT [options]: the main job.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "args.h"
#include "commands.h"
#include "hexframe/api.h"
#include "hexframe/analysis/mirrored_hexes.h"
#include "hexframe/optimize/option_registry.h"
#include "outputs.h"
#include "quality_table.h"
#include "signals.h"

namespace hexframe::cli {

namespace {

// The optimizer options come from the registry (hexframe/optimize/
// option_registry.h); only the command's own options are listed here.
const char* const kOptimizeHead =
    "usage: hexframe optimize IN -o OUT [options]\n"
    "\n"
    "Moves vertices (never the connectivity) so that every hex is valid and as well\n"
    "shaped as possible, boundary vertices staying on the input's surface. Stages:\n"
    "frame (the local-frame method of the paper), untangle (an elliptic barrier,\n"
    "run only if hexes are still inverted), polish (raises the worst hexes). The\n"
    "output is never worse than the input: if it would be, the input is kept.\n"
    "\n"
    "  -o, --output OUT          output file (.msh, .mesh, .vtk, .vtu, .inp);\n"
    "                            never the input unless --in-place\n"
    "  --report FILE             write a JSON report (per stage: iterations, time,\n"
    "                            quality, histogram, boundary deviation)\n"
    "  --quiet                   no progress or summary on stderr\n"
    "  --msh-version V, --binary, --ascii   MSH, VTK or VTU output variant (default:\n"
    "                            the input's)\n"
    "  --in-place                allow OUT to be IN\n"
    "\n"
    "Optimizer options (the same names in hexframe-gmsh; as Python and JavaScript\n"
    "keywords with _ for -, e.g. time_limit):\n"
    "\n";

const char* const kOptimizeTail =
    "\n"
    "exit codes: 0 no inverted hex in the output, 3 some remain (the output is still\n"
    "no worse than the input), 2 bad input or usage, 4 out of memory, 130 interrupted\n"
    "(nothing written)\n";

// The command's own options, besides the registry's.
const std::set<std::string> kOwnFlags = {"quiet", "binary", "ascii", "in-place"};
const std::set<std::string> kOwnValued = {"output", "report", "msh-version"};

const std::string& optimize_help() {
  static const std::string text = kOptimizeHead + options_help() + kOptimizeTail;
  return text;
}

}  // namespace

const char* const kOptimizeHelp = optimize_help().c_str();

namespace {

// A mirrored mesh (mirrored_hexes.h) is refused: "untangling" it would move
// every vertex, the boundary too, while the fix is a relabel.
void refuse_mirrored(const HexMesh& mesh, const std::string& in) {
  if (!mesh_is_mirrored(mesh)) return;
  throw Error(in + ": a mirrored mesh: " + std::to_string(mirrored_hexes(mesh)) + " of " +
              std::to_string(mesh.nhexes()) +
              " hexes are inverted only because their vertices are listed in the mirror order; "
              "'hexframe convert --reorient IN OUT' renumbers them without moving a vertex");
}

// Every registry option given, by its name or a deprecated alias, through
// set_option: one parser and one message per bad value for every front end.
Options optimizer_options(const Args& a) {
  Options o;
  for (const OptionSpec& spec : option_registry()) {
    if (a.has(spec.name)) set_option(o, spec.name, a.get(spec.name));
    for (const char* alias : spec.aliases)
      if (a.has(alias)) set_option(o, alias, a.get(alias));
  }
  return o;
}

std::set<std::string> valued_names() {
  std::set<std::string> names = kOwnValued;
  for (const OptionSpec& spec : option_registry()) {
    names.insert(spec.name);
    names.insert(spec.aliases.begin(), spec.aliases.end());
  }
  return names;
}

std::string unknown_name(const std::string& name) {
  std::vector<std::string> own(kOwnFlags.begin(), kOwnFlags.end());
  own.insert(own.end(), kOwnValued.begin(), kOwnValued.end());
  return unknown_option_message(name, OptionSpelling::Flag, own);
}

// Progress on stderr: a bar redrawn in place on a terminal, plain lines
// (at most a few per second) when stderr is a file or pipe.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}
  bool operator()(const Progress& p) {
    if (quiet_) return true;
    const auto now = std::chrono::steady_clock::now();
    const bool due = now - last_ > std::chrono::milliseconds(tty_ ? 100 : 500) || p.stage != stage_;
    if (!due && p.iteration != p.max_iter) return true;
    last_ = now;
    stage_ = p.stage;
    const int width = 24;
    const int filled = p.max_iter > 0 ? std::min(width, width * p.iteration / p.max_iter) : 0;
    if (tty_)
      std::fprintf(stderr, "\r  %-9s [%-*s] %4d/%-4d min SJ %8.4f  inverted %-8d", p.stage.c_str(), width,
                   std::string(filled, '#').c_str(), p.iteration, p.max_iter, p.min_sj, p.inverted);
    else
      std::fprintf(stderr, "  %s iteration %d/%d: min SJ %.4f, inverted %d\n", p.stage.c_str(), p.iteration,
                   p.max_iter, p.min_sj, p.inverted);
    dirty_ = tty_;
    return true;
  }
  void finish() {
    if (dirty_) std::fprintf(stderr, "\n");
    dirty_ = false;
  }

 private:
  bool quiet_, tty_, dirty_ = false;
  std::string stage_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace

int cmd_optimize(const std::vector<std::string>& argv) {
  Args args(argv, kOwnFlags, valued_names(), {{'o', "output"}}, unknown_name);
  if (args.positional().size() != 1) throw UsageError("expects exactly one input file");
  if (!args.has("output")) throw UsageError("needs an output file: -o OUT");
  const std::string& in = args.positional()[0];
  const std::string out = args.get("output");
  const Options options = optimizer_options(args);
  const WriteOptions w = write_options(args);
  check_outputs(in, out, args.get("report"), args.has("in-place"));  // before any work
  const bool quiet = args.has("quiet");

  set_phase("reading " + in);
  HexTopology topology;  // built once, by read_mesh's manifold check
  HexMesh mesh = read_mesh(in, &topology);
  check_elements_carried(mesh, out, false);
  refuse_mirrored(mesh, in);
  if (!quiet) std::fprintf(stderr, "%s: %d hexes, %d vertices\n", in.c_str(), mesh.nhexes(), mesh.nverts());
  ProgressPrinter printer(quiet);
  set_phase("optimizing " + in);
  // SIGINT/SIGTERM/SIGHUP end the run at once with 130 until the outputs
  // are renamed into place (signals.h); after that the run ends normally.
  const Report report =
      optimize_with_topology(mesh, topology, options, [&](const Progress& p) { return printer(p); });
  printer.finish();
  write_outputs(mesh, out, w, args.get("report"), args.has("report") ? report_json(report) + "\n" : "");
  if (late_signal() != 0)
    std::fprintf(stderr, "hexframe: signal %d arrived after %s was written; the run completed\n", late_signal(),
                 out.c_str());
  if (!quiet) {
    std::fprintf(stderr, "%s", quality_table({{"input", report.input}, {"output", report.output}}).c_str());
    std::fprintf(stderr, "  %-18s%24.3g\n", "boundary deviation", report.boundary_deviation);
    std::fprintf(stderr, "  %-18s%24.2f\n", "time (s)", report.seconds);
    if (!report.message.empty()) std::fprintf(stderr, "%s\n", report.message.c_str());
    std::fprintf(stderr, "wrote %s\n", out.c_str());
  }
  return report.output.inverted > 0 ? 3 : 0;
}

}  // namespace hexframe::cli

// hexframe optimize IN -o OUT [options]: the main job.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>

#include "args.h"
#include "commands.h"
#include "hexframe/api.h"
#include "hexframe/analysis/mirrored_hexes.h"
#include "outputs.h"
#include "quality_table.h"
#include "signals.h"

namespace hexframe::cli {

const char* const kOptimizeHelp =
    "usage: hexframe optimize IN -o OUT [options]\n"
    "\n"
    "Moves vertices (never the connectivity) so that every hex is valid and as well\n"
    "shaped as possible, boundary vertices staying on the input's surface. Stages:\n"
    "frame (the local-frame method of the paper), untangle (an elliptic barrier,\n"
    "run only if hexes are still inverted), polish (raises the worst hexes). The\n"
    "output is never worse than the input: if it would be, the input is kept.\n"
    "\n"
    "  -o, --output OUT          output file (.msh, .mesh, .vtk); never the input\n"
    "                            unless --in-place\n"
    "  --method M                auto (default), frame, untangle or polish; auto\n"
    "                            skips frame on a valid input whose interior\n"
    "                            vertices are mostly irregular (not in 8 hexes,\n"
    "                            e.g. Gmsh tet-subdivision meshes), where it was\n"
    "                            measured never to help\n"
    "  --boundary B              features (default: surface vertices slide on the\n"
    "                            surface, feature vertices along features, corners\n"
    "                            stay; where the worst hexes stay below SJ 0.3,\n"
    "                            their corners and features may slide too and\n"
    "                            their boundary leave the surface within\n"
    "                            --max-boundary-deviation), corners (every\n"
    "                            boundary vertex stays, as in the paper), fixed\n"
    "                            (the boundary never moves)\n"
    "  --feature-angle DEG       dihedral angle that makes a feature edge (35)\n"
    "  --alpha A                 conformity weight of features and corners (100)\n"
    "  --beta B                  conformity weight of surface vertices (100)\n"
    "  --w-orthogonality W       weight of the frame orthogonality term (1)\n"
    "  --w-straightness W        weight of the frame straightness term (1)\n"
    "  --w-align W               weight of the boundary alignment term (1)\n"
    "  --w-regularization W      pull toward the current centers (1e-3)\n"
    "  --max-iter N              frame-stage iterations (10)\n"
    "  --untangle-max-iter N     untangle outer iterations (200)\n"
    "  --polish-max-iter N       polish rounds (work-queue passes; 100)\n"
    "  --max-boundary-deviation R  largest boundary move off the input surface, as\n"
    "                            a fraction of the bounding-box diagonal (0.005;\n"
    "                            negative: no bound)\n"
    "  --time-limit S            stop after S seconds (0: none)\n"
    "  --threads N               worker threads (0: all cores)\n"
    "  --report FILE             write a JSON report (per stage: iterations, time,\n"
    "                            quality, histogram, boundary deviation)\n"
    "  --quiet                   no progress or summary on stderr\n"
    "  --msh-version V, --binary, --ascii   MSH output variant (default: the input's)\n"
    "  --in-place                allow OUT to be IN\n"
    "\n"
    "exit codes: 0 no inverted hex in the output, 3 some remain (the output is still\n"
    "no worse than the input), 2 bad input or usage, 130 interrupted (nothing written)\n";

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

BoundaryMode boundary_mode(const std::string& s) {
  if (s == "features") return BoundaryMode::Features;
  if (s == "corners") return BoundaryMode::Corners;
  if (s == "fixed") return BoundaryMode::Fixed;
  throw UsageError("--boundary must be features, corners or fixed");
}

Options optimizer_options(const Args& a) {
  Options o;
  o.method = a.get("method", o.method);
  if (o.method != "auto" && o.method != "frame" && o.method != "untangle" && o.method != "polish")
    throw UsageError("--method must be auto, frame, untangle or polish");
  o.boundary.mode = boundary_mode(a.get("boundary", "features"));
  o.boundary.feature_angle_deg = a.get_double("feature-angle", o.boundary.feature_angle_deg);
  o.alpha = a.get_double("alpha", o.alpha);
  o.beta = a.get_double("beta", o.beta);
  o.w_orthogonality = a.get_double("w-orthogonality", o.w_orthogonality);
  o.w_straightness = a.get_double("w-straightness", o.w_straightness);
  o.w_align = a.get_double("w-align", o.w_align);
  o.w_regularization = a.get_double("w-regularization", o.w_regularization);
  o.max_iter = a.get_int("max-iter", o.max_iter);
  o.untangle_max_iter = a.get_int("untangle-max-iter", o.untangle_max_iter);
  o.polish_max_iter = a.get_int("polish-max-iter", o.polish_max_iter);
  o.max_boundary_deviation = a.get_double("max-boundary-deviation", o.max_boundary_deviation);
  o.time_limit_s = a.get_double("time-limit", o.time_limit_s);
  o.threads = a.get_int("threads", o.threads);
  if (o.alpha < 0 || o.beta < 0 || o.w_orthogonality < 0 || o.w_straightness < 0 || o.w_align < 0 ||
      o.w_regularization < 0)
    throw UsageError("weights must be >= 0");
  if (o.max_iter < 0 || o.untangle_max_iter < 0 || o.polish_max_iter < 0)
    throw UsageError("iteration counts must be >= 0");
  if (o.boundary.feature_angle_deg <= 0 || o.boundary.feature_angle_deg >= 180)
    throw UsageError("--feature-angle must be in (0, 180)");
  if (o.threads < 0) throw UsageError("--threads must be >= 0");
  return o;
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
  Args args(argv, {"quiet", "binary", "ascii", "in-place"},
            {"output", "method", "boundary", "feature-angle", "alpha", "beta", "w-orthogonality",
             "w-straightness", "w-align", "w-regularization", "max-iter", "untangle-max-iter",
             "polish-max-iter", "max-boundary-deviation", "time-limit", "threads", "report",
             "msh-version"},
            {{'o', "output"}});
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

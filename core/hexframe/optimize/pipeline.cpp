#include "hexframe/optimize/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "hexframe/analysis/boundary_deviation.h"
#include "hexframe/analysis/folded_hexes.h"
#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/optimize/explain_inverted.h"
#include "hexframe/optimize/frame_stage.h"
#include "hexframe/optimize/polish_stage.h"
#include "hexframe/optimize/quality_order.h"
#include "hexframe/optimize/stage.h"
#include "hexframe/optimize/untangle_stage.h"
#include "hexframe/util/cores.h"
#include "hexframe/util/error.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {

namespace {

using Clock = std::chrono::steady_clock;
using Eigen::Vector3d;

// Auto policy (pipeline.h, docs/FRAME_ENERGY.md "Auto policy"): on an input
// with no inverted hex, the frame stage runs only when at least this share of
// the interior vertices are regular (8 hexes).
constexpr double kFrameMinRegularShare = 0.5;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::unique_ptr<Stage> make_stage(const std::string& name) {
  if (name == "frame") return make_frame_stage();
  if (name == "untangle") return make_untangle_stage();
  return make_polish_stage();
}

double bbox_diagonal(const HexTopology& topo, const std::vector<Vector3d>& p) {
  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  bool any = false;
  for (int v = 0; v < static_cast<int>(p.size()); ++v) {
    if (topo.vert_nhexes(v) == 0) continue;
    lo = lo.cwiseMin(p[v]);
    hi = hi.cwiseMax(p[v]);
    any = true;
  }
  return any ? (hi - lo).norm() : 0.0;
}

// Share of the interior vertices (not on the boundary, in at least one hex)
// that have exactly 8 incident hexes, as in a structured grid; 1 when there
// is no interior vertex.
double regular_share(const HexTopology& topo) {
  long interior = 0, regular = 0;
  const int nv = static_cast<int>(topo.vert_is_boundary.size());
  for (int v = 0; v < nv; ++v) {
    if (topo.vert_is_boundary[v] || topo.vert_nhexes(v) == 0) continue;
    ++interior;
    if (topo.vert_nhexes(v) == 8) ++regular;
  }
  return interior > 0 ? static_cast<double>(regular) / interior : 1.0;
}

std::string fmt(const char* format, double a, double b = 0) {
  char buf[128];
  std::snprintf(buf, sizeof buf, format, a, b);
  return buf;
}

// Report::remaining_inverted for `points` (their stats in `q`), and a
// message clause saying whether more boundary room could help.
void explain_remaining(const HexMesh& mesh, const HexTopology& topo, const BoundaryClasses& classes,
                       const std::vector<Vector3d>& points, const QualityStats& q,
                       const Options& stage_options, const BoundaryDeviation& meter, double bound,
                       Report& report) {
  const bool corners_move = stage_options.boundary.mode == BoundaryMode::Features &&
                            (stage_options.polish_release || stage_options.untangle_rescue);
  std::vector<double> dev(points.size(), 0.0);
  for (int h = 0; h < mesh.nhexes(); ++h)
    if (q.sj[h] <= 0)
      for (int v : mesh.hexes[h]) dev[v] = meter.vertex(v, points);
  report.remaining_inverted =
      explain_inverted(mesh, topo, classes, points, q.sj, corners_move, dev, bound);
  int n[4] = {0, 0, 0, 0};
  for (const InvertedHex& e : report.remaining_inverted) ++n[static_cast<int>(e.reason)];
  std::string why;
  auto add = [&](int count, const std::string& text) {
    if (count) why += (why.empty() ? "" : ", ") + std::to_string(count) + " " + text;
  };
  add(n[0], "with a frame whose vertices cannot move under --boundary");
  add(n[1], "folded on a surface patch");
  add(n[2], "held by --max-boundary-deviation (more room may help)");
  add(n[3], "not reached before the stages stopped");
  report.message += "; still inverted: " + why;
}

// The stages' names in order (pipeline.h).
std::vector<std::string> stage_order(const Options& options) {
  if (options.method == "auto") return {"frame", "untangle", "polish"};
  if (options.method == "frame" || options.method == "untangle" || options.method == "polish")
    return {options.method};
  throw Error("unknown method '" + options.method + "' (expected auto, frame, untangle or polish)");
}

// What every stage reads: the caller's topology, classes and reference
// surface, or the ones built here from the mesh and its input points.
struct SharedInputs {
  HexTopology own_topo;
  BoundaryClasses own_classes;
  std::unique_ptr<ReferenceSurface> own_surface;
  const HexTopology* topo = nullptr;
  const BoundaryClasses* classes = nullptr;
  const ReferenceSurface* surface = nullptr;

  SharedInputs(const HexMesh& mesh, const std::vector<Vector3d>& input, const Options& options,
               const BoundaryClasses* classes_in, const ReferenceSurface* surface_in,
               const HexTopology* topo_in) {
    if (topo_in) {
      if (static_cast<int>(topo_in->hex_neighbor.size()) != mesh.nhexes() ||
          static_cast<int>(topo_in->vert_is_boundary.size()) != mesh.nverts() ||
          static_cast<int>(topo_in->vert_hex_start.size()) != mesh.nverts() + 1)
        throw Error("run_pipeline: the topology given was built for another mesh");
    } else {
      own_topo = build_topology(mesh);
    }
    topo = topo_in ? topo_in : &own_topo;
    if (!classes_in) own_classes = classify_boundary(mesh, *topo, options.boundary);
    classes = classes_in ? classes_in : &own_classes;
    if (!surface_in) own_surface = make_mesh_surface(mesh, input, *topo, *classes, options.threads);
    surface = surface_in ? surface_in : own_surface.get();
  }
};

// One run's state between its stages: the accepted quality and boundary
// deviation so far, and whether the run was cancelled (the progress hook
// the stages get, wrapped(), sets it on the caller's cancel or the time
// limit).
struct PipelineRun {
  const HexMesh& mesh;
  const Options& options;
  const ProgressFn& progress;
  Clock::time_point t0;
  const BoundaryDeviation* meter = nullptr;
  WorkerPool* pool = nullptr;
  double bound = -1;  // absolute; < 0: none
  double rel = 0;     // 1 / diagonal
  QualityStats current;
  double current_dev = 0;
  bool cancelled = false;

  PipelineRun(const HexMesh& m, const Options& o, const ProgressFn& p, Clock::time_point start)
      : mesh(m), options(o), progress(p), t0(start) {}

  bool out_of_time() const { return options.time_limit_s > 0 && seconds_since(t0) > options.time_limit_s; }
  bool wrapped(const Progress& pr) {
    if (cancelled) return false;
    if (out_of_time() || (!pr.poll && progress && !progress(pr))) {
      cancelled = true;
      return false;
    }
    return true;
  }

  // Why stage `name` does not run now ("" when it runs): cancelled, or the
  // auto policy (pipeline.h) skips it.
  std::string skip_note(const std::string& name, double regular) {
    if (cancelled || out_of_time()) {
      cancelled = true;
      return "skipped: cancelled";
    }
    if (options.method != "auto" || current.inverted != 0) return "";
    if (name == "untangle") return "not needed";
    if (name == "frame" && regular < kFrameMinRegularShare)
      return "not run: no inverted hex and an irregular mesh (" + fmt("%.0f%%", 100.0 * regular) +
             " of interior vertices in 8 hexes)";
    return "";
  }

  // Runs stage `name` on `points` and keeps its result unless it breaks the
  // deviation bound or is worse than the current state (quality_order.h);
  // then `points` go back to where they were.
  void run_stage(const std::string& name, const StageInput& in, std::vector<Vector3d>& points,
                 StageReport& sr) {
    std::unique_ptr<Stage> stage = make_stage(name);
    const std::vector<Vector3d> before = points;
    const Clock::time_point ts = Clock::now();
    const StageResult r = stage->run(in, points);
    sr.seconds = seconds_since(ts);
    sr.iterations = r.iterations;
    sr.solver_iterations = r.solver_iterations;
    sr.solver_seconds = r.solver_seconds;
    sr.note = r.note;
    cancelled = cancelled || r.cancelled;
    const QualityStats after = quality_stats(mesh, points, 0, options.threads);
    const double dev = meter->measure(points, *pool);
    std::string rollback;
    if (bound >= 0 && dev > bound)
      rollback = "rolled back: boundary deviation " + fmt("%.3g", dev * rel) + " > bound " +
                 fmt("%.3g", options.max_boundary_deviation);
    else if (worse_than(after, current))
      rollback = "rolled back: worse than its input (" + quality_text(after) + ")";
    if (!rollback.empty()) {
      points = before;
      sr.note += (sr.note.empty() ? "" : "; ") + rollback;
    } else {
      current = after;
      current_dev = dev;
    }
  }
};

// The never-worse guard (quality_order.h, pipeline.h): the input back in
// `points` when the result is worse or off the deviation bound; the
// report's output, deviation and message either way.
void final_guard(const PipelineRun& run, const std::vector<Vector3d>& input, const QualityStats& input_stats,
                 std::vector<Vector3d>& points, Report& report) {
  const QualityStats& final_stats = run.current;
  const bool off = run.bound >= 0 && run.current_dev > run.bound;
  if (off || worse_than(final_stats, input_stats)) {
    points = input;
    report.kept_input = true;
    report.output = report.input;
    report.boundary_deviation = 0;
    report.message = "kept the input: the result (" + quality_text(final_stats) +
                     (off ? ", boundary deviation " + fmt("%.3g", run.current_dev * run.rel) : "") +
                     ") was worse than the input (" + quality_text(input_stats) + ")";
    return;
  }
  report.output = summarize(final_stats);
  report.boundary_deviation = run.current_dev * run.rel;
  const bool changed = points != input;
  report.message = std::string(changed ? "optimized" : "unchanged") + ": min SJ " +
                   fmt("%.3f -> %.3f", input_stats.min_sj, final_stats.min_sj) + ", inverted " +
                   std::to_string(input_stats.inverted) + " -> " + std::to_string(final_stats.inverted) +
                   ", min edge ratio " +
                   fmt("%.2g -> %.2g", input_stats.min_edge_ratio, final_stats.min_edge_ratio) +
                   ", boundary deviation " + fmt("%.2g", report.boundary_deviation) + " of the diagonal";
}

}  // namespace

Report run_pipeline(const HexMesh& mesh, std::vector<Vector3d>& points, const Options& options,
                    const ProgressFn& progress, const BoundaryClasses* classes_in,
                    const ReferenceSurface* surface_in, const HexTopology* topo_in) {
  const Clock::time_point t0 = Clock::now();
  if (static_cast<int>(points.size()) != mesh.nverts())
    throw Error("run_pipeline: " + std::to_string(points.size()) + " points for a mesh of " +
                std::to_string(mesh.nverts()) + " vertices");
  const std::vector<std::string> order = stage_order(options);
  const std::vector<Vector3d> input = points;
  const SharedInputs shared(mesh, input, options, classes_in, surface_in, topo_in);
  const HexTopology& topo = *shared.topo;
  const BoundaryClasses& classes = *shared.classes;

  PipelineRun run(mesh, options, progress, t0);
  const double diagonal = bbox_diagonal(topo, input);
  run.rel = diagonal > 0 ? 1.0 / diagonal : 0.0;
  run.bound = options.max_boundary_deviation < 0 ? -1.0
                                                 : options.max_boundary_deviation * diagonal * (1 + 1e-12);
  WorkerPool pool(worker_threads(options.threads));
  const BoundaryDeviation meter(mesh, topo, classes, *shared.surface, input, pool);
  run.meter = &meter;
  run.pool = &pool;

  Report report;
  report.nhexes = mesh.nhexes();
  const std::vector<int> folded = folded_hexes(mesh, topo, classes);
  report.folded_hexes = static_cast<int>(folded.size());
  report.nverts = mesh.nverts();
  const QualityStats input_stats = quality_stats(mesh, input, 0, options.threads);
  report.input = summarize(input_stats);

  // A caller whose reference surface is the CAD (the Gmsh plugin, which
  // writes every node back onto its own entity) sets untangle_rescue and
  // polish_release itself: a released corner or feature would be snapped
  // back there and could invert a hex.
  Options stage_options = options;
  // The frame stage hands its last few inverted hexes to the untangler
  // (Options::frame_handoff_fraction); with no untangler after it, it keeps
  // the paper's rule.
  if (std::find(order.begin(), order.end(), "untangle") == order.end())
    stage_options.frame_handoff_fraction = 0;
  const StageInput in{mesh, topo, classes, *shared.surface, input, stage_options, diagonal,
                      [&run](const Progress& pr) { return run.wrapped(pr); }, &meter, run.bound};

  run.current = input_stats;
  const double regular = regular_share(topo);
  for (const std::string& name : order) {
    StageReport sr;
    sr.name = name;
    sr.note = run.skip_note(name, regular);
    if (sr.note.empty()) run.run_stage(name, in, points, sr);
    sr.quality = summarize(run.current);
    sr.boundary_deviation = run.current_dev * run.rel;
    report.stages.push_back(sr);
  }

  final_guard(run, input, input_stats, points, report);
  report.cancelled = run.cancelled;
  if (run.cancelled) report.message += " (stopped early: cancelled or time limit)";
  // Remaining inversions are explained hex by hex; a valid result whose
  // minimum is held by a folded hex says so (the Gmsh bracket of
  // docs/BENCHMARKS.md ends valid at min SJ 0.013, on its four folded hexes,
  // with every node on the CAD).
  const QualityStats& returned = report.kept_input ? input_stats : run.current;
  const bool folded_min = std::any_of(folded.begin(), folded.end(),
                                      [&](int h) { return returned.sj[h] <= returned.min_sj; });
  if (returned.inverted > 0)
    explain_remaining(mesh, topo, classes, points, returned, stage_options, meter, run.bound, report);
  else if (folded_min)
    report.message += "; " + std::to_string(report.folded_hexes) +
                      " hexes are folded on the surface (two faces on one patch): while their "
                      "nodes stay on it their SJ is about 0 at best (0 on a flat patch), and the "
                      "lowest SJ is one of theirs";
  report.seconds = seconds_since(t0);
  return report;
}

}  // namespace hexframe

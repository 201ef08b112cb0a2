#include "hexframe_gmsh/optimize.h"

#include <gmsh.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>

#include "hexframe/analysis/folded_hexes.h"
#include "hexframe/analysis/vertex_rings.h"
#include "hexframe/optimize/explain_inverted.h"
#include "hexframe/optimize/quality_order.h"
#include "hexframe_gmsh/cad_surface.h"
#include "hexframe_gmsh/gmsh_call.h"
#include "hexframe_gmsh/model_mesh.h"
#include "hexframe_gmsh/write_back.h"

namespace hexframe::gmsh {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Options::boundary.mode applied to Gmsh's classes.
BoundaryClasses apply_mode(BoundaryClasses classes, BoundaryMode mode) {
  if (mode == BoundaryMode::Features) return classes;
  for (std::size_t v = 0; v < classes.vert_class.size(); ++v) {
    VertClass& c = classes.vert_class[v];
    if (c == VertClass::Surface || c == VertClass::Feature || c == VertClass::Corner) {
      c = mode == BoundaryMode::Fixed ? VertClass::Fixed : VertClass::Corner;
      classes.vert_entity[v] = -1;
    }
  }
  return classes;
}

// Gmsh logs a warning per failed projection; quiet while we query, restored after.
class QuietGmsh {
 public:
  QuietGmsh() {
    try {
      ::gmsh::option::getNumber("General.Verbosity", verbosity_);
      ::gmsh::option::setNumber("General.Verbosity", 0);
    } catch (...) {
      verbosity_ = -1;
    }
  }
  ~QuietGmsh() {
    try {
      if (verbosity_ >= 0) ::gmsh::option::setNumber("General.Verbosity", verbosity_);
    } catch (...) {
    }
  }

 private:
  double verbosity_ = -1;
};

std::string fmt(const char* format, double a, double b = 0) {
  char buf[128];
  std::snprintf(buf, sizeof buf, format, a, b);
  return buf;
}

// The optimizer's positions as written into Gmsh: snapped onto the CAD
// (snap_to_model), then, where that made hexes worse, nodes kept off the
// CAD within `bound` (keep_off_cad) when the result is better for it.
struct Finished {
  std::vector<Eigen::Vector3d> written;
  std::vector<NodeUpdate> updates;
  std::vector<OffCadNode> off;
  QualityStats stats;   // of `written`
  QualityStats on_cad;  // with every moved node snapped
  double seconds = 0;
};

Finished finish(const ModelMesh& mm, const CadSurface& cad, const std::vector<Eigen::Vector3d>& input,
                const std::vector<Eigen::Vector3d>& optimized, double bound, int threads,
                int* unparametrized) {
  const auto t0 = std::chrono::steady_clock::now();
  Finished f;
  f.written = optimized;
  f.updates = snap_to_model(mm, f.written, cad, input, unparametrized);
  f.on_cad = quality_stats(mm.mesh, f.written, 10, threads);
  f.stats = f.on_cad;
  if (bound > 0 && f.written != optimized) {
    const QualityStats opt = quality_stats(mm.mesh, optimized, 0, threads);
    std::vector<Eigen::Vector3d> trial = f.written;
    std::vector<NodeUpdate> trial_updates = f.updates;
    std::vector<OffCadNode> off = keep_off_cad(mm, optimized, trial, trial_updates, bound, opt.min_sj);
    if (!off.empty()) {
      QualityStats st = quality_stats(mm.mesh, trial, 10, threads);
      if (worse_than(f.on_cad, st)) {
        f.written.swap(trial);
        f.updates.swap(trial_updates);
        f.off.swap(off);
        f.stats = std::move(st);
      }
    }
  }
  f.seconds = seconds_since(t0);
  return f;
}

// The first pass's untangle budget (outer iterations per pass), at most
// Options::untangle_max_iter. Measured on the tangled bench/cad runs with
// the current off-CAD pass (bench/results/experiments.md): 20 and 30 are up
// to 3x faster but leave the crankshaft at size 9 with 3 and 1 inverted
// hexes, where 50 leaves none; the outcome is not monotonic in the budget.
constexpr int kFirstPassUntangleIter = 50;

// One ring more than the untangler's rescue region (inverted_neighbourhood,
// 2 rings), so that every vertex it could release is counted.
constexpr int kReleaseRings = 3;

// How many boundary vertices near the hexes inverted in `stats` (kReleaseRings
// rings around them) the off-CAD pass could release: not Interior, Fixed,
// locked or periodic. The pass runs only when there is one.
int releasable_near_inverted(const ModelMesh& mm, const QualityStats& stats,
                             const BoundaryClasses& classes) {
  const HexMesh& mesh = mm.mesh;
  std::vector<char> periodic(mesh.nverts(), 0);
  for (const PeriodicLink& link : mm.periodic) periodic[link.slave] = periodic[link.master] = 1;
  std::vector<int> inverted;
  for (int h = 0; h < mesh.nhexes(); ++h)
    if (stats.sj[h] <= 0) inverted.push_back(h);
  const std::vector<std::uint8_t> region = vertex_rings(mesh, mm.topo, inverted, kReleaseRings);
  int n = 0;
  for (int v = 0; v < mesh.nverts(); ++v) {
    const VertClass c = classes.vert_class[v];
    n += region[v] && !periodic[v] && !mesh.vert_is_locked(v) && c != VertClass::Interior &&
         c != VertClass::Fixed;
  }
  return n;
}

// What the front end passes down to each core run.
struct Run {
  const Options& options;
  const ProgressFn& progress;
  const CoreOptimizer& core;
  std::chrono::steady_clock::time_point start;
  // Options::time_limit_s bounds the whole call: a later pass gets what is left.
  double time_left() const {
    return options.time_limit_s > 0 ? options.time_limit_s - seconds_since(start) : 1e300;
  }
};

// RunInfo's description of the model as read: sizes and classes.
void describe_model(const ModelMesh& mm, const CadSurface& cad, RunInfo& info) {
  info.nhexes = mm.mesh.nhexes();
  info.nverts = mm.mesh.nverts();
  info.locked = mm.nlocked;
  info.periodic_slaves = static_cast<int>(mm.periodic.size());
  info.npatches = mm.classes.npatches;
  info.ncurves = mm.classes.ncurves;
  info.mesh_only_patches = cad.n_mesh_only_patches();
  info.mesh_only_curves = cad.n_mesh_only_curves();
  info.discrete = !cad.any_cad();
  info.partitioned = mm.partitioned;
  for (VertClass c : mm.classes.vert_class) {
    switch (c) {
      case VertClass::Corner: ++info.corners; break;
      case VertClass::Feature: ++info.features; break;
      case VertClass::Surface: ++info.surfaces; break;
      case VertClass::Interior: ++info.interior; break;
      case VertClass::Fixed: ++info.fixed; break;
    }
  }
}

// The core's options for the first pass, from the user's.
// The optimizer moves the boundary on the mesh's own reference surface
// (the input's boundary quads, make_mesh_surface): a query costs about a
// microsecond there against 30 us to 1 ms for a Gmsh CAD projection. The
// CAD is queried to finish, when the result is snapped onto it
// (snap_to_model). The core's boundary rescue and polish release stay off:
// they let corners and features slide off their CAD entity, which the snap
// undoes and which then inverts hexes (measured on the bench/cad parts).
Options first_pass_options(const Options& options) {
  Options core_options = options;
  core_options.untangle_rescue = false;
  core_options.polish_release = false;
  // 0 keeps every node on its CAD entity; the core's own bound (on its
  // inner reference) then allows round-off only.
  if (options.max_boundary_deviation == 0) core_options.max_boundary_deviation = 1e-9;
  // Inversions the first pass leaves are mostly hexes that cannot be valid
  // with their nodes on the CAD; the off-CAD pass, with the full
  // untangle_max_iter, is what fixes them.
  core_options.untangle_max_iter = std::min(core_options.untangle_max_iter, kFirstPassUntangleIter);
  return core_options;
}

// After the first pass, periodic slaves jump to their masters' images; when
// any moved, the core runs again with every periodic node held so that their
// neighbours adapt. Its stages are appended to `report`.
void periodic_pass(const Run& run, const Options& core_options, const BoundaryClasses& classes,
                   const CadSurface& cad, ModelMesh& mm, Report& report, RunInfo& info) {
  if (mm.periodic.empty() || report.cancelled || follow_periodic_masters(mm, mm.mesh.points) <= 0) return;
  BoundaryClasses held = classes;
  for (const PeriodicLink& link : mm.periodic) {
    held.vert_class[link.slave] = VertClass::Fixed;
    held.vert_class[link.master] = VertClass::Fixed;
    held.vert_entity[link.slave] = held.vert_entity[link.master] = -1;
  }
  Report second = run.core(mm.mesh, core_options, run.progress, &held, &cad);
  for (StageReport s : second.stages) {
    s.name += " (periodic pass)";
    report.stages.push_back(s);
  }
  report.seconds += second.seconds;
  report.cancelled = report.cancelled || second.cancelled;
  info.periodic_second_pass = true;
}

// Option (a) of issue 22: hexes still inverted on the CAD, typically with
// two faces on one patch, which cannot be valid while all their nodes
// stay on it. The untangler runs again from the written positions with
// its boundary rescue, which lets the boundary nodes near them leave their
// patch, curve or point within 0.9 of the bound, then polish; finish()
// keeps a node off the CAD only within the bound. Adopted (into `fin`) only
// when better than the first result; its stages are appended to `report`
// either way.
void off_cad_pass(const Run& run, const Options& core_options, const BoundaryClasses& classes,
                  const CadSurface& cad, const std::vector<Eigen::Vector3d>& input, double bound,
                  ModelMesh& mm, Finished& fin, Report& report, RunInfo& info) {
  const Options& options = run.options;
  if (!(bound > 0 && fin.stats.inverted > 0 && !report.cancelled && run.time_left() > 0 &&
        options.boundary.mode == BoundaryMode::Features))
    return;
  if (releasable_near_inverted(mm, fin.stats, classes) <= 0) return;
  mm.mesh.points = fin.written;
  std::vector<StageReport> extra;
  for (const char* method : {"untangle", "polish"}) {
    if (report.cancelled || run.time_left() <= 0) break;
    Options o = core_options;
    if (options.time_limit_s > 0) o.time_limit_s = run.time_left();
    o.untangle_max_iter = options.untangle_max_iter;
    o.method = method;
    o.untangle_rescue = true;
    // Sliding a corner or a feature node along a patch takes it away
    // from its CAD point or curve, which the snap undoes; released only
    // within the bound of its own entity, keep_off_cad can keep it.
    o.untangle_rescue_slide = false;
    // The first run's pinned and sliding passes left these hexes
    // inverted; running them again from the snapped result was measured
    // to take most of this pass's time for nothing.
    o.untangle_rescue_only = true;
    Report r = run.core(mm.mesh, o, run.progress, &classes, &cad.inner());
    for (StageReport st : r.stages) {
      st.name += " (off-CAD pass)";
      extra.push_back(st);
    }
    report.cancelled = report.cancelled || r.cancelled;
    report.seconds += r.seconds;
  }
  int unparam = 0;
  Finished second = finish(mm, cad, input, mm.mesh.points, bound, options.threads, &unparam);
  const bool adopted = worse_than(fin.stats, second.stats);
  for (StageReport& st : extra) {
    if (!adopted) st.note += (st.note.empty() ? "" : "; ") + std::string("not adopted: not better on the CAD");
    report.stages.push_back(st);
  }
  if (adopted) {
    fin = std::move(second);
    info.nodes_unparametrized = unparam;
    info.off_cad_pass = true;
  }
}

// The report's output, deviation and message for the nodes as written. The
// core's rule (optimize/quality_order.h) decides: more collapsed hexes is
// worse, fewer inverted wins over a higher minimum. When the result is worse
// than the input, `fin` is emptied (nothing is written) and its stats become
// the input's.
void judge_result(const QualityStats& input_stats, double max_boundary_deviation, double rel, Finished& fin,
                  Report& report) {
  std::vector<NodeUpdate>& updates = fin.updates;
  std::vector<OffCadNode>& off = fin.off;
  QualityStats& output_stats = fin.stats;
  const QualityStats& on_cad = fin.on_cad;
  if (worse_than(output_stats, input_stats)) {
    report.kept_input = true;
    report.output = report.input;
    report.boundary_deviation = 0;
    report.message = "kept the input: the result as written onto the CAD (" +
                     quality_text(output_stats) + ") was worse than the input (" +
                     quality_text(input_stats) + ")";
    updates.clear();
    off.clear();
    output_stats = input_stats;
    return;
  }
  report.kept_input = false;
  report.output = summarize(output_stats);
  double deviation = 0;
  for (const OffCadNode& o : off) deviation = std::max(deviation, o.distance);
  report.boundary_deviation = deviation * rel;
  report.message = std::string(updates.empty() ? "unchanged" : "optimized") + ": min SJ " +
                   fmt("%.3f -> %.3f", input_stats.min_sj, output_stats.min_sj) + ", inverted " +
                   std::to_string(input_stats.inverted) + " -> " +
                   std::to_string(output_stats.inverted);
  if (off.empty()) {
    report.message += ", every node on its CAD entity";
  } else {
    report.message += "; " + std::to_string(off.size()) + " nodes left the CAD by up to " +
                      fmt("%.2g", deviation * rel) + " of the diagonal (--max-boundary-deviation " +
                      fmt("%.3g", max_boundary_deviation) +
                      "): with every node on the CAD, " + std::to_string(on_cad.inverted) +
                      " inverted and min SJ " + fmt("%.3f", on_cad.min_sj) +
                      " (--max-boundary-deviation 0 keeps them on it)";
  }
}

// Folded hexes explain a low result, measured on the positions written.
void note_folded(const ModelMesh& mm, const BoundaryClasses& classes, const QualityStats& output_stats,
                 Report& report) {
  const std::vector<int> folded = folded_hexes(mm.mesh, mm.topo, classes);
  report.folded_hexes = static_cast<int>(folded.size());
  int folded_inverted = 0;
  bool folded_min = false;
  for (int h : folded) {
    folded_inverted += output_stats.sj[h] <= 0;
    folded_min = folded_min || output_stats.sj[h] <= output_stats.min_sj;
  }
  if (!folded.empty() && (folded_inverted > 0 || folded_min))
    report.message += "; " + std::to_string(folded.size()) +
                      " hexes are folded on the surface (two faces on one patch; " +
                      std::to_string(folded_inverted) + " of them inverted" +
                      (folded_min ? ", and the lowest SJ is one of theirs" : "") +
                      "): with their nodes on it their SJ is about 0 at best";
}

// The report's remaining_inverted for the nodes as written (the core's
// list describes its first run, before the snap onto the CAD and the
// off-CAD pass). Nodes off the CAD count their distance from it against
// the bound; corners and features may leave theirs in the Features mode.
void explain_written(const ModelMesh& mm, const BoundaryClasses& classes, const Finished& fin,
                     const std::vector<Eigen::Vector3d>& input, double bound, const Options& options,
                     Report& report) {
  std::vector<double> dev(mm.mesh.nverts(), 0.0);
  for (const OffCadNode& o : fin.off) dev[o.v] = o.distance;
  const bool corners_move = options.boundary.mode == BoundaryMode::Features && bound > 0;
  const double explain_bound = options.max_boundary_deviation < 0 ? -1.0 : bound;
  report.remaining_inverted = explain_inverted(mm.mesh, mm.topo, classes,
                                               report.kept_input ? input : fin.written, fin.stats.sj,
                                               corners_move, dev, explain_bound);
}

}  // namespace

Report optimize(const Options& options, const ProgressFn& progress, RunInfo* info_out,
                const CoreOptimizer& core_in) {
  const CoreOptimizer core = core_in ? core_in : CoreOptimizer(&hexframe::optimize);
  const Run run{options, progress, core, std::chrono::steady_clock::now()};
  RunInfo info;
  require_gmsh_initialized();
  const QuietGmsh quiet;
  auto t0 = std::chrono::steady_clock::now();
  ModelMesh mm = read_model_mesh();
  const CadSurface cad(mm, options.threads);
  info.seconds_read = seconds_since(t0);
  describe_model(mm, cad, info);

  const std::vector<Eigen::Vector3d> input = mm.mesh.points;
  const QualityStats input_stats = quality_stats(mm.mesh, input, 10, options.threads);
  const BoundaryClasses classes = apply_mode(mm.classes, options.boundary.mode);

  t0 = std::chrono::steady_clock::now();
  const Options core_options = first_pass_options(options);
  Report report = core(mm.mesh, core_options, progress, &classes, &cad.inner());
  periodic_pass(run, core_options, classes, cad, mm, report, info);
  const double bound =
      options.max_boundary_deviation > 0 ? options.max_boundary_deviation * mm.diagonal : 0;
  Finished fin = finish(mm, cad, input, mm.mesh.points, bound, options.threads,
                        &info.nodes_unparametrized);
  off_cad_pass(run, core_options, classes, cad, input, bound, mm, fin, report, info);
  info.seconds_core = seconds_since(t0) - fin.seconds;
  info.cad_queries = cad.cad_queries();
  info.seconds_cad = cad.cad_seconds();

  t0 = std::chrono::steady_clock::now();
  info.inverted_on_cad = fin.on_cad.inverted;
  info.min_sj_on_cad = fin.on_cad.min_sj;
  report.nhexes = mm.mesh.nhexes();
  report.nverts = mm.mesh.nverts();
  report.input = summarize(input_stats);
  const double rel = mm.diagonal > 0 ? 1 / mm.diagonal : 0;
  const bool cancelled_note = report.cancelled;
  judge_result(input_stats, options.max_boundary_deviation, rel, fin, report);
  note_folded(mm, classes, fin.stats, report);
  explain_written(mm, classes, fin, input, bound, options, report);
  if (cancelled_note) report.message += " (stopped early: cancelled or time limit)";
  info.nodes_off_cad = static_cast<int>(fin.off.size());
  info.cad_deviation = report.boundary_deviation;
  for (const OffCadNode& o : fin.off)
    info.off_cad.push_back({mm.node_tags[o.v], mm.entity[o.v].dim, mm.entity[o.v].tag, o.distance * rel});
  apply_updates(mm, fin.updates);
  info.nodes_written = static_cast<int>(fin.updates.size());
  info.seconds_write = seconds_since(t0) + fin.seconds;
  if (info_out) *info_out = info;
  return report;
}

std::string run_info_json(const RunInfo& i) {
  auto num = [](double x) {
    if (!std::isfinite(x)) return std::string("null");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", x);
    return std::string(buf);
  };
  std::ostringstream o;
  auto b = [](bool x) { return x ? "true" : "false"; };
  o << "{\"hexes\":" << i.nhexes << ",\"vertices\":" << i.nverts << ",\"corners\":" << i.corners
    << ",\"features\":" << i.features << ",\"surfaces\":" << i.surfaces
    << ",\"interior\":" << i.interior << ",\"fixed\":" << i.fixed << ",\"locked\":" << i.locked
    << ",\"periodic_slaves\":" << i.periodic_slaves << ",\"patches\":" << i.npatches
    << ",\"curves\":" << i.ncurves << ",\"mesh_only_patches\":" << i.mesh_only_patches
    << ",\"mesh_only_curves\":" << i.mesh_only_curves << ",\"discrete\":" << b(i.discrete)
    << ",\"partitioned\":" << b(i.partitioned)
    << ",\"periodic_second_pass\":" << b(i.periodic_second_pass) << ",\"off_cad_pass\":" << b(i.off_cad_pass)
    << ",\"nodes_written\":" << i.nodes_written
    << ",\"nodes_unparametrized\":" << i.nodes_unparametrized << ",\"cad_queries\":" << i.cad_queries << ",\"seconds_cad\":" << i.seconds_cad
    << ",\"seconds_read\":" << i.seconds_read
    << ",\"seconds_core\":" << i.seconds_core << ",\"seconds_write\":" << i.seconds_write
    << ",\"inverted_on_cad\":" << i.inverted_on_cad << ",\"min_sj_on_cad\":" << num(i.min_sj_on_cad)
    << ",\"nodes_off_cad\":" << i.nodes_off_cad << ",\"cad_deviation\":" << num(i.cad_deviation)
    << ",\"off_cad\":[";
  for (std::size_t k = 0; k < i.off_cad.size(); ++k) {
    const OffCadRecord& r = i.off_cad[k];
    o << (k ? "," : "") << "{\"node\":" << r.node << ",\"dim\":" << r.dim << ",\"entity\":" << r.tag
      << ",\"distance\":" << num(r.distance) << "}";
  }
  o << "]}";
  return o.str();
}

}  // namespace hexframe::gmsh

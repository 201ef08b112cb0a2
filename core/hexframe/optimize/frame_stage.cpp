#include "hexframe/optimize/frame_stage.h"

#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/optimize/frame_system.h"
#include "hexframe/optimize/frame_terms.h"
#include "hexframe/optimize/quality_order.h"

namespace hexframe {

namespace {

using Eigen::Vector3d;
using frame::FrameSystem;

// Iterations without fewer inverted hexes after which the stage stops.
constexpr int kStall = 3;

// What the iteration keeps: its best iterate (fewest inverted hexes, then
// highest min SJ), the iteration that last lowered the inverted count, and
// why it stopped.
struct FrameRecord {
  std::vector<Vector3d> best;
  int best_inv = 0;
  double best_min = 0;
  int best_it = 1;
  bool solver_ok = true;
  int cut_total = 0;
  bool stalled = false, handed_off = false;

  void keep(int it, const std::vector<Vector3d>& points, const QualityStats& stats) {
    if (!best.empty() && !fewer_inverted_then_higher_min(stats.inverted, stats.min_sj, best_inv, best_min))
      return;
    if (!best.empty() && stats.inverted < best_inv) best_it = it;
    best = points;
    best_inv = stats.inverted;
    best_min = stats.min_sj;
  }
};

// Steps 2 and 3 of an iteration (frame_stage.h) from the mesh at `points`:
// assemble, solve, rebuild into `next`. False when the system cannot be
// assembled (result.note says so unless stopped) or the stop hook fired.
bool solve_and_rebuild(FrameSystem& sys, const std::vector<Vector3d>& points,
                       std::vector<Vector3d>& next, StageResult& result, FrameRecord& rec) {
  if (!sys.assemble(points)) {
    if (!sys.stopped()) result.note = "not run: every edge has zero length";
    return false;
  }
  Eigen::VectorXd z = sys.current();
  const auto ts = std::chrono::steady_clock::now();
  const SolveInfo info = sys.solve(z);
  result.solver_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
  result.solver_iterations.push_back(info.iterations);
  if (sys.stopped()) return false;
  rec.solver_ok = rec.solver_ok && info.converged;
  next = points;
  sys.rebuild(z, next);
  return !sys.stopped();
}

// Options::frame_step_control: the controlled step replaces `next` only
// when it is better. On heavily perturbed meshes, untangling may pass
// through inverting valid hexes; where it also undid collapsing edges, it
// wins unless it leaves more hexes inverted: a higher min SJ bought by a
// collapsing edge is no gain.
void control_step(const StageInput& in, const FrameSystem& sys, const std::vector<Vector3d>& points,
                  std::vector<Vector3d>& next, QualityStats& stats, FrameRecord& rec) {
  std::vector<Vector3d> controlled = next;
  int ratio_cuts = 0;
  const int cut = sys.limit_steps(points, controlled, &ratio_cuts);
  if (cut == 0) return;
  QualityStats cs = quality_stats(in.mesh, controlled, 0, in.options.threads);
  if (ratio_cuts > 0 ? cs.inverted <= stats.inverted
                     : fewer_inverted_then_higher_min(cs.inverted, cs.min_sj, stats.inverted, stats.min_sj)) {
    next.swap(controlled);
    stats = std::move(cs);
    rec.cut_total += cut;
  }
}

// The progress report after iteration `it`; false when the caller cancels.
bool report(const StageInput& in, int it, const QualityStats& stats) {
  Progress pr;
  pr.stage = "frame";
  pr.iteration = it;
  pr.max_iter = in.options.max_iter;
  pr.min_sj = stats.min_sj;
  pr.inverted = stats.inverted;
  return !in.progress || in.progress(pr);
}

// Whether the iteration ends after `it` with `stats`: nothing inverted,
// few enough left for the untangler's local passes (each further iteration
// here costs a whole-mesh solve for a handful of hexes), or stalled.
bool finished(const StageInput& in, int it, const QualityStats& stats, FrameRecord& rec) {
  if (stats.inverted == 0) return true;
  if (stats.inverted <= std::floor(in.options.frame_handoff_fraction * in.mesh.nhexes())) {
    rec.handed_off = true;
    return true;
  }
  if (it - rec.best_it >= kStall) {
    rec.stalled = true;
    return true;
  }
  return false;
}

std::string final_note(const FrameRecord& rec, bool cancelled) {
  std::string note = rec.best_inv == 0 ? "no inverted hex" : std::to_string(rec.best_inv) + " inverted remain";
  if (cancelled) note += ", cancelled";
  if (rec.stalled) note += ", stopped: no fewer inverted in 3 iterations";
  if (rec.handed_off) note += ", stopped: few enough left for the untangle stage";
  if (!rec.solver_ok) note += ", a linear solve did not converge";
  if (rec.cut_total > 0)
    note += ", step control shortened " + std::to_string(rec.cut_total) + " vertex moves";
  return note;
}

class FrameStage final : public Stage {
 public:
  std::string name() const override { return "frame"; }
  StageResult run(const StageInput& in, std::vector<Vector3d>& points) override;
};

StageResult FrameStage::run(const StageInput& in, std::vector<Vector3d>& points) {
  StageResult result;
  const int max_iter = in.options.max_iter;
  if (max_iter <= 0 || in.mesh.nhexes() == 0) {
    result.note = max_iter <= 0 ? "not run: max_iter is 0" : "not run: no hexes";
    return result;
  }
  // Polled inside the iteration (construction, assembly, every CG
  // iteration): the pipeline answers from its time limit and earlier
  // cancellation, without calling the caller's progress callback.
  int it = 0;
  auto stop = [&]() {
    if (!in.progress) return false;
    Progress pr;
    pr.stage = "frame";
    pr.iteration = it;
    pr.max_iter = max_iter;
    pr.poll = true;
    return !in.progress(pr);
  };
  FrameSystem sys(in, stop);
  FrameRecord rec;
  std::vector<Vector3d> next;
  for (it = 1; it <= max_iter && !sys.stopped(); ++it) {
    if (!solve_and_rebuild(sys, points, next, result, rec)) break;
    QualityStats stats = quality_stats(in.mesh, next, 0, in.options.threads);
    if (in.options.frame_step_control) control_step(in, sys, points, next, stats, rec);
    points.swap(next);
    result.iterations = it;
    rec.keep(it, points, stats);
    if (!report(in, it, stats)) {
      result.cancelled = true;
      break;
    }
    if (finished(in, it, stats, rec)) break;
  }
  if (sys.stopped()) result.cancelled = true;
  if (rec.best.empty() && result.cancelled) result.note = "cancelled before the first iteration ended";
  if (!rec.best.empty()) {
    points = rec.best;
    if (result.note.empty()) result.note = final_note(rec, result.cancelled);
  }
  return result;
}

}  // namespace

std::unique_ptr<Stage> make_frame_stage() { return std::make_unique<FrameStage>(); }

FrameEnergies frame_energies(const StageInput& in, const std::vector<Vector3d>& points) {
  using frame::frame_face_center;
  using frame::frame_hex_center;
  const HexMesh& mesh = in.mesh;
  const HexTopology& topo = in.topo;
  FrameEnergies e;
  auto unit = [](const Vector3d& v, bool* ok) {
    const double n = v.norm();
    *ok = n > 0;
    return n > 0 ? Vector3d(v / n) : Vector3d::Zero();
  };
  for (int h = 0; h < mesh.nhexes(); ++h) {
    const Vector3d c = frame_hex_center(mesh, points, h);
    std::array<Vector3d, 6> v, u;
    std::array<bool, 6> ok{};
    for (int lf = 0; lf < 6; ++lf) {
      const int n = topo.hex_neighbor[h][lf];
      v[lf] = (n >= 0 ? frame_hex_center(mesh, points, n) : frame_face_center(mesh, points, h, lf)) - c;
      u[lf] = unit(v[lf], &ok[lf]);
    }
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        for (int a = 2 * i; a <= 2 * i + 1; ++a)
          for (int b = 2 * j; b <= 2 * j + 1; ++b) {
            const double d = v[a].dot(v[b]);
            e.orthogonality += d * d;
            const double dc = u[a].dot(u[b]);
            e.orthogonality_cos += dc * dc;
          }
    for (int d = 0; d < 3; ++d)
      if (ok[2 * d] && ok[2 * d + 1]) {
        const double s = u[2 * d].dot(u[2 * d + 1]) + 1.0;
        e.straightness += s * s;
      }
    for (int lf = 0; lf < 6; ++lf) {
      const int q = topo.hex_boundary[h][lf];
      if (q < 0 || !ok[lf]) continue;
      const auto& cls = in.classes;
      if (static_cast<int>(cls.quad_patch.size()) != topo.nboundary() || cls.quad_patch[q] < 0)
        continue;
      const Vector3d n =
          in.surface.closest_on_patch(cls.quad_patch[q], frame_face_center(mesh, points, h, lf)).direction;
      const double s = u[lf].dot(n) - 1.0;
      e.align += s * s;
    }
  }
  FrameSystem sys(in, {});
  if (sys.assemble(points)) e.linearized = sys.energy_at(sys.current());
  return e;
}

}  // namespace hexframe

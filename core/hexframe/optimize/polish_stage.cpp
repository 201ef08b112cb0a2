#include "hexframe/optimize/polish_stage.h"

#include <algorithm>
#include <string>
#include <tuple>

#include "hexframe/optimize/boundary_release.h"
#include "hexframe/optimize/polisher.h"

namespace hexframe {

namespace {

using polish::Polisher;
using polish::kBand;
using polish::kStepsPerVisit;

// Accepted steps per mean-phase visit after the first sweep (which takes
// kStepsPerVisit): one. The sweeps run to convergence, and a visit's later
// steps move the vertex on towards an optimum its neighbours are about to
// shift: one step per visit reached higher means in fewer trials; the
// first sweep keeps three, for a phase that gets only one sweep
// (bench/results/experiments.md).
constexpr int kMeanStepsPerVisit = 1;

// A round is stale when it raises the minimum by less than polish_tol and
// lowers the bad hexes' deficit by less than this fraction.
constexpr double kDeficitRel = 0.05;

// Rounds in a row gaining less than polish_tol before the stage stops.
constexpr int kPatience = 3;

// Release rounds (StallRelease) and which hexes count as the worst:
// SJ within this margin of the global minimum. The worst hexes change as
// they rise and each release reaches the new ones, so the limit is set well
// above the sequences seen (which end by themselves, nothing left to
// release), and a short limit stops a long one half way.
constexpr int kReleaseRounds = 32;
constexpr double kReleaseMargin = 0.05;
constexpr double kSharpBeta = 100.0;

// What the min phase does when its rounds stall with the minimum below
// polish_sj_threshold (polish_release, BoundaryMode::Features only), up to
// kReleaseRounds times: release the boundary near the worst hexes
// (optimize/boundary_release.h: corners and features slide; if none is
// left, the boundary leaves the surface within the deviation bound, for
// folded reference surfaces such as dragon_in's and sphinx's); when nothing
// is left to release, sharpen the soft minimum once, so the trials follow
// the worst frame more closely (only at the end: a sharp soft minimum from
// the start lowers the mean and some minima; bench/results/experiments.md).
struct StallRelease {
  const StageInput& in;
  Polisher& p;
  bool may_release;
  int rounds = 0, released = 0, off_surface = 0;
  bool sharpened = false;

  StallRelease(const StageInput& input, Polisher& polisher)
      : in(input),
        p(polisher),
        may_release(input.options.polish_release && input.options.boundary.mode == BoundaryMode::Features) {}

  // True when something was released or sharpened (the rounds go on).
  bool operator()() {
    if (!may_release || rounds >= kReleaseRounds || p.min_sj() >= in.options.polish_sj_threshold)
      return false;
    ++rounds;
    const int n = p.release(ReleaseLevel::CornersAndFeaturesSlide, kReleaseMargin, 0);
    released += n;
    if (n > 0) return true;
    // Polish leaves the surface only under a finite bound.
    const double limit = release_off_surface_limit(in.options, in.diagonal);
    const int m = limit > 0 && limit < kUnboundedRelease
                      ? p.release(ReleaseLevel::OffSurface, kReleaseMargin, limit)
                      : 0;
    off_surface += m;
    if (m > 0) return true;
    if (p.beta < kSharpBeta) {
      p.beta = kSharpBeta;
      sharpened = true;
      return true;
    }
    return false;
  }

  std::string note() const {
    std::string note;
    if (released > 0)
      note += "; released " + std::to_string(released) +
              " corner/feature vertices of the worst hexes to slide on the surface";
    if (off_surface > 0)
      note += "; " + std::to_string(off_surface) +
              " boundary vertices of the worst hexes left the surface (within 0.9 of the bound)";
    if (sharpened) note += "; soft-min beta raised to " + std::to_string(static_cast<int>(kSharpBeta));
    return note;
  }
};

// The min phase's stall test: a round is stale when it raises the global
// minimum by less than polish_tol and lowers the bad hexes' deficit below
// the bad level (recounted when the level moved) by less than kDeficitRel
// (or polish_tol); stale() after kPatience stale rounds in a row.
struct StallTest {
  double prev_min, prev_deficit;
  int stale = 0;
  int prev_levels = 0;

  explicit StallTest(const Polisher& p) : prev_min(p.min_sj()), prev_deficit(p.deficit()) {}

  bool stale_after(const StageInput& in, const Polisher& p, double min_sj, int levels) {
    const double def = p.deficit();
    if (levels != prev_levels) prev_deficit = def;
    prev_levels = levels;
    const double drop = prev_deficit - def;
    const bool gained = min_sj - prev_min >= in.options.polish_tol ||
                        (drop >= kDeficitRel * prev_deficit && drop >= in.options.polish_tol);
    prev_min = min_sj;
    prev_deficit = def;
    stale = gained ? 0 : stale + 1;
    return stale >= kPatience;
  }
};

// The progress report after round or sweep `iteration`; false when the
// caller cancels.
bool report(const StageInput& in, int iteration, int max_iter, double min_sj, int inverted) {
  Progress pr;
  pr.stage = "polish";
  pr.iteration = iteration;
  pr.max_iter = max_iter;
  pr.min_sj = min_sj;
  pr.inverted = inverted;
  return !in.progress || in.progress(pr);
}

// Min phase: up to `rounds` rounds raising the worst hexes, the bad level
// following the minimum, `release` when they stall. Sets
// result.iterations and result.note.
void min_phase(const StageInput& in, Polisher& p, int rounds, int max_iter, StallRelease& release,
               StageResult& result) {
  StallTest stall(p);
  int levels = 0;
  long long visits = 0;
  result.note = "stopped: iteration limit";
  if (rounds > 0) p.seed();
  for (int iter = 1; iter <= rounds; ++iter) {
    visits += static_cast<long long>(p.next.size());
    const int nmoved = p.round();
    result.iterations = iter;
    const auto [min_sj, inverted] = p.min_and_inverted();
    if (!report(in, iter, max_iter, min_sj, inverted)) {
      result.cancelled = true;
      result.note = "cancelled";
      break;
    }
    // The level follows the minimum: hexes that came within kBand of it
    // join the queue.
    if (p.follow_level(min_sj + kBand)) ++levels;
    const bool empty = nmoved == 0 || p.next.empty();
    if (empty || stall.stale_after(in, p, min_sj, levels)) {
      if (release()) {
        stall.stale = 0;
        p.seed();
        continue;
      }
      result.note = !empty ? "stopped: gain below tolerance"
                    : nmoved == 0 ? "stopped: no move gains"
                                  : "stopped: nothing left below the level";
      break;
    }
  }
  result.note += "; bad level " + std::to_string(p.bad_level).substr(0, 5) + " (" + std::to_string(levels) +
                 " raises), " + std::to_string(visits) + " vertex visits";
}

// Mean phase, on a valid mesh after the min phase: sweeps over the
// movable vertices raising the summed soft minimum of each vertex's hexes,
// the floor keeping every hex below the final bad level where it is (so
// the minimum found by the min phase stays). The first sweep visits every
// movable vertex, the later ones the active set (kMeanWake). Ends after
// `sweeps` sweeps, when the active set is empty, or when a sweep raises
// the global mean SJ by less than polish_tol. Returns its note.
std::string mean_phase(const StageInput& in, Polisher& p, int sweeps, int max_iter, StageResult& result) {
  p.mean_mode = true;
  p.mean_floor = p.bad_level;
  p.mean_min = p.min_sj();
  const double mean_before = p.mean_sj();
  double prev_mean = mean_before;
  p.next.clear();
  std::fill(p.queued.begin(), p.queued.end(), 0);
  p.seed_all();
  int done = 0;
  std::string why = "sweep limit";
  while (done < sweeps) {
    if (p.next.empty()) {
      why = "no vertex left to gain";
      break;
    }
    p.mean_visits += static_cast<long long>(p.next.size());
    p.mean_steps = done == 0 ? kStepsPerVisit : kMeanStepsPerVisit;
    p.round();  // fills p.next with the next sweep's active set
    ++done;
    ++result.iterations;
    if (!report(in, result.iterations, max_iter, p.min_sj(), 0)) {
      result.cancelled = true;
      return "";
    }
    const double m = p.mean_sj();
    if (m - prev_mean < in.options.polish_tol) {
      why = "gain below tolerance";
      break;
    }
    prev_mean = m;
  }
  return "; mean phase " + std::to_string(done) + " sweeps (" + why + ", " + std::to_string(p.mean_visits) +
         " vertex visits), mean SJ " + std::to_string(mean_before).substr(0, 6) + " -> " +
         std::to_string(p.mean_sj()).substr(0, 6);
}

class PolishStage : public Stage {
 public:
  std::string name() const override { return "polish"; }

  StageResult run(const StageInput& in, std::vector<Eigen::Vector3d>& points) override {
    StageResult result;
    if (in.mesh.nhexes() == 0) {
      result.note = "empty mesh";
      return result;
    }
    Polisher p(in, points);
    p.setup();
    // The minimum comes first, in up to polish_max_iter rounds; the mean
    // phase then has its own polish_mean_sweeps, so that a min phase that
    // runs into its limit (long release sequences) does not starve it.
    // polish_max_iter 0 turns the stage off.
    const int min_rounds = std::max(0, in.options.polish_max_iter);
    const int mean_sweeps = min_rounds > 0 ? std::max(0, in.options.polish_mean_sweeps) : 0;
    const int max_iter = min_rounds + mean_sweeps;
    StallRelease release(in, p);
    min_phase(in, p, min_rounds, max_iter, release, result);
    if (mean_sweeps > 0 && !result.cancelled && p.min_sj() > 0) {
      p.beta = in.options.polish_softmin_beta > 0 ? in.options.polish_softmin_beta : 40.0;
      const std::string note = mean_phase(in, p, mean_sweeps, max_iter, result);
      if (result.cancelled) result.note = "cancelled";
      result.note += note;
    }
    result.note += release.note();
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> make_polish_stage() { return std::make_unique<PolishStage>(); }

}  // namespace hexframe

// Polisher: the polish stage's working state and its vertex visits
// (internal to the polish stage; optimize/polish_stage.h states the
// method, polish_stage.cpp runs the rounds and phases).
//
// setup() takes the stage's input: per hex its SJ, per vertex its length
// scale, class and entity, the trial lattice and the bad level. round()
// visits the queued vertices once (worst first, coloured so that no two
// vertices of a colour share a hex, the colours' vertices on a worker
// pool) and queues the next round's; improve_vertex() is one vertex's
// visit: the soft-minimum ascent direction (polish_objective.h), trial
// steps placed on the lattice, the reference and the release limits
// (place_trial), the accept tests, and the requeueing. release() lets the
// boundary near the worst hexes go (optimize/boundary_release.h).
// Fields are public: the stage's phases set the mode and read the state.
// Cost: setup O(vertices + hexes); a round O(queued vertices x their hexes)
// plus O(queued log queued) for its order.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "hexframe/optimize/boundary_release.h"
#include "hexframe/optimize/polish_objective.h"
#include "hexframe/optimize/stage.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {
namespace polish {

// Halvings of the trial step, and accepted steps per vertex visit (each
// starting from twice the last accepted one, at most polish_step times the
// vertex's edge length).
constexpr int kHalvings = 12;
constexpr int kStepsPerVisit = 3;

// The bad level follows the minimum this far above it. Every round revisits
// the vertices of every hex in the band, so its cost follows the number of
// hexes there, which is large on Gmsh subdivision meshes (SJ crowds at
// 0.4-0.5): a narrow band keeps polish cheap there at a small cost in
// minimum (bench/results/experiments.md).
constexpr double kBand = 0.02;

struct Polisher {
  // Inputs.
  const StageInput& in;
  std::vector<Eigen::Vector3d>& x;
  // Parameters.
  double beta = 40.0;
  double step = 0.25;
  std::unique_ptr<WorkerPool> pool;
  // Working state: SJ per hex and per vertex its length scale (the (hex, lv)
  // incidences are in.topo.vert_hexes / vert_hex_corner).
  std::vector<double> sj;
  std::vector<double> vert_size;
  // Per vertex the first trial length of its next visit: twice its last
  // accepted step (at most polish_step x vert_size).
  std::vector<double> vstep;
  // Per vertex the class and entity polish moves it by: in.classes', until
  // release() lets boundary vertices of the worst hexes go
  // (optimize/boundary_release.h).
  std::vector<VertClass> vclass;
  std::vector<int> ventity;
  // Released off the surface: when off[v].limit > 0, v moves in 3D within
  // that distance of its patch (empty until a vertex is released so).
  std::vector<OffSurfaceBound> off;
  // Trial positions are rounded to a lattice of spacing `quantum` (a tiny
  // fraction of the input diagonal) anchored at the input's lowest corner.
  // Polish is a greedy accept/reject search: without the lattice, round-off
  // (the same mesh at another scale is rounded differently) grows through
  // the normalized gradient directions until some accept test flips, and
  // results then differ by a visible fraction of an edge across scales.
  // On the lattice the visited positions are the same at every scale.
  Eigen::Vector3d lattice_origin = Eigen::Vector3d::Zero();
  double quantum = 0;
  // The global minimum SJ when the stage started: the tie tolerance may not
  // take any hex below it (so the stage never returns a lower minimum).
  double floor_sj = -1.0;
  // Options::min_edge_ratio: no move takes an incident hex's edge ratio
  // below min(its ratio before the move, this). The SJ cannot see an edge
  // shrinking towards zero, and without this bound polish raised the SJ by
  // collapsing edges (issue 23: ratios of 1e-8 at SJ 0.2).
  double ratio_floor = 0.1;
  // Hexes with SJ below this level (rounded: quantize) are "bad": the larger
  // of polish_sj_threshold and the global minimum + kBand. It only rises.
  double bad_level = 0.3;
  double bad_key = 0;
  int nbad0 = 1;
  // The work queue: vertices to visit in the next round (flag + list).
  std::vector<std::uint8_t> queued;
  std::vector<int> next;
  // Per vertex: its last visit found no move (cleared when it moves).
  std::vector<std::uint8_t> stuck;
  // Mean phase (after the min phase): moves raise the sum over the incident
  // hexes of a soft minimum of their nine frames (hex_soft_min) and take no
  // hex's SJ below min(its SJ, mean_floor).
  bool mean_mode = false;
  double mean_floor = 0;
  double mean_min = 0;  // the global minimum SJ when the mean phase started
  int mean_steps = kStepsPerVisit;  // accepted steps per visit in this sweep
  long long mean_visits = 0;
  // Colouring scratch: per hex, the colours of this round's vertices in it.
  std::vector<std::uint64_t> hex_colours;

  // Per-thread scratch of a vertex visit.
  struct Scratch {
    std::vector<SoftTerm> terms;
    std::vector<std::array<Eigen::Vector3d, 8>> pts;  // incident hexes' corners
    std::vector<HexFrames> frames;                   // their frames
    std::vector<EdgeBound> edges;                    // their edge-ratio bounds
    std::vector<double> nsj, old_sj, qs;
    // Mean phase: per incident hex its trial soft minimum, its reference
    // (SJ at the visit's start) and its four constant frames' weights.
    std::vector<double> soft, ref, zconst;
    std::vector<int> order;  // incident hexes by their SJ, lowest first
    std::vector<int> requeue;        // hexes whose vertices go into the next round
    std::vector<int> requeue_verts;  // single vertices for the next round
    int nmoved = 0;
  };

  Polisher(const StageInput& input, std::vector<Eigen::Vector3d>& points)
      : in(input), x(points) {}

  bool is_bad(double q) const { return quantize(q) < bad_key; }

  // Weight of the edge ratio in the soft minimum: a hex at the bound counts
  // as a hex at the bad level.
  double ratio_weight() const { return bad_level / ratio_floor; }

  Eigen::Vector3d snap(const Eigen::Vector3d& p) const;

  std::array<Eigen::Vector3d, 8> corners(int h) const;

  // Soft minimum S of the scaled determinants of the frames depending on v,
  // at its current position, and its gradient; s.pts holds the corners of
  // v's hexes. s.terms gets each frame's value and gradient (five per hex,
  // in incidence order: hex_soft_min_sum_grad reads them), then, with
  // `weights`, one edge-ratio term per hex; without `weights` S and grad
  // are not computed (1 and zero).
  double vertex_soft_min(int v, Eigen::Vector3d& grad, Scratch& s, bool weights = true) const;

  // s.order: the positions 0..ninc-1 of v's hexes by their SJ, lowest first
  // (ties by position). Insertion sort: a vertex has a handful of hexes.
  void sort_by_sj(int b, int ninc, Scratch& s) const;

  // The visit's copies of v's incident hexes: corners, edge bounds, SJ, and
  // the frames that do not use v (they stay as they are during the visit;
  // in the mean phase also their soft-minimum weights).
  void load_visit(int v, int b, int ninc, Scratch& s) const;

  // The trial position of v for the raw point `raw`: snapped, back on its
  // patch or curve, within its release limit. False when there is nothing
  // to try (not finite, no move) or the trial would break the deviation
  // bound the pipeline holds the stage to: the reference a vertex is
  // projected onto may sit off the patches it is measured on (the Gmsh
  // path's curves and patches come from different fits).
  bool place_trial(int v, const Eigen::Vector3d& x0, const Eigen::Vector3d& raw, bool clamped,
                   Eigen::Vector3d& cand) const;

  // After v's visit: the moved count and the vertices to visit next (the
  // mean phase's active set; in the min phase the still-bad hexes and the
  // stuck neighbours of a move, or one visit for the neighbours of a vertex
  // that could not move).
  void after_visit(int v, int b, int ninc, bool moved_any, double visit_gain, Scratch& s);

  // The unit ascent direction d of v's objective (the min phase's soft
  // minimum, or the mean phase's sum of per-hex soft minima) within its
  // allowed motion; s0 and sum0 get the objective's value now. False when
  // there is no usable direction.
  bool ascent_direction(int v, int ninc, const VertexMotion& motion, Scratch& s, Eigen::Vector3d& d,
                        double& s0, double& sum0) const;

  // The accept tests of trial position cand of v (optimize/polish_stage.h)
  // over v's ninc hexes (incidences from b), s.nsj getting their trial SJ;
  // m0 the lowest of their SJ now, s0 / sum0 the objective now. `gain` gets
  // the mean phase's rise of its sum (when accepted).
  bool accept_trial(int v, int b, int ninc, const Eigen::Vector3d& cand, double m0, double s0,
                    double sum0, Scratch& s, double& gain) const;

  // Tries to move vertex v; returns whether it moved. Touches x[v] and the
  // sj of v's hexes only (so vertices sharing no hex may run concurrently);
  // appends to s.requeue the hexes whose vertices must be revisited.
  bool improve_vertex(int v, Scratch& s);

  void setup();

  int count_bad() const;

  // Raises the bad level to `level` when that is higher, queues the
  // vertices of the hexes that became bad, and recounts them. O(hexes).
  bool follow_level(double level);

  // The global minimum SJ and the inverted count (SJ <= 0), on the pool,
  // per worker: both are exact whatever the order. O(hexes).
  std::pair<double, int> min_and_inverted() const;

  bool vert_moves(int v) const;

  void enqueue_vert(int v);

  void enqueue_hex(int h);

  // Queues every movable vertex (mean phase). O(vertices).
  void seed_all();

  double mean_sj() const;

  // Queues the movable vertices of every bad hex (at the start and after a
  // release). O(hexes).
  void seed();

  // Sum over the bad-level deficit of every hex, per bad hex at the start:
  // falls as the bad hexes rise (the stall test's measure). O(hexes).
  double deficit() const;

  // One round: the queued vertices, worst first (lowest incident SJ, then
  // index), greedily coloured in that order so that no two vertices of a
  // colour share a hex; the colours are visited in turn, the vertices of
  // one colour are independent and may be split over threads. The result
  // does not depend on the thread count.
  // Returns how many vertices moved; fills `next` for the following round.
  int round();

  // Releases the boundary near the worst hexes (SJ within `margin` of the
  // global minimum) at `level`, off-surface ones within `limit`
  // (optimize/boundary_release.h; the nearest patches measured now).
  // Returns how many vertices were released.
  int release(ReleaseLevel level, double margin, double limit);

  double min_sj() const { return min_and_inverted().first; }
};

}  // namespace polish
}  // namespace hexframe

// Options and Report: the plain structs every front end fills and reads.
//
// One flat set of documented fields (in the spirit of gmsh.h). Front ends
// reach them by name only through optimize/option_registry.h, which declares
// each field's user-facing name, type, range and help once. Lengths that are "relative" are fractions
// of the input's bounding-box diagonal, so results do not depend on scale.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/quality.h"

namespace hexframe {

struct Options {
  // "auto" (frame, then untangle only if hexes are still inverted, then
  // polish; frame is skipped on a valid, mostly irregular mesh: pipeline.h),
  // or one stage alone: "frame", "untangle", "polish".
  std::string method = "auto";
  // How boundary vertices may move: Features (S/F/C classes, slide on the
  // surface), Corners (every boundary vertex pinned to its input position, as
  // in the paper's experiments), Fixed (boundary never moves).
  BoundaryOptions boundary;

  // Frame stage (the paper). Weights of each energy term.
  double w_orthogonality = 1.0;   // E_o, eq. 1
  double w_straightness = 1.0;    // E_s, eq. 2
  double w_align = 1.0;           // E_align, boundary frame lines along the normal
  double alpha = 100.0;           // E_conformity, features and corners (eq. 3)
  double beta = 100.0;            // E_conformity, surface vertices (eq. 3)
  double w_regularization = 1e-3; // pull toward the current centers (well-posedness)
  int max_iter = 10;              // frame-stage iterations (targets, solve, rebuild)
  // Target lengths (docs/FRAME_ENERGY.md): hex extents smoothed along frame
  // lines this many passes, and floored at frame_length_floor times the local
  // mean edge length so collapsed hexes are pushed back open.
  int frame_length_smoothing = 1;
  double frame_length_floor = 0.2;
  double frame_solver_tolerance = 1e-5;  // CG relative residual of each frame solve
  // Rebuild: weight of the paper's "vertex = mean of its hexes' centers"
  // (plus the current, smoothed offset from it) against fitting the new hex
  // centers to the solved ones (bench/results/experiments.md).
  double frame_rebuild_weight = 10.0;
  // Membrane stiffness of boundary-vertex displacements along boundary
  // edges (damps the tangential modes the face centers do not see).
  double frame_surface_smoothing = 1.0;
  // Step control (beyond the paper): a rebuild may not invert a hex that was
  // valid; the moves of its vertices are halved, then undone, until none is.
  bool frame_step_control = true;
  // Hand-off (beyond the paper): the stage stops once at most this fraction
  // of the hexes is left inverted, for the untangle stage to finish locally
  // (0: until none is, as in the paper). Below 1/fraction hexes it never
  // stops early; when no untangle stage follows (method "frame") the
  // pipeline sets it to 0.
  double frame_handoff_fraction = 1e-5;

  // Untangle stage.
  int untangle_max_iter = 200;    // outer iterations (eps updates)
  int untangle_sweeps = 1;        // vertex Newton sweeps per outer iteration (at most)
  double untangle_lambda = 1.0;   // weight of the volume term (det^2 + 1) / chi
  // Hexes within this many layers of an inverted one are worked on (more
  // when the stage makes no progress); the rest of the mesh stays put.
  int untangle_rings = 2;
  // When inversions remain, release the boundary near them step by step
  // (corners slide, features leave their curves, then the surface within
  // max_boundary_deviation); docs/UNTANGLE_POLISH.md. Features mode only.
  bool untangle_rescue = true;
  // Corners and features may slide: features along their curves in the
  // untangler's sliding pass, and the rescue's first two levels (corners
  // slide on their surface, features leave their curves). Off, corners and
  // features stay until the rescue's last level, which moves them within
  // max_boundary_deviation of where they are: what a caller that measures
  // each vertex against its own entity needs (the Gmsh path's off-CAD pass,
  // against the CAD).
  bool untangle_rescue_slide = true;
  // Start with the rescue, skipping the pinned and sliding passes: for an
  // input that already went through them (the Gmsh path's off-CAD pass,
  // from the first run's result). Only with untangle_rescue in the
  // Features mode.
  bool untangle_rescue_only = false;

  // Polish stage.
  int polish_max_iter = 100;      // rounds of the polish min phase's work queue
  double polish_sj_threshold = 0.3;    // hexes below this SJ are "bad"
  double polish_worst_fraction = 0.05; // accepted, not used (polish_stage.h)
  double polish_softmin_beta = 40.0;   // sharpness of the soft minimum of SJ frames
  double polish_step = 0.25;           // first trial step, times the local edge length
  double polish_tol = 1e-4;            // stop when a sweep gains less (in SJ units)
  // When polish stalls below polish_sj_threshold, let Corner and Feature
  // vertices of the worst hexes slide on the surface (Features mode only).
  bool polish_release = true;
  // After the min phase: at most this many sweeps raising the summed soft
  // minimum of each vertex's hexes without taking any hex below min(its SJ,
  // the final bad level), so the global minimum cannot fall; they end
  // earlier when a sweep raises the mean SJ by less than polish_tol (0:
  // off). docs/UNTANGLE_POLISH.md.
  int polish_mean_sweeps = 30;

  // No polish move or frame-stage rebuild takes a hex's edge ratio
  // (shortest / longest edge) below this; a hex already below it may not
  // fall further. The scaled Jacobian cannot see a collapsing edge, so
  // without this bound raising the SJ could shrink edges towards zero.
  // 0 turns the bound off.
  double min_edge_ratio = 0.1;

  // Guards. max_boundary_deviation: relative to the bounding-box diagonal;
  // a negative value removes the bound. time_limit_s <= 0: no limit.
  double max_boundary_deviation = 0.005;
  double time_limit_s = 0.0;
  // Worker threads for the native build; 0 = all cores. Results do not
  // depend on it.
  int threads = 0;
};

// What a progress callback is told; it returns false to cancel.
struct Progress {
  std::string stage;   // "frame", "untangle", "polish"
  int iteration = 0;   // 1-based within the stage
  int max_iter = 0;
  double min_sj = 0;
  int inverted = 0;
  // A stage polling for cancellation inside an iteration (the frame stage's
  // assembly and CG): no new figures. run_pipeline answers it from the time
  // limit and earlier cancellation alone and does not pass it on to the
  // caller's callback.
  bool poll = false;
};
using ProgressFn = std::function<bool(const Progress&)>;

// A summary of mesh quality as reports carry it (no per-hex arrays).
struct QualitySummary {
  double min_sj = 0;
  double mean_sj = 0;
  int inverted = 0;
  int below_0_2 = 0;
  int below_0_5 = 0;
  double min_edge_ratio = 0;  // QualityStats' fields of the same names
  int collapsed = 0;
  double max_condition = 0;
  std::array<int, 20> histogram{};
};
QualitySummary summarize(const QualityStats& stats);

struct StageReport {
  std::string name;
  int iterations = 0;
  double seconds = 0;
  QualitySummary quality;            // after the stage
  double boundary_deviation = 0;     // largest, relative to the diagonal
  std::string note;                  // e.g. "not needed", "stopped: no gain"
  // Per stage iteration, the CG iterations of its main linear solve (the
  // frame stage's system; empty for stages without one), and their time.
  std::vector<int> solver_iterations;
  double solver_seconds = 0;
};

// Why a hex is still inverted (optimize/explain_inverted.h): a frame whose
// vertices cannot move, two faces on one surface patch, a boundary vertex
// held at the deviation bound, or none of these (the stages stopped first).
enum class InvertedReason { Pinned, Folded, AtBound, NotReached };
struct InvertedHex {
  int hex = 0;  // 0-based
  InvertedReason reason = InvertedReason::NotReached;
};
// "pinned", "folded", "at the boundary bound", "not reached".
const char* inverted_reason_name(InvertedReason reason);

struct Report {
  int nhexes = 0;
  int nverts = 0;
  QualitySummary input;
  QualitySummary output;
  std::vector<StageReport> stages;
  double boundary_deviation = 0;     // of the output, relative to the diagonal
  double seconds = 0;
  bool kept_input = false;           // never-worse guard returned the input
  bool cancelled = false;            // progress callback or time limit stopped it
  // Hexes with two boundary faces on one surface patch (analysis/folded_hexes.h):
  // none can be valid while its nodes stay on the surface.
  int folded_hexes = 0;
  // Each hex of the output still inverted, with its reason, ascending.
  std::vector<InvertedHex> remaining_inverted;
  std::string message;               // one line for the user
};

}  // namespace hexframe

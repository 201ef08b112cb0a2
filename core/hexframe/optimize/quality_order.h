// quality_order: when one mesh state is worse than another, the one rule
// the pipeline's stage rollback, its final never-worse guard and the Gmsh
// path's guard on the nodes as written share.
//
// worse_than(a, b): a is worse than b when
//   - a has more unusable hexes (inverted, or collapsed: edge ratio below
//     kCollapsedEdgeRatio) than b. A collapsed hex breaks a solver as an
//     inverted one does, and the scaled Jacobian cannot see it: so a result
//     with a collapsed hex its input did not have is refused unless it
//     fixes more inverted hexes than it collapses (a higher SJ bought by
//     shrinking an edge is no gain); else
//   - a has more inverted hexes than b (fewer inverted always wins over a
//     higher minimum); else
//   - a lower min SJ; else
//   - a lower mean SJ.
// fewer_inverted_then_higher_min(a, a_min, b, b_min): the same rule's first
// two keys for the untangler's iterates, which it compares every outer
// iteration and keeps neither collapse counts nor the mean for (polish,
// with the edge-ratio bound, runs after it, and the stage rollback judges
// its result by worse_than).
// quality_text(q): "min SJ 0.123, 4 inverted[, 2 collapsed]", the words
// the guards' messages use for a state.
// Cost: constant.
#pragma once

#include <cstdio>
#include <string>

#include "hexframe/analysis/quality.h"

namespace hexframe {

inline bool worse_than(const QualityStats& a, const QualityStats& b) {
  if (a.unusable != b.unusable) return a.unusable > b.unusable;
  if (a.inverted != b.inverted) return a.inverted > b.inverted;
  if (a.min_sj != b.min_sj) return a.min_sj < b.min_sj;
  return a.mean_sj < b.mean_sj;
}

inline bool fewer_inverted_then_higher_min(int a_inverted, double a_min_sj, int b_inverted,
                                           double b_min_sj) {
  return a_inverted < b_inverted || (a_inverted == b_inverted && a_min_sj > b_min_sj);
}

inline std::string quality_text(const QualityStats& q) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "min SJ %.3f, %d inverted", q.min_sj, q.inverted);
  return buf + (q.collapsed ? ", " + std::to_string(q.collapsed) + " collapsed" : std::string());
}

}  // namespace hexframe

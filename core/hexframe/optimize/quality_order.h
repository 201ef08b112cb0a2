// quality_order: when one mesh state is worse than another, the one rule
// the pipeline's stage rollback and its final never-worse guard share.
//
// worse_than(a, b): a is worse than b when
//   - a has more collapsed hexes (edge ratio < kCollapsedEdgeRatio) than b:
//     a higher SJ bought by shrinking an edge towards zero is no gain, and
//     no number of fixed inversions excuses a new collapsed hex; or
//   - a has more inverted hexes than b (so fewer inverted always wins over
//     a higher minimum); or
//   - as many inverted, and a lower min SJ; or
//   - as many inverted, the same min SJ, and a lower mean SJ.
// Both can be "worse" than the other (fewer inverted but more collapsed):
// then neither replaces the other. Cost: constant.
#pragma once

#include "hexframe/analysis/quality.h"

namespace hexframe {

inline bool worse_than(const QualityStats& a, const QualityStats& b) {
  if (a.collapsed > b.collapsed) return true;
  if (a.inverted != b.inverted) return a.inverted > b.inverted;
  if (a.min_sj != b.min_sj) return a.min_sj < b.min_sj;
  return a.mean_sj < b.mean_sj;
}

}  // namespace hexframe

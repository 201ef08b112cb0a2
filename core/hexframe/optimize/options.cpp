#include "hexframe/optimize/options.h"

namespace hexframe {

QualitySummary summarize(const QualityStats& s) {
  QualitySummary q;
  q.min_sj = s.min_sj;
  q.mean_sj = s.mean_sj;
  q.inverted = s.inverted;
  q.below_0_2 = s.below_0_2;
  q.below_0_5 = s.below_0_5;
  q.min_edge_ratio = s.min_edge_ratio;
  q.collapsed = s.collapsed;
  q.max_condition = s.max_condition;
  q.histogram = s.histogram;
  return q;
}

const char* inverted_reason_name(InvertedReason reason) {
  switch (reason) {
    case InvertedReason::Pinned: return "pinned";
    case InvertedReason::Folded: return "folded";
    case InvertedReason::AtBound: return "at the boundary bound";
    case InvertedReason::NotReached: return "not reached";
  }
  return "not reached";
}

}  // namespace hexframe

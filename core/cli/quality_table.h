// Human-readable quality summaries for the terminal: one table with a column
// per mesh state (e.g. "input", "output"), and an SJ histogram.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "hexframe/optimize/options.h"

namespace hexframe::cli {

std::string quality_table(const std::vector<std::pair<std::string, QualitySummary>>& columns);
std::string histogram_text(const QualitySummary& q);

}  // namespace hexframe::cli

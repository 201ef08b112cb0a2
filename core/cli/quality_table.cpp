#include "quality_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hexframe::cli {

std::string quality_table(const std::vector<std::pair<std::string, QualitySummary>>& columns) {
  std::string out;
  char buf[128];
  auto row = [&](const char* label, auto cell) {
    std::snprintf(buf, sizeof buf, "  %-18s", label);
    out += buf;
    for (const auto& c : columns) {
      out += cell(c.second);
    }
    out += "\n";
  };
  std::snprintf(buf, sizeof buf, "  %-18s", "");
  out += buf;
  for (const auto& c : columns) {
    std::snprintf(buf, sizeof buf, "%12s", c.first.c_str());
    out += buf;
  }
  out += "\n";
  auto real = [&](double QualitySummary::*f) {
    return [&, f](const QualitySummary& q) {
      std::snprintf(buf, sizeof buf, "%12.4f", q.*f);
      return std::string(buf);
    };
  };
  auto count = [&](int QualitySummary::*f) {
    return [&, f](const QualitySummary& q) {
      std::snprintf(buf, sizeof buf, "%12d", q.*f);
      return std::string(buf);
    };
  };
  row("min scaled Jac.", real(&QualitySummary::min_sj));
  row("mean scaled Jac.", real(&QualitySummary::mean_sj));
  row("inverted (<= 0)", count(&QualitySummary::inverted));
  row("below 0.2", count(&QualitySummary::below_0_2));
  row("below 0.5", count(&QualitySummary::below_0_5));
  row("min edge ratio", [&](const QualitySummary& q) {
    std::snprintf(buf, sizeof buf, "%12.3g", q.min_edge_ratio);
    return std::string(buf);
  });
  row("collapsed (< 1e-3)", count(&QualitySummary::collapsed));
  row("max condition", [&](const QualitySummary& q) {
    if (!std::isfinite(q.max_condition)) return std::string("         inf");
    std::snprintf(buf, sizeof buf, "%12.4g", q.max_condition);
    return std::string(buf);
  });
  return out;
}

std::string histogram_text(const QualitySummary& q) {
  const int peak = std::max(1, *std::max_element(q.histogram.begin(), q.histogram.end()));
  std::string out;
  char buf[64];
  for (int i = 0; i < 20; ++i) {
    if (q.histogram[i] == 0) continue;
    std::snprintf(buf, sizeof buf, "  [%5.2f, %5.2f%c %8d ", -1.0 + 0.1 * i, -0.9 + 0.1 * i,
                  i == 19 ? ']' : ')', q.histogram[i]);
    out += buf;
    out += std::string(static_cast<size_t>(1 + 39.0 * q.histogram[i] / peak), '#');
    out += "\n";
  }
  return out;
}

}  // namespace hexframe::cli

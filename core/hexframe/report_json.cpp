// report_json and quality_json (declared in api.h): hand-written JSON, since
// the core takes no dependency beyond Eigen.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "hexframe/api.h"

namespace hexframe {

namespace {

std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string str(const std::string& s) { return json_string(s); }

std::string histogram(const std::array<int, 20>& h) {
  std::string out = "[";
  for (size_t i = 0; i < h.size(); ++i) out += (i ? "," : "") + std::to_string(h[i]);
  return out + "]";
}

// The edge and condition figures. JSON has no infinity: an infinite
// condition number (a frame with det <= 0) is written as Verdict's 1e30,
// and null stays what it is everywhere here, a sign of NaN.
std::string edge_fields(double min_edge_ratio, int collapsed, double max_condition) {
  return ",\"min_edge_ratio\":" + num(min_edge_ratio) + ",\"collapsed\":" +
         std::to_string(collapsed) + ",\"max_condition\":" + num(std::min(max_condition, 1e30));
}

std::string summary(const QualitySummary& q) {
  return "{\"min_sj\":" + num(q.min_sj) + ",\"avg_sj\":" + num(q.mean_sj) +
         ",\"inverted\":" + std::to_string(q.inverted) + ",\"below_0_2\":" +
         std::to_string(q.below_0_2) + ",\"below_0_5\":" + std::to_string(q.below_0_5) +
         edge_fields(q.min_edge_ratio, q.collapsed, q.max_condition) +
         ",\"histogram\":" + histogram(q.histogram) + "}";
}

}  // namespace

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string quality_json(const QualityStats& s) {
  std::string worst = "[";
  for (size_t i = 0; i < s.worst.size(); ++i)
    worst += std::string(i ? "," : "") + "{\"hex\":" + std::to_string(s.worst[i] + 1) +
             ",\"sj\":" + num(s.sj[s.worst[i]]) + "}";
  worst += "]";
  return "{\"hexes\":" + std::to_string(s.nhexes) + ",\"vertices\":" + std::to_string(s.nverts) +
         ",\"min_sj\":" + num(s.min_sj) + ",\"avg_sj\":" + num(s.mean_sj) +
         ",\"inverted\":" + std::to_string(s.inverted) + ",\"below_0_2\":" +
         std::to_string(s.below_0_2) + ",\"below_0_5\":" + std::to_string(s.below_0_5) +
         edge_fields(s.min_edge_ratio, s.collapsed, s.max_condition) +
         ",\"histogram_bin_width\":0.1,\"histogram_low\":-1,\"histogram\":" +
         histogram(s.histogram) + ",\"worst\":" + worst + "}";
}

std::string report_json(const Report& r) {
  std::ostringstream o;
  o << "{\"hexes\":" << r.nhexes << ",\"vertices\":" << r.nverts << ",\"input\":" << summary(r.input)
    << ",\"output\":" << summary(r.output) << ",\"stages\":[";
  for (size_t i = 0; i < r.stages.size(); ++i) {
    const StageReport& s = r.stages[i];
    o << (i ? "," : "") << "{\"name\":" << str(s.name) << ",\"iterations\":" << s.iterations
      << ",\"seconds\":" << num(s.seconds) << ",\"quality\":" << summary(s.quality)
      << ",\"boundary_deviation\":" << num(s.boundary_deviation) << ",\"note\":" << str(s.note)
      << ",\"solver_iterations\":[";
    for (size_t k = 0; k < s.solver_iterations.size(); ++k)
      o << (k ? "," : "") << s.solver_iterations[k];
    o << "],\"solver_seconds\":" << num(s.solver_seconds) << "}";
  }
  o << "],\"boundary_deviation\":" << num(r.boundary_deviation) << ",\"seconds\":" << num(r.seconds)
    << ",\"kept_input\":" << (r.kept_input ? "true" : "false")
    << ",\"cancelled\":" << (r.cancelled ? "true" : "false")
    << ",\"folded_hexes\":" << r.folded_hexes << ",\"remaining_inverted\":[";
  for (size_t i = 0; i < r.remaining_inverted.size(); ++i)
    o << (i ? "," : "") << "{\"hex\":" << r.remaining_inverted[i].hex + 1 << ",\"reason\":"
      << str(inverted_reason_name(r.remaining_inverted[i].reason)) << "}";
  o << "],\"message\":" << str(r.message)
    << "}";
  return o.str();
}

}  // namespace hexframe

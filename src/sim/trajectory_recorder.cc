#include "sim/trajectory_recorder.h"

#include <fmt/format.h>

namespace armtune {

std::string TrajectoryRecorder::Header(int n) {
  std::string out = "t";
  for (const char* g : {"x", "q", "dq", "tau", "e", "qd"})
    for (int i = 1; i <= n; ++i) out += fmt::format(",{}{}", g, i);
  return out;
}

void TrajectoryRecorder::OnBatch(const PointBatch& b) {
  joints_ = b.nj;
  for (int k = 0; k < b.n; ++k) {
    Row r;
    r.reserve(static_cast<size_t>(1 + 6 * b.nj));
    r.push_back(b.t[k]);
    for (const auto* g : {b.x, b.q, b.dq, b.tau, b.e, b.qd})
      for (int i = 0; i < b.nj; ++i) r.push_back(g[i][k]);
    rows_.push_back(std::move(r));
  }
}

std::string TrajectoryRecorder::ToCsv() const {
  std::string out = Header(joints_) + "\n";
  out.reserve(out.size() + rows_.size() * static_cast<size_t>(12 * (1 + 6 * joints_)));
  for (const Row& r : rows_) {
    out += fmt::format("{:.10g}", r[0]);
    for (size_t i = 1; i < r.size(); ++i) out += fmt::format(",{:.10g}", r[i]);
    out += '\n';
  }
  return out;
}

}  // namespace armtune

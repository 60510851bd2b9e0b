#include "sim/trajectory_recorder.h"

#include <fmt/format.h>

namespace armtune {

void TrajectoryRecorder::OnBatch(const PointBatch& b) {
  for (int k = 0; k < b.n; ++k)
    rows_.push_back({b.t[k], b.x[0][k], b.x[1][k], b.q[0][k], b.q[1][k], b.dq[0][k], b.dq[1][k],
                     b.tau[0][k], b.tau[1][k], b.e[0][k], b.e[1][k], b.qd[0][k], b.qd[1][k]});
}

std::string TrajectoryRecorder::ToCsv() const {
  std::string out = std::string(kHeader) + "\n";
  out.reserve(out.size() + rows_.size() * 150);
  for (const Row& r : rows_) {
    out += fmt::format("{:.10g}", r[0]);
    for (size_t i = 1; i < r.size(); ++i) out += fmt::format(",{:.10g}", r[i]);
    out += '\n';
  }
  return out;
}

}  // namespace armtune

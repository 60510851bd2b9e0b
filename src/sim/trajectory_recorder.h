// TrajectoryRecorder: a GridObserver that keeps every grid point, for the
// trajectory CSV and the figures. (Tuning never records: metrics stream.)
#pragma once

#include <array>
#include <string>
#include <vector>

#include "sim/simulator.h"

namespace armtune {

class TrajectoryRecorder final : public GridObserver {
 public:
  // One row: t, x1, x2, q1, q2, dq1, dq2, tau1, tau2, e1, e2, qd1, qd2 (SI
  // units; qd = the reference q_d, e = q_d - q).
  using Row = std::array<double, 13>;
  static constexpr const char* kHeader = "t,x1,x2,q1,q2,dq1,dq2,tau1,tau2,e1,e2,qd1,qd2";

  void OnBatch(const PointBatch& b) override;
  const std::vector<Row>& rows() const { return rows_; }
  // CSV text with kHeader and one line per grid point (%.10g).
  std::string ToCsv() const;

 private:
  std::vector<Row> rows_;
};

}  // namespace armtune

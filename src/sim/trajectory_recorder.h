// TrajectoryRecorder: a GridObserver that keeps every grid point, for the
// trajectory CSV and the figures. (Tuning never records: metrics stream.)
#pragma once

#include <string>
#include <vector>

#include "sim/simulator.h"

namespace armtune {

class TrajectoryRecorder final : public GridObserver {
 public:
  // One row: t, then N columns each of x, q, dq, tau, e, qd (SI units;
  // qd = the reference q_d, e = q_d - q). For the two-link arm:
  // t,x1,x2,q1,q2,dq1,dq2,tau1,tau2,e1,e2,qd1,qd2.
  using Row = std::vector<double>;
  // The CSV header for n joints.
  static std::string Header(int n);
  // 1-based column of `group` (0 x, 1 q, 2 dq, 3 tau, 4 e, 5 qd) for joint
  // i (0-based), as gnuplot counts them.
  static int Column(int n, int group, int i) { return 2 + group * n + i; }

  void OnBatch(const PointBatch& b) override;
  const std::vector<Row>& rows() const { return rows_; }
  int joints() const { return joints_; }
  // CSV text with Header() and one line per grid point (%.10g).
  std::string ToCsv() const;

 private:
  std::vector<Row> rows_;
  int joints_ = 2;
};

}  // namespace armtune

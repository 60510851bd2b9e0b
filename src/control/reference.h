// Reference trajectories q_d(t) (SPEC section 9); the control options that
// use them are in control/control_options.h.
//
//   step     q_d = qf from t = 0 (the paper's experiments)
//   quintic  q_d = q0 + (qf - q0)(10u^3 - 15u^4 + 6u^5), u = min(t / T_move, 1):
//            rest to rest, zero velocity and acceleration at both ends
//   sine     q_d,i = qf_i + a_i sin(2 pi f_i t); no final value, so settling
//            time and overshoot are undefined (null)
//   csv      a natural C^2 cubic spline through rows (t_k, q_k) of a file,
//            t_0 = 0, strictly increasing; the last row is held after t_n
//
// A Reference is a small immutable value (the spline's coefficients are
// shared, never copied), cheap to copy into every RunCase of a plant set.
// Evaluation is allocation-free.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/name_value.h"
#include "common/vec.h"

namespace armtune {

// kLog: a robot log's q(t) (SPEC section 16), loaded as a csv path.
enum class ReferenceKind { kStep, kQuintic, kSine, kCsv, kLog };
std::span<const EnumName<ReferenceKind>> EnumNames(ReferenceKind);
std::string_view ToString(ReferenceKind kind);

// Natural cubic spline through (t_k, y_k) for each joint: C^2, with
// zero second derivative at both ends. Built once by solving the tridiagonal
// system for the knot second derivatives (Thomas algorithm, O(n)).
class CubicSplinePath {
 public:
  // t strictly increasing, t[0] = 0, at least 2 rows (checked by the caller,
  // which can name the file line; throws std::invalid_argument otherwise).
  CubicSplinePath(std::vector<double> t, std::vector<JVec> y);
  // Value, first and second derivative at t (t >= t_last: the last row, 0, 0).
  // V is Vec2 (the built-in arm's fast path) or JVec.
  template <class V>
  void Eval(double t, V* y, V* dy, V* ddy) const;
  const std::vector<double>& knots() const { return t_; }
  const std::vector<JVec>& values() const { return y_; }
  const JVec& last() const { return y_.back(); }
  int joints() const { return static_cast<int>(y_.front().size()); }

 private:
  std::vector<double> t_;
  std::vector<JVec> y_;
  std::vector<JVec> m_;  // second derivatives at the knots
};

class Reference {
 public:
  Reference() = default;  // a step to (0, 0)
  static Reference Step(const JVec& qf);
  static Reference Quintic(const JVec& q0, const JVec& qf, double move_time);
  static Reference Sine(const JVec& center, const JVec& amplitude, const JVec& frequency_hz);
  static Reference Csv(std::shared_ptr<const CubicSplinePath> path);

  ReferenceKind kind() const { return kind_; }
  bool is_step() const { return kind_ == ReferenceKind::kStep; }
  // Whether q_d has a final value the joints settle to (all but sine).
  bool has_final_value() const { return kind_ != ReferenceKind::kSine; }
  // The final value: qf (step, quintic), the last row (csv); sine: the centre.
  const JVec& final_value() const { return final_; }
  int joints() const { return static_cast<int>(final_.size()); }

  // q_d, dq_d, ddq_d at time t >= 0; V is Vec2 (the built-in arm) or JVec.
  template <class V>
  void Eval(double t, V* qd, V* dqd, V* ddqd) const;
  // The same for n times t[0..n) into per-joint arrays (joints() of them).
  void EvalBatch(const double* t, int n, double* const qd[], double* const dqd[], double* const ddqd[]) const;

 private:
  ReferenceKind kind_ = ReferenceKind::kStep;
  JVec final_ = JVec::Zero(2);
  JVec start_ = JVec::Zero(2);      // quintic: q0
  double move_time_ = 1;  // quintic
  JVec amp_ = JVec::Zero(2), omega_ = JVec::Zero(2);  // sine: amplitude, 2 pi frequency
  std::shared_ptr<const CubicSplinePath> path_;
};

}  // namespace armtune

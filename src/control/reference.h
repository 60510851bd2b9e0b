// Reference trajectories q_d(t) and the control options that use them
// (SPEC section 9).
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
#include <span>
#include <string>
#include <vector>

#include "common/name_value.h"
#include "common/vec.h"

namespace armtune {

enum class ReferenceKind { kStep, kQuintic, kSine, kCsv };
std::span<const EnumName<ReferenceKind>> EnumNames(ReferenceKind);
std::string_view ToString(ReferenceKind kind);

// Natural cubic spline through (t_k, y_k) for each of two joints: C^2, with
// zero second derivative at both ends. Built once by solving the tridiagonal
// system for the knot second derivatives (Thomas algorithm, O(n)).
class CubicSplinePath {
 public:
  // t strictly increasing, t[0] = 0, at least 2 rows (checked by the caller,
  // which can name the file line; throws std::invalid_argument otherwise).
  CubicSplinePath(std::vector<double> t, std::vector<Vec2> y);
  // Value, first and second derivative at t (t >= t_last: the last row, 0, 0).
  void Eval(double t, Vec2* y, Vec2* dy, Vec2* ddy) const;
  const std::vector<double>& knots() const { return t_; }
  const std::vector<Vec2>& values() const { return y_; }
  const Vec2& last() const { return y_.back(); }

 private:
  std::vector<double> t_;
  std::vector<Vec2> y_;
  std::vector<Vec2> m_;  // second derivatives at the knots
};

class Reference {
 public:
  Reference() = default;  // a step to (0, 0)
  static Reference Step(const Vec2& qf);
  static Reference Quintic(const Vec2& q0, const Vec2& qf, double move_time);
  static Reference Sine(const Vec2& center, const Vec2& amplitude, const Vec2& frequency_hz);
  static Reference Csv(std::shared_ptr<const CubicSplinePath> path);

  ReferenceKind kind() const { return kind_; }
  bool is_step() const { return kind_ == ReferenceKind::kStep; }
  // Whether q_d has a final value the joints settle to (all but sine).
  bool has_final_value() const { return kind_ != ReferenceKind::kSine; }
  // The final value: qf (step, quintic), the last row (csv); sine: the centre.
  const Vec2& final_value() const { return final_; }

  // q_d, dq_d, ddq_d at time t >= 0.
  void Eval(double t, Vec2* qd, Vec2* dqd, Vec2* ddqd) const;
  // The same for n times t[0..n) into per-joint arrays.
  void EvalBatch(const double* t, int n, double* const qd[2], double* const dqd[2],
                 double* const ddqd[2]) const;

 private:
  ReferenceKind kind_ = ReferenceKind::kStep;
  Vec2 final_{0, 0};
  Vec2 start_{0, 0};      // quintic: q0
  double move_time_ = 1;  // quintic
  Vec2 amp_{0, 0}, omega_{0, 0};  // sine: amplitude, 2 pi frequency
  std::shared_ptr<const CubicSplinePath> path_;
};

// How the control law uses the reference and the nominal model ([controller]).
enum class Compensation { kNone, kGravity, kFull };
std::span<const EnumName<Compensation>> EnumNames(Compensation);
std::string_view ToString(Compensation c);

struct ControlOptions {
  bool feedforward = true;                       // f += ddq_d
  Compensation compensation = Compensation::kNone;  // tau += G^ (gravity) or C^ + G^ (full)

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("feedforward", &feedforward));
    a->Visit(Field("compensation", &compensation));
  }
  bool operator==(const ControlOptions&) const = default;
};

}  // namespace armtune

// GainCodec: the decision vector of a tuning problem <-> typed gains.
//
// Order and names (what history.csv, bounds and reports use):
//   PID:      Kp1 Kd1 Ki1 Kp2 Kd2 Ki2 ... KpN KdN KiN            (3N)
//   PID-SMC:  the same, then Ksal sigma                         (3N + 2)
//             (per_joint: ... Ksal1..KsalN sigma1..sigmaN)      (5N)
// With log scaling, the decision variable of every gain is log10(gain), so a
// search moves in factors (gains span decades); sigma is always linear.
// Default bounds are [ref/f, ref*f] for gains (f = bound_factor) and
// [0.05, 1] for sigma; [tuning.bounds] overrides them in gain units.
#pragma once

#include <string>
#include <vector>

#include "control/gains.h"
#include "tune/tuning_spec.h"

namespace armtune {

class GainCodec {
 public:
  // Throws InputError for a bound that names no variable, is empty or
  // non-positive for a log-scaled gain.
  GainCodec(const ControllerGains& reference, const TuningSpec& spec);

  int size() const { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& names() const { return names_; }
  ControllerKind kind() const { return kind_; }
  int joints() const { return n_; }
  bool log_scaled(int i) const { return log_[i]; }

  // Bounds in decision space.
  const std::vector<double>& lower() const { return lo_; }
  const std::vector<double>& upper() const { return hi_; }

  ControllerGains Decode(const double* x) const;
  std::vector<double> Encode(const ControllerGains& g) const;
  // Encode, clamped into the bounds.
  std::vector<double> EncodeClamped(const ControllerGains& g) const;
  // The gains of x in gain units, in names() order.
  std::vector<double> GainValues(const double* x) const;

 private:
  ControllerKind kind_;
  bool per_joint_;
  int n_;  // joints
  std::vector<std::string> names_;
  std::vector<bool> log_;
  std::vector<double> lo_, hi_;
};

}  // namespace armtune

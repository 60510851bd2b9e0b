// The exciting trajectory of identification (SPEC section 14): per joint a
// finite Fourier series (ident/fourier.h) that starts and ends at rest and
// stays within the joint's position, velocity and acceleration limits at
// every sample, its coefficients chosen by NLopt to minimize the condition
// number of the base regressor along it (Swevers et al. 1997).
//
// Feasible by construction: the search moves the shape of each joint's
// series (the harmonics 2..L; the first is fixed by the rest conditions
// sum_l a_l = 0 and sum_l l b_l = 0, so dq = ddq = 0 at t = 0 and, the
// duration being whole periods, at the end) and the joint's centre within
// its range; the joint's amplitude is then the largest that keeps q, dq and
// ddq within the limits at every sample of the output grid. So every
// candidate the optimizer sees is a trajectory the robot may run, and the
// optimizer needs no constraint handling.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "common/name_value.h"
#include "ident/fourier.h"

namespace armtune {
class ChainArm;
}

namespace armtune::ident {

// [excitation]
struct ExcitationSpec {
  int harmonics = 5;             // 2..20
  double base_frequency = 0.1;   // [Hz], > 0
  double duration = 0;           // [s]; 0 = one period; a whole number of periods
  double max_velocity = 1.0;     // [rad/s] per joint, also capped by the URDF's <limit velocity>
  double max_acceleration = 5.0; // [rad/s^2] per joint
  double rate_hz = 1000;         // the trajectory's sample rate [Hz]
  int max_evals = 900;           // evaluations of the search's objective, each with its gradient
  std::uint64_t seed = 1;        // the search's start and the random trajectories it is compared with

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("harmonics", &harmonics));
    a->Visit(Field("base_frequency", &base_frequency));
    a->Visit(Field("duration", &duration));
    a->Visit(Field("max_velocity", &max_velocity));
    a->Visit(Field("max_acceleration", &max_acceleration));
    a->Visit(Field("rate_hz", &rate_hz));
    a->Visit(Field("max_evals", &max_evals));
    a->Visit(Field("seed", &seed));
  }
  bool operator==(const ExcitationSpec&) const = default;
  std::string Validate() const;
  double Duration() const { return duration > 0 ? duration : 1 / base_frequency; }
};

struct Excitation {
  ExcitationSpec spec;
  FourierTrajectory trajectory;
  Eigen::VectorXd t;                 // the output grid [s]
  Eigen::MatrixXd q, dq, ddq;        // samples x joints
  Eigen::VectorXd lower, upper, max_velocity, max_acceleration;  // the limits applied, per joint
  double condition = 0;              // of the base regressor along the trajectory
  double random_condition = 0;       // the median over 10 random feasible trajectories of the same harmonics
  double start_condition = 0;        // the search's start (one of those random ones)
  int evaluations = 0;
  int base_parameters = 0;
};

// Throws InputError when the arm has a joint whose limits leave no room.
// `threads` share each gradient's coordinates; the result does not depend on it.
Excitation Excite(const ChainArm& arm, const ExcitationSpec& spec, int threads);

}  // namespace armtune::ident

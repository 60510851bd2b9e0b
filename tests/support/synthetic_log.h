// A robot's log made by armtune's own model, for identification tests: the
// arm follows a trajectory exactly (its torques from the inverse dynamics
// with the drives' friction), the torque sensor adds white Gaussian noise
// of sigma_tau per joint, the encoder rounds q to its resolution.
#pragma once

#include <cmath>
#include <cstdint>

#include "common/random.h"
#include "ident/fourier.h"
#include "ident/robot_log.h"
#include "model/chain_arm.h"

namespace armtune::testing {

struct LogNoise {
  double sigma_tau = 0;      // [N m] per joint
  double encoder_rad = 0;    // q is rounded to a multiple of this (0: exact)
  std::uint64_t seed = 1;
};

inline ident::RobotLog SyntheticLog(const ChainArm& arm, const ident::FourierTrajectory& traj, double duration_s,
                                    double rate_hz, const LogNoise& noise) {
  const int n = arm.joints();
  const long samples = static_cast<long>(std::llround(duration_s * rate_hz)) + 1;
  ident::RobotLog log;
  log.source = "synthetic";
  log.joints = arm.joint_names();
  log.t.resize(samples);
  log.q.resize(samples, n);
  log.tau.resize(samples, n);
  for (long i = 0; i < samples; ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    JVec q(n), dq(n), ddq(n), tau(n);
    traj.At(t, q.data(), dq.data(), ddq.data());
    rigid::InverseDynamics(arm.rigid(), q, &dq, &ddq, true, &tau);
    log.t[i] = t;
    for (int j = 0; j < n; ++j) {
      const double qm = noise.encoder_rad > 0 ? noise.encoder_rad * std::round(q[j] / noise.encoder_rad) : q[j];
      log.q(i, j) = qm;
      log.tau(i, j) = tau[j] + arm.drives().FrictionTorque(j, dq[j]) + noise.sigma_tau * Gaussian(noise.seed, i, j);
    }
  }
  return log;
}

// A Fourier trajectory with random coefficients of amplitude `scale` rad/s,
// at rest at t = 0 (sum_l a_jl = 0, sum_l l b_jl = 0, by the first harmonic).
inline ident::FourierTrajectory RandomFourier(int joints, int harmonics, double base_hz, double scale, std::uint64_t seed) {
  ident::FourierTrajectory f;
  f.base_hz = base_hz;
  f.a.resize(joints, harmonics);
  f.b.resize(joints, harmonics);
  f.q0 = Eigen::VectorXd::Zero(joints);
  for (int j = 0; j < joints; ++j) {
    double sa = 0, sb = 0;
    for (int l = 1; l < harmonics; ++l) {
      f.a(j, l) = scale * (2 * Uniform01(seed, j, 2 * l) - 1) / (l + 1);
      f.b(j, l) = scale * (2 * Uniform01(seed, j, 2 * l + 1) - 1) / (l + 1);
      sa += f.a(j, l), sb += (l + 1) * f.b(j, l);
    }
    f.a(j, 0) = -sa;
    f.b(j, 0) = -sb;
    f.q0[j] = 0.3 * (2 * Uniform01(seed, j, 99) - 1);
  }
  return f;
}

}  // namespace armtune::testing

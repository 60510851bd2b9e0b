// Base parameters and their weighted least-squares estimate (SPEC section 14).
//
// Not every standard parameter moves a joint torque on its own: a link's
// first body has only the inertia about its axis, and parallel axes merge
// the parameters of neighbouring links. The identifiable combinations, the
// base parameters (Gautier 1990, numerical method), come from a QR
// decomposition with column pivoting of the regressor stacked over random
// states: the first r pivoted columns are independent, the others are
// combinations of them, Y_d = Y_b K, so Y pi = Y_b beta with
//   beta = pi_b + K pi_d.
//
// The estimate (Gautier and Poignet 2001's weighted least squares) runs on
// R factors, not on the stacked regressor: per joint j the triangular
// factor R_j of [W_j | tau_j] (W_j joint j's rows of the base regressor over
// the log) is accumulated block by block, so memory does not grow with the
// log, and every quantity is a small product:
//   ||W_j beta - tau_j||^2 = ||R_j (beta; -1)||^2,
// the ordinary fit stacks the R_j, the weighted one the R_j / sigma_j. Each
// block's factor is computed by itself and the blocks are combined in their
// order, so the result does not depend on the thread count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/rigid_chain.h"

namespace armtune::ident {

struct BaseParameters {
  std::vector<int> independent;  // standard indices of the base columns, in pivot order
  std::vector<int> dependent;    // the other standard indices
  Eigen::MatrixXd k;             // r x (p - r): Y_d = Y_b K
  Eigen::MatrixXd projection;    // r x p: beta = P pi
  std::vector<std::string> expressions;  // beta_i as a sum of standard parameters, by name
  int rank() const { return static_cast<int>(independent.size()); }
};

// The base parameters of a chain (its geometry only; the inertial values do
// not matter), from the regressor at 20 N random states; `names` are the
// standard parameters' (ParameterNames).
BaseParameters FindBaseParameters(const RigidChain& chain, double friction_velocity, const std::vector<std::string>& names);

// Samples of a processed log: q, dq, ddq, tau (samples x joints).
struct SampleSet {
  Eigen::MatrixXd q, dq, ddq, tau;
  long size() const { return q.rows(); }
};

// Per joint the R factor of [W_j | tau_j] over samples [begin, end), less
// the rows where that joint moves slower than min_speed [rad/s]: there
// its Coulomb friction is anywhere between -fc and fc (the joint sticks, or
// the filtered velocity's sign is not the true one), which no model of the
// velocity alone predicts. A row of joint j holds only joint j's friction,
// so the other joints' rows of the sample are kept.
struct Normal {
  std::vector<Eigen::MatrixXd> r;  // per joint, (r + 1) x (r + 1) upper triangular
  std::vector<long> rows;          // per joint, the rows kept
  long samples = 0;
};
Normal Accumulate(const RigidChain& chain, double friction_velocity, const BaseParameters& base, const SampleSet& s,
                  long begin, long end, int threads, double min_speed = 0);

struct BaseFit {
  Eigen::VectorXd beta;         // r
  Eigen::VectorXd std_error;    // r; infinity where not identifiable from this log
  Eigen::MatrixXd covariance;   // r x r (rows and columns of unidentifiable ones zero)
  Eigen::VectorXd noise_std;    // per joint, the residual's standard deviation (the weights' sigma_j)
  Eigen::VectorXd rms;          // per joint, the fit's torque residual RMS
  std::vector<bool> identifiable;  // per base parameter: excited by this log at all
  double condition = 0;         // of the base regressor over the log (its columns as they are)
  // The weighted regressor's triangular factor (r x r, rows and columns of
  // the unidentifiable entries zero): ||W_w beta - tau_w||^2 =
  // (||R (beta - beta_hat)||^2 + its minimum) / s^2: R^T R is the inverse of
  // `covariance` on the identifiable entries, the data term of a later fit.
  Eigen::MatrixXd weighted_r;
};
// The weighted fit. Directions the log does not excite (a constant log)
// keep `prior` (the problem's own base parameters) and are flagged.
BaseFit FitBase(const Normal& n, const Eigen::VectorXd& prior);
// tau = W beta at samples [begin, end) (rows) per joint (columns).
Eigen::MatrixXd PredictTorque(const RigidChain& chain, double friction_velocity, const BaseParameters& base,
                              const SampleSet& s, long begin, long end, long stride, const Eigen::VectorXd& beta);
// Per joint the torque prediction RMS of beta on the samples behind n.
Eigen::VectorXd PredictionRms(const Normal& n, const Eigen::VectorXd& beta);

}  // namespace armtune::ident

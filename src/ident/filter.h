// Zero-phase low-pass filtering and differentiation of uniformly sampled
// signals (SPEC section 14): what identification does to a log before it
// evaluates the regressor.
//
// The filter is a Butterworth low-pass designed by the bilinear transform
// with the cutoff prewarped, as cascaded second-order sections (numerically
// safe at cutoffs far below the sample rate), run forward and then backward
// (the forward-backward "filtfilt": no phase lag, the magnitude squared).
// The ends are padded by odd reflection and each section starts in its
// steady state for the first padded value, so a constant or a ramp passes
// unchanged; the caller still trims EdgeSamples() at each end, where the
// padding's guess of the signal beyond the log shows.
//
// Closed forms the tests check: a sine of frequency f comes out scaled by
//   |H|^2 = 1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^(2 order)), phase 0,
// and the central differences of sin(w t) are (sin(w h) / h) cos(w t) and
// -(2 (1 - cos(w h)) / h^2) sin(w t).
#pragma once

#include <vector>

#include <Eigen/Core>

namespace armtune::ident {

class LowPass {
 public:
  // Order >= 1; 0 < cutoff_hz < rate_hz / 2. Throws std::invalid_argument otherwise.
  LowPass(int order, double cutoff_hz, double rate_hz);
  // Forward-backward filtering of x (any length >= 2; the padding is the
  // shorter of PadSamples() and x.size() - 1).
  Eigen::VectorXd FiltFilt(const Eigen::VectorXd& x) const;
  // The samples reflected at each end: six periods of the cutoff.
  int PadSamples() const { return pad_; }
  // The samples each end a caller trims: one period of the cutoff.
  int EdgeSamples() const { return edge_; }
  // |H(f)|^2 of the forward-backward filter, the closed form.
  double PowerGain(double f_hz) const;

 private:
  struct Section {
    double b0, b1, b2, a1, a2;  // a0 = 1
  };
  void Run(std::vector<double>& x) const;  // forward, in place, from steady state at x[0]
  std::vector<Section> sections_;
  int order_;
  double warped_;  // tan(pi fc / fs)
  double rate_;
  int pad_, edge_;
};

// Central differences of uniformly sampled x at spacing h: the first and
// the second derivative (one-sided, second order, at the two ends).
Eigen::VectorXd Derivative(const Eigen::VectorXd& x, double h);
Eigen::VectorXd SecondDerivative(const Eigen::VectorXd& x, double h);

}  // namespace armtune::ident

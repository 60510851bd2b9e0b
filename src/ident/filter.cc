#include "ident/filter.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "common/fast_math.h"

namespace armtune::ident {

namespace {
// tan and sin on armtune's own kernels: glibc picks FMA variants of its
// own by the CPU, and the coefficients must have the same bits everywhere.
double Tan(double x) {
  double s, c;
  FastSinCos(x, &s, &c);
  return s / c;
}
}  // namespace

LowPass::LowPass(int order, double cutoff_hz, double rate_hz) : order_(order), rate_(rate_hz) {
  if (order < 1 || !(rate_hz > 0) || !(cutoff_hz > 0) || !(cutoff_hz < rate_hz / 2))
    throw std::invalid_argument("LowPass: order >= 1 and 0 < cutoff < rate / 2");
  const double w = Tan(std::numbers::pi * cutoff_hz / rate_hz);
  warped_ = w;
  // The analog prototype's poles in conjugate pairs: s^2 + a w s + w^2 with
  // a = 2 sin((2k + 1) pi / (2 order)); s = (1 - 1/z) / (1 + 1/z).
  for (int k = 0; k < order / 2; ++k) {
    double sn, cs;
    FastSinCos((2 * k + 1) * std::numbers::pi / (2.0 * order), &sn, &cs);
    const double a = 2 * sn;
    const double a0 = 1 + a * w + w * w;
    sections_.push_back({w * w / a0, 2 * w * w / a0, w * w / a0, (2 * w * w - 2) / a0, (1 - a * w + w * w) / a0});
  }
  if (order % 2 == 1) {  // the real pole: w / (s + w)
    const double a0 = 1 + w;
    sections_.push_back({w / a0, w / a0, 0, (w - 1) / a0, 0});
  }
  const int period = static_cast<int>(std::ceil(rate_hz / cutoff_hz));
  edge_ = period;
  pad_ = 6 * period;
}

double LowPass::PowerGain(double f_hz) const {
  const double r = Tan(std::numbers::pi * f_hz / rate_) / warped_;
  return 1 / (1 + std::pow(r, 2 * order_));
}

void LowPass::Run(std::vector<double>& x) const {
  for (const Section& s : sections_) {
    // Transposed direct form II, started where a constant input x[0] would
    // have left it (every section passes a constant with gain 1).
    const double x0 = x.front();
    double z1 = x0 * (1 - s.b0), z2 = x0 * (s.b2 - s.a2);
    for (double& v : x) {
      const double in = v;
      const double out = s.b0 * in + z1;
      z1 = s.b1 * in - s.a1 * out + z2;
      z2 = s.b2 * in - s.a2 * out;
      v = out;
    }
  }
}

Eigen::VectorXd LowPass::FiltFilt(const Eigen::VectorXd& x) const {
  const long n = x.size();
  if (n < 2) throw std::invalid_argument("LowPass::FiltFilt: at least 2 samples");
  const long pad = std::min<long>(pad_, n - 1);
  // Odd reflection about each end: 2 x0 - x[pad..1], x, 2 xn - x[n-2..n-1-pad].
  std::vector<double> y;
  y.reserve(static_cast<size_t>(n + 2 * pad));
  for (long i = pad; i >= 1; --i) y.push_back(2 * x[0] - x[i]);
  for (long i = 0; i < n; ++i) y.push_back(x[i]);
  for (long i = n - 2; i >= n - 1 - pad; --i) y.push_back(2 * x[n - 1] - x[i]);
  Run(y);
  std::reverse(y.begin(), y.end());
  Run(y);
  std::reverse(y.begin(), y.end());
  Eigen::VectorXd out(n);
  for (long i = 0; i < n; ++i) out[i] = y[static_cast<size_t>(pad + i)];
  return out;
}

Eigen::VectorXd Derivative(const Eigen::VectorXd& x, double h) {
  const long n = x.size();
  if (n < 3) throw std::invalid_argument("Derivative: at least 3 samples");
  Eigen::VectorXd d(n);
  for (long i = 1; i + 1 < n; ++i) d[i] = (x[i + 1] - x[i - 1]) / (2 * h);
  d[0] = (-3 * x[0] + 4 * x[1] - x[2]) / (2 * h);
  d[n - 1] = (3 * x[n - 1] - 4 * x[n - 2] + x[n - 3]) / (2 * h);
  return d;
}

Eigen::VectorXd SecondDerivative(const Eigen::VectorXd& x, double h) {
  const long n = x.size();
  if (n < 4) throw std::invalid_argument("SecondDerivative: at least 4 samples");
  Eigen::VectorXd d(n);
  for (long i = 1; i + 1 < n; ++i) d[i] = (x[i + 1] - 2 * x[i] + x[i - 1]) / (h * h);
  d[0] = (2 * x[0] - 5 * x[1] + 4 * x[2] - x[3]) / (h * h);
  d[n - 1] = (2 * x[n - 1] - 5 * x[n - 2] + 4 * x[n - 3] - x[n - 4]) / (h * h);
  return d;
}

}  // namespace armtune::ident

#include "control/reference.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>


#include "common/fast_math.h"

namespace armtune {

std::span<const EnumName<ReferenceKind>> EnumNames(ReferenceKind) {
  static constexpr EnumName<ReferenceKind> kNames[] = {{ReferenceKind::kStep, "step"},
                                                       {ReferenceKind::kQuintic, "quintic"},
                                                       {ReferenceKind::kSine, "sine"},
                                                       {ReferenceKind::kCsv, "csv"},
                                                       {ReferenceKind::kLog, "log"}};
  return kNames;
}
std::string_view ToString(ReferenceKind kind) { return EnumToString(kind); }

CubicSplinePath::CubicSplinePath(std::vector<double> t, std::vector<JVec> y) : t_(std::move(t)), y_(std::move(y)) {
  const size_t n = t_.size();
  if (n < 2 || y_.size() != n) throw std::invalid_argument("a spline needs at least 2 rows of t and q");
  for (size_t k = 1; k < n; ++k)
    if (!(t_[k] > t_[k - 1])) throw std::invalid_argument("spline knots must increase strictly");
  // Natural spline: m_0 = m_{n-1} = 0 and, for the inner knots,
  //   h_{k-1} m_{k-1} + 2 (h_{k-1} + h_k) m_k + h_k m_{k+1} = 6 (d_k - d_{k-1}),
  // d_k = (y_{k+1} - y_k) / h_k. Diagonally dominant, so the Thomas algorithm
  // needs no pivoting.
  m_.assign(n, JVec::Zero(y_.front().size()));
  if (n == 2) return;
  const size_t inner = n - 2;
  std::vector<double> c(inner);
  std::vector<JVec> r(inner);
  for (size_t i = 0; i < inner; ++i) {
    const size_t k = i + 1;
    const double h0 = t_[k] - t_[k - 1], h1 = t_[k + 1] - t_[k];
    const JVec rhs = 6.0 * ((y_[k + 1] - y_[k]) / h1 - (y_[k] - y_[k - 1]) / h0);
    const double diag = 2.0 * (h0 + h1);
    if (i == 0) {
      c[i] = h1 / diag;
      r[i] = rhs / diag;
    } else {
      const double denom = diag - h0 * c[i - 1];
      c[i] = h1 / denom;
      r[i] = (rhs - h0 * r[i - 1]) / denom;
    }
  }
  m_[inner] = r[inner - 1];
  for (size_t i = inner - 1; i-- > 0;) m_[i + 1] = r[i] - c[i] * m_[i + 2];
}

template <class V>
void CubicSplinePath::Eval(double t, V* y, V* dy, V* ddy) const {
  if (t >= t_.back()) {
    *y = V(y_.back());
    dy->setZero(y_.back().size());
    ddy->setZero(y_.back().size());
    return;
  }
  // The interval [t_k, t_k+1) that holds t (t < t_0 uses the first one).
  const auto it = std::upper_bound(t_.begin(), t_.end(), t);
  const size_t k = it == t_.begin() ? 0 : static_cast<size_t>(it - t_.begin()) - 1;
  const double h = t_[k + 1] - t_[k], a = (t_[k + 1] - t) / h, b = (t - t_[k]) / h;
  const JVec &m0 = m_[k], &m1 = m_[k + 1], &y0 = y_[k], &y1 = y_[k + 1];
  *y = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * (h * h / 6.0);
  *dy = (y1 - y0) / h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * (h / 6.0);
  *ddy = a * m0 + b * m1;
}
template void CubicSplinePath::Eval(double, Vec2*, Vec2*, Vec2*) const;
template void CubicSplinePath::Eval(double, JVec*, JVec*, JVec*) const;

Reference Reference::Step(const JVec& qf) {
  Reference r;
  r.kind_ = ReferenceKind::kStep;
  r.final_ = qf;
  return r;
}

Reference Reference::Quintic(const JVec& q0, const JVec& qf, double move_time) {
  Reference r;
  r.kind_ = ReferenceKind::kQuintic;
  r.start_ = q0;
  r.final_ = qf;
  r.move_time_ = move_time;
  return r;
}

Reference Reference::Sine(const JVec& center, const JVec& amplitude, const JVec& frequency_hz) {
  Reference r;
  r.kind_ = ReferenceKind::kSine;
  r.final_ = center;
  r.amp_ = amplitude;
  r.omega_ = 2.0 * std::numbers::pi * frequency_hz;
  return r;
}

Reference Reference::Csv(std::shared_ptr<const CubicSplinePath> path) {
  Reference r;
  r.kind_ = ReferenceKind::kCsv;
  r.final_ = path->last();
  r.path_ = std::move(path);
  return r;
}

template <class V>
void Reference::Eval(double t, V* qd, V* dqd, V* ddqd) const {
  switch (kind_) {
    case ReferenceKind::kStep:
      *qd = V(final_);
      dqd->setZero(final_.size());
      ddqd->setZero(final_.size());
      return;
    case ReferenceKind::kQuintic: {
      const double T = move_time_;
      if (t >= T) {
        *qd = V(final_);
        dqd->setZero(final_.size());
        ddqd->setZero(final_.size());
        return;
      }
      const double u = t / T, u2 = u * u, u3 = u2 * u;
      const double p = u3 * (10.0 - 15.0 * u + 6.0 * u2);           // 10u^3 - 15u^4 + 6u^5
      const double dp = 30.0 * u2 * (1.0 - 2.0 * u + u2) / T;        // 30u^2 (1-u)^2 / T
      const double ddp = 60.0 * u * (1.0 - 3.0 * u + 2.0 * u2) / (T * T);  // 60u(1-u)(1-2u) / T^2
      const V d = V(final_) - V(start_);
      *qd = V(start_) + p * d;
      *dqd = dp * d;
      *ddqd = ddp * d;
      return;
    }
    case ReferenceKind::kSine:
      if constexpr (V::SizeAtCompileTime == Eigen::Dynamic) qd->resize(final_.size()), dqd->resize(final_.size()), ddqd->resize(final_.size());
      for (int i = 0; i < static_cast<int>(qd->size()); ++i) {
        const double w = omega_[i];
        double s, c;
        FastSinCos(w * t, &s, &c);
        (*qd)[i] = final_[i] + amp_[i] * s;
        (*dqd)[i] = amp_[i] * w * c;
        (*ddqd)[i] = -amp_[i] * w * w * s;
      }
      return;
    case ReferenceKind::kCsv:
    case ReferenceKind::kLog:  // (a log is made a csv path when loaded)
      path_->Eval(t, qd, dqd, ddqd);
      return;
  }
}
template void Reference::Eval(double, Vec2*, Vec2*, Vec2*) const;
template void Reference::Eval(double, JVec*, JVec*, JVec*) const;

void Reference::EvalBatch(const double* t, int n, double* const qd[], double* const dqd[],
                          double* const ddqd[]) const {
  const int nj = joints();
  if (kind_ == ReferenceKind::kStep) {
    for (int i = 0; i < nj; ++i)
      for (int k = 0; k < n; ++k) {
        qd[i][k] = final_[i];
        dqd[i][k] = 0.0;
        ddqd[i][k] = 0.0;
      }
    return;
  }
  for (int k = 0; k < n; ++k) {
    JVec a = JVec::Zero(nj), b = JVec::Zero(nj), c = JVec::Zero(nj);
    Eval(t[k], &a, &b, &c);
    for (int i = 0; i < nj; ++i) {
      qd[i][k] = a[i];
      dqd[i][k] = b[i];
      ddqd[i][k] = c[i];
    }
  }
}

}  // namespace armtune

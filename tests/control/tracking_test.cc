// Reference trajectories and tracking (SPEC section 9), each against something
// independent of the code under test: finite differences and boundary
// conditions of the quintic, interpolation and C^2 continuity of the spline,
// the closed-form error of computed-torque PID (a matrix exponential), the
// zero-order hold of the reference in sampled mode, the settling time of a
// perfectly tracked quintic (root of its polynomial), and bad input.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "common/error.h"
#include "control/factory.h"
#include "control/reference.h"
#include "problem/problem_file.h"
#include "sim/run_case.h"
#include "sim/simulator.h"
#include "sim/trajectory_recorder.h"

namespace armtune {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

ProblemSpec Load(const std::string& name) {
  return LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/" + name + ".toml");
}

// Central differences of the reference's value and rate at t.
void ExpectDerivativesMatchFiniteDifferences(const Reference& r, double t, double tol) {
  const double h = 1e-5;
  Vec2 qp, dqp, ddqp, qm, dqm, ddqm, q, dq, ddq;
  r.Eval(t + h, &qp, &dqp, &ddqp);
  r.Eval(t - h, &qm, &dqm, &ddqm);
  r.Eval(t, &q, &dq, &ddq);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR((qp[i] - qm[i]) / (2 * h), dq[i], tol * (1 + std::abs(dq[i]))) << "dq_d at t = " << t;
    EXPECT_NEAR((dqp[i] - dqm[i]) / (2 * h), ddq[i], tol * (1 + std::abs(ddq[i]))) << "ddq_d at t = " << t;
  }
}

TEST(Reference, QuinticMatchesFiniteDifferencesAndItsBoundaryConditions) {
  const Vec2 q0(kPi, kPi / 2), qf(kPi / 2, kPi);
  const double T = 2.0;
  const Reference r = Reference::Quintic(q0, qf, T);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.01, T - 0.01);
  for (int k = 0; k < 50; ++k) ExpectDerivativesMatchFiniteDifferences(r, u(rng), 1e-7);
  Vec2 q, dq, ddq;
  r.Eval(0.0, &q, &dq, &ddq);
  EXPECT_EQ(q, q0);
  EXPECT_EQ(dq, Vec2::Zero());
  EXPECT_EQ(ddq, Vec2::Zero());
  // Just before the end the profile has reached qf with zero rate and acceleration.
  r.Eval(T * (1 - 1e-9), &q, &dq, &ddq);
  EXPECT_LT((q - qf).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(dq.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(ddq.cwiseAbs().maxCoeff(), 1e-6);
  for (double t : {T, T + 0.5, 100.0}) {
    r.Eval(t, &q, &dq, &ddq);
    EXPECT_EQ(q, qf) << t;
    EXPECT_EQ(dq, Vec2::Zero()) << t;
  }
  // Half way: the midpoint, at the peak rate 15/8 (qf - q0) / T.
  r.Eval(T / 2, &q, &dq, &ddq);
  EXPECT_NEAR(q[0], (q0[0] + qf[0]) / 2, 1e-14);
  EXPECT_NEAR(dq[1], 15.0 / 8.0 * (qf[1] - q0[1]) / T, 1e-13);
  EXPECT_NEAR(ddq[0], 0.0, 1e-13);
}

TEST(Reference, SineMatchesFiniteDifferences) {
  const Reference r = Reference::Sine(Vec2(1.0, -0.5), Vec2(0.3, 0.2), Vec2(0.5, 2.0));
  for (double t : {0.0 + 1e-3, 0.37, 1.9, 7.25}) ExpectDerivativesMatchFiniteDifferences(r, t, 1e-7);
  Vec2 q, dq, ddq;
  r.Eval(0.0, &q, &dq, &ddq);
  EXPECT_EQ(q, Vec2(1.0, -0.5));
  EXPECT_NEAR(dq[1], 0.2 * 2 * kPi * 2.0, 1e-14);
}

std::shared_ptr<const CubicSplinePath> RandomSpline(int rows, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> dt(0.05, 1.5), y(-2, 2);
  std::vector<double> t{0.0};
  std::vector<JVec> v{JVec(Vec2(y(rng), y(rng)))};
  for (int k = 1; k < rows; ++k) {
    t.push_back(t.back() + dt(rng));
    v.emplace_back(Vec2(y(rng), y(rng)));
  }
  return std::make_shared<const CubicSplinePath>(t, v);
}

TEST(Reference, SplinePassesThroughEveryRowAndIsC2AtEveryKnot) {
  for (int rows : {2, 3, 4, 17}) {
    const auto path = RandomSpline(rows, 100 + rows);
    const std::vector<double>& t = path->knots();
    for (size_t k = 0; k < t.size(); ++k) {
      Vec2 y, dy, ddy;
      path->Eval(t[k], &y, &dy, &ddy);
      EXPECT_LT((y - path->values()[k]).cwiseAbs().maxCoeff(), 1e-12) << "row " << k;
      if (k == 0 || k + 1 == t.size()) continue;
      // Left and right limits of value, slope and curvature agree: the gap
      // across the knot shrinks in proportion to the distance from it (a
      // jump would stay), measured at two distances a factor 1000 apart.
      auto gaps = [&](double eps) {
        Vec2 yl, dyl, ddyl, yr, dyr, ddyr;
        path->Eval(t[k] - eps, &yl, &dyl, &ddyl);
        path->Eval(t[k] + eps, &yr, &dyr, &ddyr);
        return Eigen::Vector3d((yr - yl).cwiseAbs().maxCoeff(), (dyr - dyl).cwiseAbs().maxCoeff(),
                               (ddyr - ddyl).cwiseAbs().maxCoeff());
      };
      const Eigen::Vector3d far = gaps(1e-4), near = gaps(1e-7);
      for (int d = 0; d < 3; ++d) EXPECT_LE(near[d], 2e-3 * far[d] + 1e-9) << "C" << d << " at knot " << k;
      // (The third derivative does jump: C2 is the most a cubic spline has.)
    }
    // Natural ends: zero curvature at the first and last knot.
    Vec2 y, dy, ddy;
    path->Eval(0.0, &y, &dy, &ddy);
    EXPECT_LT(ddy.cwiseAbs().maxCoeff(), 1e-12);
    path->Eval(t.back() * (1 - 1e-12), &y, &dy, &ddy);
    EXPECT_LT(ddy.cwiseAbs().maxCoeff(), 1e-6);
    // Inside the intervals the derivatives are those of the value.
    for (size_t k = 0; k + 1 < t.size(); ++k) {
      const double mid = 0.5 * (t[k] + t[k + 1]);
      ExpectDerivativesMatchFiniteDifferences(Reference::Csv(path), mid, 1e-6);
    }
    // After the last row: held, at rest.
    path->Eval(t.back() + 3.0, &y, &dy, &ddy);
    EXPECT_EQ(y, path->values().back());
    EXPECT_EQ(dy, Vec2::Zero());
  }
}

TEST(Reference, SplineReproducesAStraightLineExactly) {
  // A natural spline through collinear points is that line (zero curvature everywhere).
  std::vector<double> t{0.0, 0.3, 1.1, 1.2, 2.5};
  std::vector<JVec> v;
  for (double x : t) v.emplace_back(Vec2(0.5 - 2.0 * x, 1.0 + 0.25 * x));
  const CubicSplinePath path(t, v);
  for (double x : {0.1, 0.7, 1.15, 2.0, 2.49}) {
    Vec2 y, dy, ddy;
    path.Eval(x, &y, &dy, &ddy);
    EXPECT_NEAR(y[0], 0.5 - 2.0 * x, 1e-13);
    EXPECT_NEAR(dy[1], 0.25, 1e-13);
    EXPECT_NEAR(ddy[0], 0.0, 1e-12);
  }
}

// Computed-torque PID with an exact model: tau = B (f + ddq_d) + C + G gives
// ddq = f + ddq_d, so each joint's error integral obeys the linear ODE
//   x''' + Kd x'' + Kp x' + Ki x = 0,  x(0) = 0, x'(0) = e(0), x''(0) = de(0),
// whose solution is the matrix exponential of its companion matrix.
Vec2 ClosedFormError(const PidGains& g, const Vec2& e0, const Vec2& de0, double t) {
  Vec2 e;
  for (int i = 0; i < 2; ++i) {
    Eigen::Matrix3d a;
    a << 0, 1, 0, 0, 0, 1, -g.ki[i], -g.kp[i], -g.kd[i];
    const Eigen::Vector3d z0(0.0, e0[i], de0[i]);
    const Eigen::Matrix3d m = (a * t).exp();
    e[i] = (m * z0)[1];
  }
  return e;
}

TEST(Tracking, FullCompensationPidErrorMatchesTheLinearClosedForm) {
  const ProblemSpec spec = Load("set2-waypoints");
  const PidGains g = std::get<PidGains>(spec.PaperGains(ControllerKind::kPid));
  const Vec2 q0(kPi, kPi / 2), qf(kPi / 2, kPi);
  struct Case {
    const char* name;
    Reference ref;
  };
  const Case cases[] = {
      {"quintic", Reference::Quintic(q0, qf, 2.0)},
      {"sine", Reference::Sine(qf, Vec2(0.5, 0.3), Vec2(0.5, 0.25))},
      {"csv", spec.Case().reference},
  };
  for (const Case& k : cases) {
    RunCase c = spec.Case();
    c.reference = k.ref;
    c.control.feedforward = true;
    c.control.compensation = Compensation::kFull;
    c.q0 = q0 + Vec2(0.05, -0.03);  // start off the path, so that the error is not zero
    c.sim.mode = SimMode::kContinuous;  // the closed form is continuous-time (the shipped file is sampled)
    c.sim.rtol = 1e-12;
    c.sim.atol = 1e-12;
    c.sim.duration_s = 6.0;
    TrajectoryRecorder traj;
    const SimResult r = SimulateCase(c, g, &traj);
    ASSERT_TRUE(r.status.ok()) << k.name << ": " << r.status.reason;
    Vec2 qd0, dqd0, ddqd0;
    k.ref.Eval(0.0, &qd0, &dqd0, &ddqd0);
    const Vec2 e0 = qd0 - c.q0, de0 = dqd0;  // the arm starts at rest
    double worst = 0;
    for (const auto& row : traj.rows()) {
      const Vec2 want = ClosedFormError(g, e0, de0, row[0]);
      worst = std::max({worst, std::abs(row[9] - want[0]), std::abs(row[10] - want[1])});
    }
    EXPECT_LT(worst, 1e-7) << k.name;
    EXPECT_GT(std::abs(traj.rows()[200][9]), 1e-3) << k.name << ": the error is not trivially zero";
    // Without the model terms the same gains do not follow the linear law.
    c.control.compensation = Compensation::kNone;
    TrajectoryRecorder plain;
    ASSERT_TRUE(SimulateCase(c, g, &plain).status.ok());
    double off = 0;
    for (const auto& row : plain.rows()) off = std::max(off, std::abs(row[9] - ClosedFormError(g, e0, de0, row[0])[0]));
    EXPECT_GT(off, 1e-3) << k.name;
  }
}

TEST(Tracking, SampledModeReadsTheReferenceAtEachSampleAndHoldsIt) {
  ProblemSpec spec = Load("set2-quintic");
  RunCase c = spec.Case();
  c.sim.mode = SimMode::kSampled;
  c.sim.sample_time_s = 0.004;  // four grid points per sample
  c.sim.duration_s = 3.0;
  c.control.compensation = Compensation::kGravity;
  const ControllerGains gains = spec.PaperGains(ControllerKind::kPidSmc);
  TrajectoryRecorder traj;
  ASSERT_TRUE(SimulateCase(c, gains, &traj).status.ok());
  const auto ctrl = MakeController(c.nominal, c.reference, c.control, c.limits, gains);
  const auto& rows = traj.rows();
  int checked = 0;
  for (size_t k = 0; k + 4 < rows.size(); k += 4) {
    // Sample instant t_k = grid point k: tau from q_d(t_k) and the state there.
    const auto& s = rows[k];
    const Vec2 q(s[3], s[4]), dq(s[5], s[6]), x(s[1], s[2]);
    Vec2 e;
    const Vec2 tau = ctrl->Torque(s[0], q, dq, x, &e);
    EXPECT_NEAR(tau[0], s[7], 1e-9 * (1 + std::abs(tau[0]))) << "t = " << s[0];
    EXPECT_NEAR(tau[1], s[8], 1e-9 * (1 + std::abs(tau[1]))) << "t = " << s[0];
    // Held on [t_k, t_k+1): the same torque and integral at the next three grid points ...
    for (size_t j = 1; j < 4; ++j) {
      EXPECT_EQ(rows[k + j][7], s[7]);
      EXPECT_EQ(rows[k + j][1], s[1]);
    }
    // ... and the integral steps by Ts (q_d(t_k) - q_k).
    Vec2 qd, dqd, ddqd;
    c.reference.Eval(s[0], &qd, &dqd, &ddqd);
    EXPECT_NEAR(rows[k + 4][1] - s[1], c.sim.sample_time_s * (qd[0] - q[0]), 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 700);
  // Inside a sample the metric error is q_d(t) - q(t) at the grid time, not the held one.
  const auto& mid = rows[502];
  Vec2 qd, dqd, ddqd;
  c.reference.Eval(mid[0], &qd, &dqd, &ddqd);
  EXPECT_NEAR(mid[9], qd[0] - mid[3], 1e-12);
  EXPECT_NEAR(mid[11], qd[0], 1e-15);
}

TEST(Tracking, APerfectlyTrackedQuinticSettlesWhenItsProfileEntersTheBand) {
  // With an exact model and computed torque started on the path, q = q_d, so
  // the settling time is when 10u^3 - 15u^4 + 6u^5 reaches 0.98 (found here
  // by bisection), rounded up to the grid; overshoot is zero.
  const ProblemSpec spec = Load("set2-quintic");
  RunCase c = spec.Case();
  c.control.compensation = Compensation::kFull;
  c.sim.mode = SimMode::kContinuous;
  c.sim.rtol = 1e-12;
  c.sim.atol = 1e-12;
  const SimResult r = SimulateCase(c, spec.PaperGains(ControllerKind::kPid));
  ASSERT_TRUE(r.status.ok());
  double lo = 0, hi = 1;
  for (int k = 0; k < 100; ++k) {
    const double u = 0.5 * (lo + hi);
    (u * u * u * (10 - 15 * u + 6 * u * u) < 0.98 ? lo : hi) = u;
  }
  const double move = *spec.task.move_time_s, h = spec.sim.metric_step_s;
  ASSERT_TRUE(r.metrics.settling_time.has_value());
  EXPECT_NEAR(*r.metrics.settling_time, std::ceil(hi * move / h) * h, 1.01 * h);
  EXPECT_LT(r.metrics.overshoot_pct, 1e-6);
  EXPECT_LT(r.metrics.max_error, 1e-7);
  EXPECT_NEAR(r.metrics.rms_error, std::sqrt(r.metrics.ise / spec.task.duration_s), 1e-15);
}

TEST(Tracking, ASineHasNoSettlingTimeOrOvershoot) {
  const ProblemSpec spec = Load("set2-sine");
  const SimResult r = SimulateCase(spec.Case(), spec.PaperGains(ControllerKind::kPid));
  ASSERT_TRUE(r.status.ok());
  EXPECT_FALSE(r.metrics.has_final_value);
  EXPECT_FALSE(r.metrics.settling_time.has_value());
  EXPECT_FALSE(r.metrics.settling_time_per_joint[0].has_value());
  EXPECT_GT(r.metrics.max_error, 0.01);
  EXPECT_TRUE(std::isinf(MetricValue(r.metrics, MetricKey::kOvershoot)));
  // The default limits leave overshoot out for a sine.
  for (const MetricLimit& l : spec.tuning.constraints) EXPECT_FALSE(NeedsFinalValue(l.metric));
}

TEST(Tracking, StepWithFeedforwardAndNoCompensationIsThePaperLaw) {
  // A step has dq_d = ddq_d = 0: the generalized law is the paper's exactly.
  const ProblemSpec spec = Load("set2");
  for (ControllerKind kind : AllControllerKinds()) {
    RunCase a = spec.Case(), b = spec.Case();
    b.control.feedforward = false;
    const SimResult ra = SimulateCase(a, spec.PaperGains(kind)), rb = SimulateCase(b, spec.PaperGains(kind));
    EXPECT_EQ(ra.metrics.ise, rb.metrics.ise);
    EXPECT_EQ(ra.rhs_evals, rb.rhs_evals);
  }
}

// Bad input: each message names the key (and the CSV line) and what was expected.
class TrackingInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("armtune-tracking-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  std::string ErrorOf(const std::string& task_lines, const std::string& extra = "") {
    const std::string text = "name = \"t\"\n[robot]\nm = [5, 5]\nl = [0.34, 0.34]\n[task]\nq0 = [0, 0]\nduration = 3\n" +
                             task_lines + "\n[gains.pid]\nkp = [30, 32]\nkd = [12, 22]\nki = [20, 30]\n" + extra;
    try {
      LoadProblemFile(Write("p.toml", text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
  fs::path dir_;
};

TEST_F(TrackingInput, EveryBadReferenceIsNamed) {
  EXPECT_NE(ErrorOf("qf = [1, 1]\nreference = \"quintic\"").find("move_time is required with reference = \"quintic\""), std::string::npos)
      << ErrorOf("qf = [1, 1]\nreference = \"quintic\"");
  EXPECT_NE(ErrorOf("qf = [1, 1]\nmove_time = 2").find("move_time is read only with reference = \"quintic\""), std::string::npos);
  EXPECT_NE(ErrorOf("qf = [1, 1]\nreference = \"sine\"\nfrequency = [1, 1]").find("amplitude is required"), std::string::npos);
  EXPECT_NE(ErrorOf("qf = [1, 1]\nreference = \"sine\"\namplitude = [1, 1]\nfrequency = [0, 1]").find("frequency[1] = 0"), std::string::npos);
  EXPECT_NE(ErrorOf("qf = [1, 1]\nreference = \"spline\"").find("reference"), std::string::npos);
  EXPECT_NE(ErrorOf("reference = \"csv\"").find("file is required"), std::string::npos);
  // A limit on settling time with a sine.
  const std::string sine = "qf = [1, 1]\nreference = \"sine\"\namplitude = [0.1, 0.1]\nfrequency = [1, 1]";
  const std::string e = ErrorOf(sine, "[tuning]\nconstraints = { settling_time = 5.0 }\n");
  EXPECT_NE(e.find("tuning.constraints.settling_time"), std::string::npos) << e;
  EXPECT_NE(e.find("sine"), std::string::npos) << e;
  EXPECT_NE(ErrorOf(sine, "[tuning]\ncost = { overshoot_pct = 1.0 }\n").find("tuning.cost.overshoot_pct"), std::string::npos);
  EXPECT_EQ(ErrorOf(sine), "(no error)");
}

TEST_F(TrackingInput, EveryBadCsvIsNamedWithItsLine) {
  const std::string task = "reference = \"csv\"\nfile = \"path.csv\"";
  auto with_csv = [&](const std::string& csv) {
    Write("path.csv", csv);
    return ErrorOf(task);
  };
  fs::remove(dir_ / "path.csv");
  EXPECT_NE(ErrorOf(task).find("file = \"path.csv\": no such file"), std::string::npos) << ErrorOf(task);
  fs::create_directories(dir_ / "adir");
  EXPECT_NE(ErrorOf("reference = \"csv\"\nfile = \"adir\"").find("not a regular file"), std::string::npos);
  EXPECT_NE(with_csv("t,q1,q2\n0,0,0\n1,abc,2\n").find("line 3: not a row of 3 finite numbers"), std::string::npos)
      << with_csv("t,q1,q2\n0,0,0\n1,abc,2\n");
  EXPECT_NE(with_csv("0,0,0\n1,1,1\n1,2,2\n").find("line 3: t = 1 is not greater"), std::string::npos);
  EXPECT_NE(with_csv("0.5,0,0\n1,1,1\n").find("line 1: the first row has t = 0.5; it must start at t = 0"), std::string::npos);
  EXPECT_NE(with_csv("# c\n0,0,0\n1,1\n").find("line 3: 2 columns; expected 3"), std::string::npos) << with_csv("# c\n0,0,0\n1,1\n");
  EXPECT_NE(with_csv("0,0,0\n").find("1 data rows"), std::string::npos);
  EXPECT_NE(with_csv("0,0,0\n1,nan,1\n").find("line 2"), std::string::npos);
  // qf, when given, must be the last row.
  Write("path.csv", "0,0,0\n1,1,1\n");
  EXPECT_NE(ErrorOf(task + "\nqf = [2, 2]").find("qf of a csv reference is its last row"), std::string::npos);
  EXPECT_EQ(ErrorOf(task + "\nqf = [1, 1]"), "(no error)");
  const ProblemSpec ok = LoadProblemFile(dir_ / "p.toml");
  EXPECT_EQ(ok.task.qf, Vec2(1, 1));
  // The identity covers the CSV's bytes.
  const std::string before = ok.IdentityHash();
  Write("path.csv", "0,0,0\n1,1,1\n# changed\n");
  EXPECT_NE(LoadProblemFile(dir_ / "p.toml").IdentityHash(), before);
}

}  // namespace
}  // namespace armtune

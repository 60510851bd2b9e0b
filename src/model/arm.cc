#include "model/arm.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "common/error.h"
#include "common/fast_math.h"
#include "common/random.h"
#include "model/chain_arm.h"
#include "model/log_cholesky.h"

namespace armtune {
namespace {

// SPEC section 8: the built-in arm's masses and lengths, the payload on link 2.
ArmParams DrawPlant(const ArmParams& nominal, const UncertaintySpec& u, double payload_max, std::uint64_t seed, long k,
                    PlantStream stream) {
  const auto salt = static_cast<std::uint64_t>(stream);
  auto sym = [&](int channel) { return 2.0 * Uniform01(seed, k, channel, salt) - 1.0; };
  ArmParams p = nominal;
  for (int i = 0; i < 2; ++i) {
    p.m[i] *= 1.0 + u.mass_tolerance * sym(i);
    p.l[i] *= 1.0 + u.length_tolerance * sym(2 + i);
  }
  p.m[1] += payload_max * Uniform01(seed, k, 4, salt);
  return p;
}

// A URDF arm: each moving body's mass and inertia, the payload at the tip.
std::shared_ptr<const ChainArm> DrawPlant(const ChainArm& nominal, const UncertaintySpec& u, double payload_max,
                                          std::uint64_t seed, long k, PlantStream stream) {
  const auto salt = static_cast<std::uint64_t>(stream);
  const int n = nominal.joints();
  std::vector<double> scale(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) scale[static_cast<size_t>(i)] = 1.0 + u.mass_tolerance * (2.0 * Uniform01(seed, k, i, salt) - 1.0);
  const double payload = payload_max * Uniform01(seed, k, 2 * kMaxJoints, salt);
  return std::make_shared<const ChainArm>(nominal.Perturbed(scale, payload));
}

// SPEC section 14: an identified arm's log-Cholesky coordinates and drive
// terms drawn from N(theta^, k^2 Sigma). Fixed-order loops and the
// portable exponential: the same plant on every CPU.
std::shared_ptr<const ChainArm> DrawIdentified(const ChainArm& nominal, const UncertaintySpec& u, std::uint64_t seed,
                                               long k, PlantStream stream) {
  const int n = nominal.joints();
  const Eigen::VectorXd theta = IdentifiedCoordinates(*u.draws, u.confidence_k(), seed, stream, k);
  std::vector<double> inertial(static_cast<size_t>(kLogCholeskyParams * n));
  for (int b = 0; b < n; ++b)
    LinkFromLogCholeskyT(theta.data() + kLogCholeskyParams * b, inertial.data() + kLogCholeskyParams * b,
                         [](double x) { return FastExp(x); });
  JointDrives drives = nominal.drives();
  drives.armature = drives.damping = drives.friction = JVec::Zero(n);
  const int t0 = kLogCholeskyParams * n;
  for (int j = 0; j < n; ++j) {
    drives.armature[j] = std::max(0.0, theta[t0 + j]);
    drives.damping[j] = std::max(0.0, theta[t0 + n + j]);
    drives.friction[j] = std::max(0.0, theta[t0 + 2 * n + j]);
  }
  return std::make_shared<const ChainArm>(nominal.WithDrives(drives).WithBodies(inertial));
}

}  // namespace

Arm::Arm(std::shared_ptr<const ChainArm> chain, std::string source) : v_(std::move(chain)), source_(std::move(source)) {}

const ChainArm* Arm::chain() const {
  const auto* p = std::get_if<std::shared_ptr<const ChainArm>>(&v_);
  return p ? p->get() : nullptr;
}

bool Arm::SameObject(const Arm& other) const {
  const ChainArm* c = chain();
  return c != nullptr && c == other.chain();
}

int Arm::joints() const { return chain() ? chain()->joints() : 2; }

std::vector<std::string> Arm::joint_names() const {
  if (const ChainArm* c = chain()) return c->joint_names();
  return {"joint1", "joint2"};
}

std::string Arm::dynamics_name() const {
  if (const TwoLinkArm* t = two_link()) return std::string(ToString(t->params().model));
  return "urdf";
}

std::string Arm::Describe() const {
  if (chain()) return fmt::format("URDF arm `{}` ({} joints: {})", source_, joints(), fmt::join(joint_names(), ", "));
  return fmt::format("model `{}`", dynamics_name());
}

std::string Arm::Label() const {
  if (chain()) return fmt::format("URDF {} ({} joints)", source_, joints());
  return fmt::format("model {}", dynamics_name());
}

const std::string* Arm::urdf_file() const { return chain() ? &source_ : nullptr; }

nlohmann::json Arm::IdentityKeys(ReportKeys style) const {
  const ChainArm* c = chain();
  if (!c) return nlohmann::json::object();
  switch (style) {
    case ReportKeys::kFile: return {{"urdf", source_}};
    case ReportKeys::kFileAndJoints: return {{"urdf", source_}, {"joints", joints()}};
    case ReportKeys::kChain:
      return {{"urdf", {{"file", source_}, {"base", c->base_link()}, {"tip", c->tip_link()}, {"joints", joints()},
                        {"joint_names", joint_names()}}}};
  }
  return nlohmann::json::object();
}

std::string Arm::reference_label() const { return chain() ? "reference" : "paper"; }

Arm Arm::WithDynamicsModel(DynamicsModel model, const std::string& who) const {
  const TwoLinkArm* t = two_link();
  if (!t)
    throw InputError(fmt::format("{}: the dynamics model (lagrange, or eq. 16 as printed) is a choice of the built-in "
                                 "two-link arm's equations; this arm is read from URDF ({})", who, source_));
  ArmParams p = t->params();
  p.model = model;
  return Arm(p);
}

Arm Arm::WithKdlSolvers() const {
  const ChainArm* c = chain();
  if (!c) return *this;
  return Arm(std::make_shared<const ChainArm>(c->WithKdlSolvers()), source_);
}

double Arm::PayloadMax(const UncertaintySpec& u) const {
  if (u.draws && chain()) return 0;  // an identified arm's draws carry no payload
  if (u.payload_max_kg) return *u.payload_max_kg;
  if (const ChainArm* c = chain()) return 0.2 * c->body_mass(c->joints() - 1);
  return 0.2 * two_link()->params().m[1];
}

double Arm::LengthTolerance(const UncertaintySpec& u) const { return chain() ? 0.0 : u.length_tolerance; }

std::string Arm::DescribeDrawFriction(const UncertaintySpec& u) const {
  if (!drives().has_friction() || u.friction_tol() == 0) return {};
  return fmt::format(", joint damping and friction x U(1 ± {:g})", u.friction_tol());
}

std::string Arm::DescribeIdentified(const UncertaintySpec& u) const {
  return fmt::format("physically consistent arms drawn from the identification `{}`: its {} log-Cholesky and drive "
                     "coordinates ~ N(fit, ({:g} sigma)^2)",
                     u.identified.value_or(""), u.draws->theta.size(), u.confidence_k());
}

std::string Arm::DescribeDraw(const UncertaintySpec& u) const {
  if (u.draws && chain()) return DescribeIdentified(u);
  const double tm = u.mass_tolerance;
  if (chain())
    return fmt::format("each moving body's mass and inertia x U(1-{0:g}, 1+{0:g}), payload U(0, {1:g}) kg at the tip{2}",
                       tm, PayloadMax(u), DescribeDrawFriction(u));
  return fmt::format("plant masses and lengths x U(1-{0:g}, 1+{0:g}) / U(1-{1:g}, 1+{1:g}), payload U(0, {2:g}) kg "
                     "on link 2{3}",
                     tm, u.length_tolerance, PayloadMax(u), DescribeDrawFriction(u));
}

std::string Arm::DrawBounds(const UncertaintySpec& u) const {
  if (u.draws && chain()) return DescribeIdentified(u);
  if (chain())
    return fmt::format("each moving body's mass and inertia x U(1 ± {:g}), payload up to {:g} kg at the tip{}; "
                       "geometry exact", u.mass_tolerance, PayloadMax(u), DescribeDrawFriction(u));
  return fmt::format("masses and lengths x U(1 ± {:g}/{:g}), payload up to {:g} kg{}", u.mass_tolerance, u.length_tolerance,
                     PayloadMax(u), DescribeDrawFriction(u));
}

Arm Arm::Perturbed(const UncertaintySpec& u, std::uint64_t seed, PlantStream stream, long k) const {
  if (u.draws && chain()) return Arm(DrawIdentified(*chain(), u, seed, k, stream), source_);
  Arm out = chain() ? Arm(DrawPlant(*chain(), u, PayloadMax(u), seed, k, stream), source_)
                    : Arm(DrawPlant(two_link()->params(), u, PayloadMax(u), seed, k, stream));
  // The drives' damping and friction (SPEC section 11), on channels of
  // their own: an arm without friction draws exactly what it drew before.
  const JointDrives& d = drives();
  if (!d.has_friction() || u.friction_tol() == 0) return out;
  const auto salt = static_cast<std::uint64_t>(stream);
  JointDrives drawn = d;
  for (int i = 0; i < drawn.damping.size(); ++i)
    drawn.damping[i] *= 1.0 + u.friction_tol() * (2.0 * Uniform01(seed, k, 3 * kMaxJoints + i, salt) - 1.0);
  for (int i = 0; i < drawn.friction.size(); ++i)
    drawn.friction[i] *= 1.0 + u.friction_tol() * (2.0 * Uniform01(seed, k, 4 * kMaxJoints + i, salt) - 1.0);
  return out.WithDrives(drawn);
}

const JointDrives& Arm::drives() const {
  if (const ChainArm* c = chain()) return c->drives();
  return two_link()->drives();
}

Arm Arm::WithDrives(const JointDrives& d) const {
  if (d.Same(drives())) return *this;  // the same object (a shared chain stays shared)
  if (const ChainArm* c = chain()) return Arm(std::make_shared<const ChainArm>(c->WithDrives(d)), source_);
  ArmParams p = two_link()->params();
  auto set = [](const JVec& v, std::optional<JVec>* key) {
    if (v.size() > 0) *key = v;
    else key->reset();
  };
  set(d.armature, &p.armature);
  set(d.damping, &p.damping);
  set(d.friction, &p.friction);
  p.friction_velocity = d.friction_velocity;
  return Arm(p);
}

}  // namespace armtune

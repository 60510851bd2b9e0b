#include "model/chain_arm.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>
#include <set>
#include <sstream>

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "common/input_file.h"
#include "common/error.h"
#include "io/json_file.h"

namespace armtune {

struct ChainArm::Kdl {
  KDL::Chain chain;
  KDL::Frame tip_in_last;  // the tip link's frame in the last segment's
};

// One run's KDL objects: its own copy of the chain (see chain_arm.h), the
// solvers on it, and their argument arrays.
struct ChainDynamics::Workspace {
  explicit Workspace(const ChainArm::Kdl& k, double g)
      : chain(k.chain),
        dyn(chain, KDL::Vector(0, 0, -g)),
        rne(chain, KDL::Vector(0, 0, -g)),
        rne_free(chain, KDL::Vector::Zero()),
        q(chain.getNrOfJoints()),
        dq(chain.getNrOfJoints()),
        ddq(chain.getNrOfJoints()),
        out(chain.getNrOfJoints()),
        zero(chain.getNrOfJoints()),
        h(chain.getNrOfJoints()),
        f_ext(chain.getNrOfSegments(), KDL::Wrench::Zero()) {}
  KDL::Chain chain;
  KDL::ChainDynParam dyn;
  KDL::ChainIdSolver_RNE rne;       // with gravity: C + G
  KDL::ChainIdSolver_RNE rne_free;  // without gravity: B v and C
  KDL::JntArray q, dq, ddq, out, zero;
  KDL::JntSpaceInertiaMatrix h;
  KDL::Wrenches f_ext;
};

namespace {
// KDL's solvers return a negative code only when misused (arrays of the
// wrong size): a defect here, never the user's input.
void CheckKdl(int rc, const char* what) {
  if (rc < 0) throw std::logic_error(fmt::format("KDL {} failed with error {}", what, rc));
}
}  // namespace
namespace {

// urdfdom reports parse errors through console_bridge; collect them for the
// InputError instead of letting them reach stderr.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && text_.size() < 2000) text_ += (text_.empty() ? "" : "; ") + text;
  }
  std::string text_;
};

// The line of the first '%' outside an XML comment, or 0. urdfdom builds
// some of its error messages by pasting the offending attribute text into a
// printf format (console_bridge), so a value such as "%.999999999f" or "%n"
// is run as a format: it hangs or crashes the reader. No number, name or
// path of a URDF needs a '%', so armtune refuses one before urdfdom sees it.
long PercentOutsideComment(std::string_view xml) {
  long line = 1;
  for (size_t i = 0; i < xml.size(); ++i) {
    if (xml.compare(i, 4, "<!--") == 0) {
      const size_t end = xml.find("-->", i + 4);
      if (end == std::string_view::npos) return 0;  // unterminated: urdfdom rejects it
      line += std::count(xml.begin() + static_cast<long>(i), xml.begin() + static_cast<long>(end), '\n');
      i = end + 2;
      continue;
    }
    if (xml[i] == '\n') ++line;
    if (xml[i] == '%') return line;
  }
  return 0;
}

urdf::ModelInterfaceSharedPtr ParseCollecting(const std::string& xml, std::string* errors) {
  // TinyXML 2.6 (under urdfdom) reads past the end of its buffer on a
  // multi-byte UTF-8 lead byte with too few bytes after it: only UTF-8 text
  // reaches it (the URDF fuzzer found the overflow).
  if (const size_t bad = FirstInvalidUtf8(xml); bad != std::string::npos) {
    *errors = fmt::format("line {}: not UTF-8 text (byte {} is 0x{:02X})",
                          1 + std::count(xml.begin(), xml.begin() + static_cast<long>(bad), '\n'), bad + 1,
                          static_cast<unsigned char>(xml[bad]));
    return nullptr;
  }
  if (const long line = PercentOutsideComment(xml); line > 0) {
    *errors = fmt::format("line {}: a '%' outside a comment (the URDF reader, urdfdom, would run it as a printf format; "
                          "no URDF value needs one)",
                          line);
    return nullptr;
  }
  static std::mutex mu;  // console_bridge's handler is process-wide
  std::lock_guard lock(mu);
  CollectingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  console_bridge::restorePreviousOutputHandler();
  *errors = handler.text_;
  return model;
}

// urdfdom links hold their children by shared_ptr, so a URDF whose joints
// form a cycle leaves a reference cycle that is never freed: on scope exit
// this drops every link's children, which breaks any cycle.
struct BreakCycles {
  urdf::ModelInterfaceSharedPtr model;
  ~BreakCycles() {
    if (!model) return;
    for (auto& [name, link] : model->links_) {
      link->child_links.clear();
      link->child_joints.clear();
    }
  }
};

KDL::Vector ToKdl(const urdf::Vector3& v) { return KDL::Vector(v.x, v.y, v.z); }
KDL::Frame ToKdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    ToKdl(p.position));
}

// A link's own inertia in its frame (zero without <inertial>).
KDL::RigidBodyInertia InertiaOf(const urdf::Link& link) {
  if (!link.inertial) return KDL::RigidBodyInertia::Zero();
  const urdf::Inertial& in = *link.inertial;
  const KDL::Frame origin = ToKdl(in.origin);
  // URDF gives the inertia about the centre of mass in the <inertial>
  // frame; KDL wants it about the centre of mass in the link frame.
  const KDL::RotationalInertia ic(in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz);
  const KDL::RigidBodyInertia rotated = origin.M * KDL::RigidBodyInertia(0.0, KDL::Vector::Zero(), ic);
  return KDL::RigidBodyInertia(in.mass, origin.p, rotated.getRotationalInertia());
}

// The links from `tip` up through its parents to `base`, tip first. Empty
// if `base` is not above `tip`; a cycle of joints (which would make the walk
// endless) sets *cycle_at to a link on it.
std::vector<urdf::LinkConstSharedPtr> PathUp(const urdf::LinkConstSharedPtr& tip, const urdf::LinkConstSharedPtr& base,
                                             std::string* cycle_at) {
  std::vector<urdf::LinkConstSharedPtr> path;
  std::set<const urdf::Link*> seen;
  for (urdf::LinkConstSharedPtr l = tip; l; l = l->getParent()) {
    if (!seen.insert(l.get()).second) {
      *cycle_at = l->name;
      return {};
    }
    path.push_back(l);
    if (l == base) return path;
  }
  return {};
}

bool Finite(const urdf::Vector3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool Finite(const urdf::Pose& p) {
  return Finite(p.position) && std::isfinite(p.rotation.x) && std::isfinite(p.rotation.y) && std::isfinite(p.rotation.z) &&
         std::isfinite(p.rotation.w);
}

// A link's <inertial> must describe a body: finite mass >= 0, a finite
// origin, and a finite inertia tensor that is positive semi-definite.
// Anything else would run some other arm. (The triangle inequality of the
// principal moments is not required: published models such as the PUMA 560's
// give only the moment about the one axis that matters.)
void CheckInertial(const urdf::Link& link, const std::string& source) {
  if (!link.inertial) return;
  const urdf::Inertial& in = *link.inertial;
  const std::string where = fmt::format("{}: link '{}': <inertial>", source, link.name);
  if (!std::isfinite(in.mass) || in.mass < 0)
    throw InputError(fmt::format("{} <mass value> = {} must be finite and >= 0 kg", where, in.mass));
  if (!Finite(in.origin)) throw InputError(fmt::format("{} <origin>: xyz and rpy must be finite", where));
  const std::pair<const char*, double> entries[] = {{"ixx", in.ixx}, {"iyy", in.iyy}, {"izz", in.izz},
                                                    {"ixy", in.ixy}, {"ixz", in.ixz}, {"iyz", in.iyz}};
  for (const auto& [name, v] : entries)
    if (!std::isfinite(v)) throw InputError(fmt::format("{} <inertia {}> = {} must be finite (kg m^2)", where, name, v));
  Eigen::Matrix3d i;
  i << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Eigen::Vector3d m = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(i, Eigen::EigenvaluesOnly).eigenvalues();
  const double tol = 1e-9 * std::max(m.cwiseAbs().maxCoeff(), 1e-300);
  if (m.minCoeff() < -tol)
    throw InputError(fmt::format("{} <inertia>: not positive semi-definite (principal moments {:.6g}, {:.6g}, {:.6g} kg m^2; "
                                 "a body's are all >= 0)",
                                 where, m[0], m[1], m[2]));
}

// The link's inertia plus that of every link fixed to it off the path,
// recursively, all in the link's frame; `has_inertial` is set if any of them
// carries an <inertial> element. `seen` guards against a cycle of joints.
KDL::RigidBodyInertia FoldedInertia(const urdf::Link& link, const urdf::Link* on_path_child, bool* has_inertial,
                                    const std::string& source, std::set<const urdf::Link*>* seen) {
  if (!seen->insert(&link).second)
    throw InputError(fmt::format("{}: link '{}' is reached twice through fixed joints: the URDF's joints form a cycle, "
                                 "and a robot's must form a tree",
                                 source, link.name));
  CheckInertial(link, source);
  KDL::RigidBodyInertia total = InertiaOf(link);
  if (link.inertial) *has_inertial = true;
  for (const auto& child : link.child_links) {
    if (child.get() == on_path_child || !child->parent_joint || child->parent_joint->type != urdf::Joint::FIXED) continue;
    if (!Finite(child->parent_joint->parent_to_joint_origin_transform))
      throw InputError(fmt::format("{}: joint '{}': <origin> xyz and rpy must be finite", source, child->parent_joint->name));
    const KDL::Frame to_child = ToKdl(child->parent_joint->parent_to_joint_origin_transform);
    total = total + to_child * FoldedInertia(*child, nullptr, has_inertial, source, seen);
  }
  return total;
}

std::string LinkNames(const urdf::ModelInterface& model) {
  std::string out;
  int shown = 0;
  for (const auto& [name, link] : model.links_) {
    if (shown++ == 12) return out + ", ...";
    out += (out.empty() ? "" : ", ") + ("'" + name + "'");
  }
  return out;
}

std::string_view JointTypeName(int type) {
  switch (type) {
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    default: return "of unknown type";
  }
}

}  // namespace

ChainArm ChainArm::FromFile(const std::string& path, const std::string& base, const std::string& tip, double g) {
  const std::string cannot = fmt::format("{}: cannot read the URDF file", path);
  const std::string text =
      ReadInputFile(path, std::numeric_limits<std::uintmax_t>::max(), {cannot, cannot, cannot, cannot});
  return FromText(text, path, base, tip, g);
}

int ChainArm::CountJoints(std::string_view xml, const std::string& base, const std::string& tip) {
  std::string errors;
  const urdf::ModelInterfaceSharedPtr model = ParseCollecting(std::string(xml), &errors);
  const BreakCycles guard{model};
  if (!model) return -1;
  const urdf::LinkConstSharedPtr base_link = model->getLink(base), tip_link = model->getLink(tip);
  if (!base_link || !tip_link) return -1;
  std::string cycle_at;
  const std::vector<urdf::LinkConstSharedPtr> path = PathUp(tip_link, base_link, &cycle_at);
  if (path.empty()) return -1;
  int n = 0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const auto type = path[i]->parent_joint->type;
    n += type == urdf::Joint::REVOLUTE || type == urdf::Joint::CONTINUOUS;
  }
  return n;
}

ChainArm ChainArm::FromText(std::string_view xml, const std::string& source, const std::string& base,
                            const std::string& tip, double g) {
  if (!std::isfinite(g) || g < 0) throw InputError(fmt::format("[robot] g = {} must be finite and >= 0", g));
  std::string errors;
  const urdf::ModelInterfaceSharedPtr model = ParseCollecting(std::string(xml), &errors);
  const BreakCycles guard{model};
  if (!model)
    throw InputError(fmt::format("{}: not a valid URDF robot{}", source, errors.empty() ? "" : ": " + errors));
  // urdfdom logs an element it cannot read (a mass of "nan", an inertia of
  // "inf") as an error and goes on without it, which would run another arm.
  if (!errors.empty()) throw InputError(fmt::format("{}: {}", source, errors));
  if (base.empty()) throw InputError(fmt::format("{}: [robot] base is required with urdf: the link the arm is mounted on", source));
  if (tip.empty()) throw InputError(fmt::format("{}: [robot] tip is required with urdf: the arm's last link", source));
  const urdf::LinkConstSharedPtr base_link = model->getLink(base);
  if (!base_link)
    throw InputError(fmt::format("{}: [robot] base = '{}': no link of that name (links: {})", source, base, LinkNames(*model)));
  const urdf::LinkConstSharedPtr tip_link = model->getLink(tip);
  if (!tip_link)
    throw InputError(fmt::format("{}: [robot] tip = '{}': no link of that name (links: {})", source, tip, LinkNames(*model)));

  // The path tip -> base through parents, then reversed.
  std::string cycle_at;
  std::vector<urdf::LinkConstSharedPtr> path = PathUp(tip_link, base_link, &cycle_at);
  if (!cycle_at.empty())
    throw InputError(fmt::format("{}: the joints above link '{}' form a cycle (through link '{}'); a robot's joints must "
                                 "form a tree",
                                 source, tip, cycle_at));
  if (path.empty())
    throw InputError(fmt::format("{}: no chain from base '{}' to tip '{}': '{}' is not a descendant of '{}'", source,
                                 base, tip, tip, base));
  std::reverse(path.begin(), path.end());
  if (path.size() < 2) throw InputError(fmt::format("{}: base and tip are the same link '{}'; the chain has no joint", source, base));

  ChainArm arm;
  arm.g_ = g;
  arm.base_ = base;
  arm.tip_ = tip;
  // One KDL segment per moving joint (SPEC: fixed joints fold into their
  // links). Segment k's frame is the frame of the link joint k moves; links
  // fixed to it further along the path fold their inertia into it, and the
  // fixed transforms up to the next joint go into that joint's origin. The
  // base link, and anything fixed to it, never moves and is left out.
  struct Body {
    std::string name, joint, first_link;
    KDL::Frame origin;  // joint frame in the previous body's frame (the base's for the first)
    KDL::Vector axis;   // in the joint frame
    KDL::RigidBodyInertia inertia = KDL::RigidBodyInertia::Zero();  // in the body's frame
    bool has_inertial = false;
    double damping = 0, friction = 0;  // the joint's <dynamics>
    double effort = 0;                 // its <limit effort>, 0 = none
    double lower = -std::numeric_limits<double>::infinity(), upper = std::numeric_limits<double>::infinity();
    double velocity = std::numeric_limits<double>::infinity();  // <limit lower upper velocity>
  };
  std::vector<Body> bodies;
  std::set<const urdf::Link*> folded;  // links whose inertia is in a body: each once
  KDL::Frame since = KDL::Frame::Identity();  // the current link's frame in the last body's (or base's) frame
  for (size_t i = 1; i < path.size(); ++i) {
    const urdf::Link& link = *path[i];
    const urdf::Joint& joint = *link.parent_joint;
    if (!Finite(joint.parent_to_joint_origin_transform))
      throw InputError(fmt::format("{}: joint '{}': <origin> xyz and rpy must be finite", source, joint.name));
    const KDL::Frame origin = ToKdl(joint.parent_to_joint_origin_transform);
    const urdf::Link* next = i + 1 < path.size() ? path[i + 1].get() : nullptr;
    switch (joint.type) {
      case urdf::Joint::FIXED:
        since = since * origin;
        break;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS: {
        const KDL::Vector axis = ToKdl(joint.axis);
        if (!Finite(joint.axis)) throw InputError(fmt::format("{}: joint '{}': <axis xyz> must be finite", source, joint.name));
        if (!(axis.Norm() > 0)) throw InputError(fmt::format("{}: joint '{}': its <axis> is zero", source, joint.name));
        Body b;
        if (joint.dynamics) {  // <dynamics damping friction> (SPEC section 11)
          for (auto [what, v] : {std::pair{"damping", joint.dynamics->damping}, std::pair{"friction", joint.dynamics->friction}})
            if (!std::isfinite(v) || v < 0)
              throw InputError(fmt::format("{}: joint '{}': <dynamics {}=\"{}\"> must be finite and >= 0 ({})", source,
                                           joint.name, what, v, what[0] == 'd' ? "N m s/rad" : "N m"));
          b.damping = joint.dynamics->damping;
          b.friction = joint.dynamics->friction;
        }
        if (joint.limits) {  // <limit effort>: > 0 is the drive's torque limit (SPEC section 11)
          if (!std::isfinite(joint.limits->effort) || joint.limits->effort < 0)
            throw InputError(fmt::format("{}: joint '{}': <limit effort=\"{}\"> must be finite and >= 0 N m (0: no limit)",
                                         source, joint.name, joint.limits->effort));
          b.effort = joint.limits->effort;
          if (joint.type == urdf::Joint::REVOLUTE && std::isfinite(joint.limits->lower) &&
              std::isfinite(joint.limits->upper) && joint.limits->lower < joint.limits->upper)
            b.lower = joint.limits->lower, b.upper = joint.limits->upper;
          if (std::isfinite(joint.limits->velocity) && joint.limits->velocity > 0) b.velocity = joint.limits->velocity;
        }
        b.name = link.name;
        b.joint = joint.name;
        b.first_link = link.name;
        b.origin = since * origin;
        b.axis = axis / axis.Norm();
        bodies.push_back(b);
        since = KDL::Frame::Identity();
        break;
      }
      default:
        throw InputError(fmt::format("{}: joint '{}' is {}; armtune's arms have revolute, continuous and fixed joints only",
                                     source, joint.name, JointTypeName(joint.type)));
    }
    if (!bodies.empty()) {  // this link rides on the last body, at `since` in its frame
      bool has_inertial = false;
      const KDL::RigidBodyInertia inertia = FoldedInertia(link, next, &has_inertial, source, &folded);
      bodies.back().inertia = bodies.back().inertia + since * inertia;
      bodies.back().has_inertial = bodies.back().has_inertial || has_inertial;
    }
  }
  auto kdl = std::make_shared<ChainArm::Kdl>();
  kdl->tip_in_last = since;
  bool any_dynamics = false, any_effort = false;
  for (const Body& b : bodies) {
    const KDL::Joint kj(b.joint, b.origin.p, b.origin.M * b.axis, KDL::Joint::RotAxis);
    kdl->chain.addSegment(KDL::Segment(b.name, kj, b.origin, b.inertia));
    arm.joint_names_.push_back(b.joint);
    any_dynamics = any_dynamics || b.damping > 0 || b.friction > 0;
    any_effort = any_effort || b.effort > 0;
  }
  if (any_effort && bodies.size() <= static_cast<size_t>(kMaxJoints)) {
    arm.effort_limits_ = JVec::Constant(static_cast<int>(bodies.size()), std::numeric_limits<double>::infinity());
    for (size_t k = 0; k < bodies.size(); ++k)
      if (bodies[k].effort > 0) arm.effort_limits_[static_cast<int>(k)] = bodies[k].effort;
  }
  if (bodies.size() <= static_cast<size_t>(kMaxJoints)) {
    const int n = static_cast<int>(bodies.size());
    arm.lower_.resize(n), arm.upper_.resize(n), arm.velocity_.resize(n);
    for (int k = 0; k < n; ++k) {
      const Body& b = bodies[static_cast<size_t>(k)];
      arm.lower_[k] = b.lower, arm.upper_[k] = b.upper, arm.velocity_[k] = b.velocity;
    }
  }
  if (any_dynamics && bodies.size() <= static_cast<size_t>(kMaxJoints)) {
    const int n = static_cast<int>(bodies.size());
    arm.drives_.damping = JVec::Zero(n);
    arm.drives_.friction = JVec::Zero(n);
    for (int k = 0; k < n; ++k) {
      arm.drives_.damping[k] = bodies[static_cast<size_t>(k)].damping;
      arm.drives_.friction[k] = bodies[static_cast<size_t>(k)].friction;
    }
  }
  arm.kdl_ = std::move(kdl);
  arm.BuildRigid();
  std::vector<bool> body_has_inertial;
  std::vector<std::string> body_first_link;
  for (const Body& b : bodies) body_has_inertial.push_back(b.has_inertial), body_first_link.push_back(b.first_link);
  if (arm.joints() == 0)
    throw InputError(fmt::format("{}: the chain from '{}' to '{}' has no revolute or continuous joint", source, base, tip));
  if (arm.joints() > kMaxJoints)
    throw InputError(fmt::format("{}: the chain from '{}' to '{}' has {} joints; armtune handles at most {}", source, base,
                                 tip, arm.joints(), kMaxJoints));
  for (size_t k = 0; k < body_has_inertial.size(); ++k)
    if (!body_has_inertial[k])
      throw InputError(fmt::format("{}: link '{}' (moved by joint '{}') has no <inertial> element, nor does anything fixed "
                                   "to it before the next joint: the joint would move no mass",
                                   source, body_first_link[k], arm.joint_names_[k]));
  // A joint can still move mass that has no inertia about its axis.
  ChainDynamics dyn(arm);
  JMat b;
  dyn.MassMatrix(JVec::Zero(arm.joints()), &b);
  Eigen::LLT<JMat> llt(b);
  if (llt.info() != Eigen::Success || !(llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 1e-12 * b.diagonal().maxCoeff()))
    throw InputError(fmt::format("{}: the mass matrix at q = 0 is singular: some joint moves no inertia about its axis "
                                 "(a point mass on the axis?)", source));
  return arm;
}

namespace {
std::string Num(double v) { return fmt::format("{:.17g}", v); }

// The element child of `parent` named `name` (the first), made if missing.
TiXmlElement* Child(TiXmlElement* parent, const char* name) {
  TiXmlElement* e = parent->FirstChildElement(name);
  if (!e) e = parent->InsertEndChild(TiXmlElement(name))->ToElement();
  return e;
}

// The robot's <link> or <joint> element named `name`.
TiXmlElement* Named(TiXmlElement* robot, const char* kind, const std::string& name) {
  for (TiXmlElement* e = robot->FirstChildElement(kind); e; e = e->NextSiblingElement(kind))
    if (const char* n = e->Attribute("name"); n && name == n) return e;
  return nullptr;
}
}  // namespace

std::string UrdfWithDynamics(std::string_view xml, const std::string& source, const std::string& base, const std::string& tip,
                             const std::vector<std::array<double, 10>>& bodies, const JVec& damping, const JVec& friction) {
  // The same checks as a read: the chain exists and has these joints.
  const ChainArm arm = ChainArm::FromText(xml, source, base, tip, 9.81);
  if (static_cast<int>(bodies.size()) != arm.joints() || damping.size() != arm.joints() || friction.size() != arm.joints())
    throw std::logic_error("UrdfWithDynamics: one body and one drive per joint");
  // urdfdom's model names the joints and the links folded into each body;
  // the text is edited in place with TinyXML (urdfdom's exporter would
  // round every number of the file to 6 digits, the joints' origins too).
  std::string errors;
  const urdf::ModelInterfaceSharedPtr model = ParseCollecting(std::string(xml), &errors);
  const BreakCycles guard{model};
  std::vector<urdf::JointSharedPtr> moving;  // base -> tip
  for (urdf::LinkSharedPtr link = model->links_.at(tip); link && link->name != base; link = link->getParent()) {
    const urdf::JointSharedPtr j = link->parent_joint;
    if (j && (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS)) moving.push_back(j);
  }
  std::reverse(moving.begin(), moving.end());
  TiXmlDocument doc;
  doc.Parse(std::string(xml).c_str());
  TiXmlElement* robot = doc.RootElement();
  if (doc.Error() || !robot) throw InputError(fmt::format("{}: not a valid XML document", source));
  for (size_t k = 0; k < moving.size(); ++k) {
    const urdf::LinkSharedPtr link = model->links_.at(moving[k]->child_link_name);
    // Everything fixed to this link (on the path or off it) was folded into
    // its body: the body's inertia goes to this link alone.
    std::vector<urdf::LinkSharedPtr> todo(link->child_links.begin(), link->child_links.end());
    while (!todo.empty()) {
      const urdf::LinkSharedPtr l = todo.back();
      todo.pop_back();
      if (!l->parent_joint || l->parent_joint->type != urdf::Joint::FIXED) continue;
      if (TiXmlElement* e = Named(robot, "link", l->name))
        while (TiXmlElement* in = e->FirstChildElement("inertial")) e->RemoveChild(in);
      todo.insert(todo.end(), l->child_links.begin(), l->child_links.end());
    }
    const std::array<double, 10>& p = bodies[k];
    const Eigen::Vector3d c = p[0] > 0 ? Eigen::Vector3d(Eigen::Vector3d(p[1], p[2], p[3]) / p[0]) : Eigen::Vector3d::Zero();
    Eigen::Matrix3d io;
    io << p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9];
    const Eigen::Matrix3d ic = io - p[0] * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    TiXmlElement* le = Named(robot, "link", link->name);
    while (TiXmlElement* in = le->FirstChildElement("inertial")) le->RemoveChild(in);
    TiXmlElement* in = le->InsertEndChild(TiXmlElement("inertial"))->ToElement();
    TiXmlElement* origin = Child(in, "origin");
    origin->SetAttribute("xyz", fmt::format("{} {} {}", Num(c.x()), Num(c.y()), Num(c.z())));
    origin->SetAttribute("rpy", "0 0 0");
    Child(in, "mass")->SetAttribute("value", Num(p[0]));
    TiXmlElement* inertia = Child(in, "inertia");
    const char* keys[] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
    const double vals[] = {ic(0, 0), ic(0, 1), ic(0, 2), ic(1, 1), ic(1, 2), ic(2, 2)};
    for (int i = 0; i < 6; ++i) inertia->SetAttribute(keys[i], Num(vals[i]));
    TiXmlElement* je = Named(robot, "joint", moving[k]->name);
    TiXmlElement* dyn = Child(je, "dynamics");
    dyn->SetAttribute("damping", Num(damping[static_cast<int>(k)]));
    dyn->SetAttribute("friction", Num(friction[static_cast<int>(k)]));
  }
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  doc.Accept(&printer);
  return printer.CStr();
}

std::vector<std::string> ChainArm::link_names() const {
  std::vector<std::string> out;
  for (unsigned s = 0; s < kdl_->chain.getNrOfSegments(); ++s) out.push_back(kdl_->chain.getSegment(s).getName());
  return out;
}

double ChainArm::body_mass(int k) const { return kdl_->chain.getSegment(static_cast<unsigned>(k)).getInertia().getMass(); }

ChainArm ChainArm::Perturbed(std::span<const double> scale, double payload_kg) const {
  if (static_cast<int>(scale.size()) != joints()) throw std::logic_error("ChainArm::Perturbed: one scale per joint");
  ChainArm out;
  out.g_ = g_;
  out.joint_names_ = joint_names_;
  auto kdl = std::make_shared<ChainArm::Kdl>();
  kdl->tip_in_last = kdl_->tip_in_last;
  const unsigned n = kdl_->chain.getNrOfSegments();
  for (unsigned s = 0; s < n; ++s) {
    const KDL::Segment& seg = kdl_->chain.getSegment(s);
    KDL::RigidBodyInertia inertia = scale[s] * seg.getInertia();
    if (s + 1 == n && payload_kg > 0) inertia = inertia + KDL::RigidBodyInertia(payload_kg, kdl_->tip_in_last.p);
    kdl->chain.addSegment(KDL::Segment(seg.getName(), seg.getJoint(), seg.getFrameToTip(), inertia));
  }
  out.kdl_ = std::move(kdl);
  out.kdl_solvers_ = kdl_solvers_;
  out.drives_ = drives_;
  out.effort_limits_ = effort_limits_;
  out.lower_ = lower_, out.upper_ = upper_, out.velocity_ = velocity_;
  out.BuildRigid();
  return out;
}

ChainArm ChainArm::WithBodies(std::span<const double> inertial) const {
  const int n = joints();
  if (static_cast<int>(inertial.size()) != 10 * n) throw std::logic_error("ChainArm::WithBodies: 10 parameters per body");
  ChainArm out = *this;
  auto kdl = std::make_shared<ChainArm::Kdl>();
  kdl->tip_in_last = kdl_->tip_in_last;
  auto rigid = std::make_shared<RigidChain>(*rigid_);
  for (int k = 0; k < n; ++k) {
    const double* p = inertial.data() + 10 * k;
    const double m = p[0];
    const KDL::Vector c = m > 0 ? KDL::Vector(p[1] / m, p[2] / m, p[3] / m) : KDL::Vector::Zero();
    // KDL takes the rotational inertia about the centre of mass.
    const double cc = KDL::dot(c, c);
    const KDL::RotationalInertia ic(p[4] - m * (cc - c.x() * c.x()), p[7] - m * (cc - c.y() * c.y()),
                                    p[9] - m * (cc - c.z() * c.z()), p[5] + m * c.x() * c.y(), p[6] + m * c.x() * c.z(),
                                    p[8] + m * c.y() * c.z());
    const KDL::Segment& seg = kdl_->chain.getSegment(static_cast<unsigned>(k));
    kdl->chain.addSegment(KDL::Segment(seg.getName(), seg.getJoint(), seg.getFrameToTip(), KDL::RigidBodyInertia(m, c, ic)));
    RigidBody& b = rigid->body[static_cast<size_t>(k)];
    b.m = m;
    b.h << p[1], p[2], p[3];
    b.i_o << p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9];
  }
  rigid->Prepare();
  out.kdl_ = std::move(kdl);
  out.rigid_ = std::move(rigid);
  return out;
}

ChainArm ChainArm::WithDrives(const JointDrives& drives) const {
  const int n = joints();
  for (const JVec* v : {&drives.armature, &drives.damping, &drives.friction})
    if (v->size() != 0 && v->size() != n) throw std::logic_error("ChainArm::WithDrives: one value per joint");
  ChainArm out = *this;
  out.drives_ = drives;
  if (drives.SameArmature(drives_)) return out;
  // The armature is KDL's joint inertia too, which its solvers add to B's
  // diagonal (so the KDL path stays an independent check of it).
  auto kdl = std::make_shared<ChainArm::Kdl>();
  kdl->tip_in_last = kdl_->tip_in_last;
  for (unsigned s = 0; s < kdl_->chain.getNrOfSegments(); ++s) {
    const KDL::Segment& seg = kdl_->chain.getSegment(s);
    const KDL::Joint& j = seg.getJoint();
    const KDL::Joint kj(j.getName(), j.JointOrigin(), j.JointAxis(), KDL::Joint::RotAxis, 1, 0,
                        drives.armature_at(static_cast<int>(s)));
    kdl->chain.addSegment(KDL::Segment(seg.getName(), kj, seg.getFrameToTip(), seg.getInertia()));
  }
  out.kdl_ = std::move(kdl);
  out.BuildRigid();
  return out;
}

ChainArm ChainArm::WithKdlSolvers() const {
  ChainArm out = *this;
  out.kdl_solvers_ = true;
  return out;
}

void ChainArm::BuildRigid() {
  auto r = std::make_shared<RigidChain>();
  r->n = joints();
  r->g = g_;
  for (unsigned s = 0; s < kdl_->chain.getNrOfSegments(); ++s) {
    const KDL::Segment& seg = kdl_->chain.getSegment(s);
    RigidBody& b = r->body[s];
    // The segment's frame at q = 0 is the joint frame; KDL holds the axis in
    // the parent's frame.
    const KDL::Frame f0 = seg.pose(0.0);
    const KDL::Vector axis = f0.M.Inverse() * seg.getJoint().JointAxis();
    for (int i = 0; i < 3; ++i) {
      b.p0[i] = f0.p[i];
      b.axis[i] = axis[i];
      for (int j = 0; j < 3; ++j) b.r0(i, j) = f0.M(i, j);
    }
    const KDL::RigidBodyInertia& in = seg.getInertia();
    b.armature = seg.getJoint().getInertia();
    b.m = in.getMass();
    const KDL::Vector h = in.getMass() * in.getCOG();
    const KDL::RotationalInertia io = in.getRotationalInertia();  // about the segment's origin
    for (int i = 0; i < 3; ++i) {
      b.h[i] = h[i];
      for (int j = 0; j < 3; ++j) b.i_o(i, j) = io.data[3 * i + j];
    }
  }
  r->Prepare();
  rigid_ = std::move(r);
}

ChainDynamics::ChainDynamics(const ChainArm& arm)
    : arm_(arm), rigid_(arm.rigid()), kdl_(arm.kdl_solvers()), friction_(arm.drives().has_friction()), n_(arm.joints()),
      b_(n_, n_) {
  if (kdl_) KdlWork();
}

ChainDynamics::Workspace& ChainDynamics::KdlWork() {
  if (!w_) w_ = std::make_unique<Workspace>(*arm_.kdl_, arm_.g());
  return *w_;
}

ChainDynamics::~ChainDynamics() = default;

namespace {
void Load(const JVec& v, int n, KDL::JntArray* a) {
  for (int i = 0; i < n; ++i) (*a)(static_cast<unsigned>(i)) = v[i];
}
void Store(const KDL::JntArray& a, int n, JVec* v) {
  v->resize(n);
  for (int i = 0; i < n; ++i) (*v)[i] = a(static_cast<unsigned>(i));
}
}  // namespace

void ChainDynamics::MassMatrix(const JVec& q, JMat* b) {
  if (!kdl_) return rigid::MassMatrix(rigid_, q, b);
  Workspace& w = *w_;
  Load(q, n_, &w.q);
  CheckKdl(w.dyn.JntToMass(w.q, w.h), "JntToMass");
  b->resize(n_, n_);
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j) (*b)(i, j) = w.h(static_cast<unsigned>(i), static_cast<unsigned>(j));
}

void ChainDynamics::EnsureShared(const JVec& q, const JVec& dq) {
  if (s_valid_) {
    bool same = true;
    for (int i = 0; i < n_; ++i) same = same && sq_[i] == q[i] && sdq_[i] == dq[i];
    if (same) return;
  }
  for (int i = 0; i < n_; ++i) sq_[i] = q[i], sdq_[i] = dq[i];
  rigid::MassMatrixAndBias(rigid_, sq_, sdq_, sb_, sbias_);
  rigid::CholeskyFactor(n_, sb_, sl_, sinv_);
  s_valid_ = true;
}

void ChainDynamics::Bias(const JVec& q, const JVec& dq, JVec* c_plus_g) {
  if (!kdl_ && !share_mass_) return rigid::InverseDynamics(rigid_, q, &dq, nullptr, true, c_plus_g);
  if (!kdl_) {
    EnsureShared(q, dq);
    *c_plus_g = Eigen::Map<const JVec>(sbias_, n_);
    return;
  }
  // KDL's solvers from here. Shared with the controller's model (full
  // compensation), the right-hand side asks for C + G at the same state
  // twice: compute it once.
  if (share_mass_ && bias_valid_ && bias_q_ == q && bias_dq_ == dq) {
    *c_plus_g = bias_;
    return;
  }
  Workspace& w = *w_;
  Load(q, n_, &w.q);
  Load(dq, n_, &w.dq);
  CheckKdl(w.rne.CartToJnt(w.q, w.dq, w.zero, w.f_ext, w.out), "RNE");
  Store(w.out, n_, c_plus_g);
  if (share_mass_) {
    bias_ = *c_plus_g;
    bias_q_ = q;
    bias_dq_ = dq;
    bias_valid_ = true;
  }
}

void ChainDynamics::Coriolis(const JVec& q, const JVec& dq, JVec* c) {
  if (!kdl_) return rigid::InverseDynamics(rigid_, q, &dq, nullptr, false, c);
  Workspace& w = *w_;
  Load(q, n_, &w.q);
  Load(dq, n_, &w.dq);
  CheckKdl(w.rne_free.CartToJnt(w.q, w.dq, w.zero, w.f_ext, w.out), "RNE");
  Store(w.out, n_, c);
}

void ChainDynamics::Gravity(const JVec& q, JVec* g) {
  if (!kdl_) return rigid::InverseDynamics(rigid_, q, nullptr, nullptr, true, g);
  Workspace& w = *w_;
  Load(q, n_, &w.q);
  CheckKdl(w.rne.CartToJnt(w.q, w.zero, w.zero, w.f_ext, w.out), "RNE");
  Store(w.out, n_, g);
}

void ChainDynamics::EnsureMass(const JVec& q) {
  if (b_valid_ && b_at_ == q) return;
  MassMatrix(q, &b_);
  b_at_ = q;
  b_valid_ = true;
}

void ChainDynamics::MassTimes(const JVec& q, const JVec& v, JVec* out) {
  if (share_mass_) {
    EnsureMass(q);
    *out = b_ * v;
    return;
  }
  if (!kdl_) return rigid::InverseDynamics(rigid_, q, nullptr, &v, false, out);
  Workspace& w = *w_;
  Load(q, n_, &w.q);
  Load(v, n_, &w.ddq);
  CheckKdl(w.rne_free.CartToJnt(w.q, w.zero, w.ddq, w.f_ext, w.out), "RNE");
  Store(w.out, n_, out);
}

void ChainDynamics::ModelTorque(const JVec& q, const JVec& dq, const JVec& f, Terms terms, JVec* tau) {
  if (!kdl_ && !share_mass_)
    return rigid::InverseDynamics(rigid_, q, terms == Terms::kMassBias ? &dq : nullptr, &f, terms != Terms::kMass, tau);
  if (!kdl_) {
    // Shared: the forward dynamics at this state will want B and C + G, so
    // both are formed now, in one pass over the joints' orientations.
    EnsureShared(q, dq);
    tau->resize(n_);
    for (int i = 0; i < n_; ++i) {
      double s = terms == Terms::kMassBias ? sbias_[i] : 0.0;
      for (int j = 0; j < n_; ++j) s += sb_[i + n_ * j] * f[j];
      (*tau)[i] = s;
    }
    if (terms == Terms::kMassGravity) {
      JVec g;
      Gravity(q, &g);
      *tau += g;
    }
    return;
  }
  MassTimes(q, f, tau);
  if (terms == Terms::kMass) return;
  JVec bias;
  if (terms == Terms::kMassBias)
    Bias(q, dq, &bias);  // C + G, one pass
  else
    Gravity(q, &bias);
  *tau += bias;
}

void ChainDynamics::ModelTorqueBatch(const double* const q[], const double* const dq[], const double* const f[],
                                     Terms terms, double* const tau[], int npts) {
  if (!kdl_)
    return rigid::InverseDynamicsBatch(rigid_, q, terms == Terms::kMassBias ? dq : nullptr, f, terms != Terms::kMass, tau,
                                       npts);
  JVec qk(n_), dqk = JVec::Zero(n_), fk(n_), out;
  for (int k = 0; k < npts; ++k) {
    for (int j = 0; j < n_; ++j) qk[j] = q[j][k], fk[j] = f[j][k];
    if (terms == Terms::kMassBias)
      for (int j = 0; j < n_; ++j) dqk[j] = dq[j][k];
    ModelTorque(qk, dqk, fk, terms, &out);
    for (int j = 0; j < n_; ++j) tau[j][k] = out[j];
  }
}

void ChainDynamics::ForwardDynamics(const JVec& q, const JVec& dq, const JVec& tau_in, JVec* ddq) {
  // The drives' friction opposes the applied torque (SPEC section 11).
  JVec net;
  if (friction_) net = tau_in - arm_.drives().FrictionTorque(dq);
  const JVec& tau = friction_ ? net : tau_in;
  if (!kdl_ && !share_mass_) return rigid::ForwardDynamics(rigid_, q, dq, tau, ddq);
  if (!kdl_) {
    EnsureShared(q, dq);
    ddq->resize(n_);
    for (int i = 0; i < n_; ++i) (*ddq)[i] = tau[i] - sbias_[i];
    rigid::CholeskySolve(n_, sl_, sinv_, ddq->data(), ddq->data());
    return;
  }
  JVec bias;
  Bias(q, dq, &bias);
  EnsureMass(q);
  rigid::SolveSpd(b_, JVec(tau - bias), ddq);
}

double ChainDynamics::KineticEnergy(const JVec& q, const JVec& dq) {
  EnsureMass(q);
  return 0.5 * dq.dot(b_ * dq);
}

double ChainDynamics::PotentialEnergy(const JVec& q) {
  // Forward kinematics of every segment; this is not on a hot path.
  Workspace& w = KdlWork();
  KDL::ChainFkSolverPos_recursive fk(w.chain);
  Load(q, n_, &w.q);
  double pe = 0;
  for (unsigned s = 0; s < w.chain.getNrOfSegments(); ++s) {
    KDL::Frame f;
    CheckKdl(fk.JntToCart(w.q, f, static_cast<int>(s) + 1), "JntToCart");
    const KDL::RigidBodyInertia& in = w.chain.getSegment(s).getInertia();
    pe += in.getMass() * arm_.g() * (f * in.getCOG()).z();
  }
  return pe;
}

}  // namespace armtune

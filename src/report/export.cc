#include "report/export.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "common/error.h"
#include "control/control_options.h"

namespace armtune {

std::span<const EnumName<ExportFormat>> EnumNames(ExportFormat) {
  static constexpr EnumName<ExportFormat> kNames[] = {
      {ExportFormat::kRos2Control, "ros2_control"},
      {ExportFormat::kJointTrajectoryController, "joint_trajectory_controller"},
      {ExportFormat::kYaml, "yaml"}};
  return kNames;
}

ExportFormat ParseExportFormat(std::string_view text) {
  ExportFormat f{};
  if (EnumFromString(text, &f)) return f;
  std::vector<std::string_view> names;
  for (const auto& e : EnumNames(ExportFormat{})) names.push_back(e.name);
  throw InputError(fmt::format("export --format {}: expected {}", text.substr(0, 200), fmt::join(names, " or ")));
}

namespace {

// A float that reads back to the same double in YAML 1.1 (PyYAML, whose
// float needs a '.' and a signed exponent) and YAML 1.2 (yaml-cpp, ROS 2's
// rcl parser): the shortest round-trip digits, with a decimal point always
// (so that a ROS 2 double parameter never sees an integer) and the
// exponent's sign always (1e-05 is a string to YAML 1.1); .inf for infinity.
std::string YamlNumber(double v) {
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  if (std::isnan(v)) return ".nan";
  std::string s = fmt::format("{}", v);
  const size_t e = s.find('e');
  std::string mantissa = s.substr(0, e), exponent = e == std::string::npos ? "" : s.substr(e + 1);
  if (mantissa.find('.') == std::string::npos) mantissa += ".0";
  if (!exponent.empty() && exponent[0] != '-' && exponent[0] != '+') exponent = "+" + exponent;
  return exponent.empty() ? mantissa : mantissa + "e" + exponent;
}

std::string YamlList(const JVec& v) {
  std::vector<std::string> items;
  for (int i = 0; i < v.size(); ++i) items.push_back(YamlNumber(v[i]));
  return fmt::format("[{}]", fmt::join(items, ", "));
}

// The code point at s[i] and its length in bytes, or 0 for a byte that does
// not start a well-formed UTF-8 sequence (overlong forms and surrogates too).
int Utf8At(std::string_view s, size_t i, char32_t* cp) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return *cp = c, 1;
  const int n = c >= 0xf0 && c <= 0xf4 ? 4 : c >= 0xe0 ? (c < 0xf0 ? 3 : 0) : c >= 0xc2 ? 2 : 0;
  if (n == 0 || i + static_cast<size_t>(n) > s.size()) return 0;
  char32_t v = c & (0xff >> (n + 1));
  for (int k = 1; k < n; ++k) {
    if ((b(i + static_cast<size_t>(k)) & 0xc0) != 0x80) return 0;
    v = (v << 6) | (b(i + static_cast<size_t>(k)) & 0x3f);
  }
  if ((n == 3 && v < 0x800) || (n == 4 && (v < 0x10000 || v > 0x10ffff)) || (v >= 0xd800 && v <= 0xdfff)) return 0;
  return *cp = v, n;
}

// Any text as a double-quoted YAML scalar that YAML 1.1 and 1.2 readers read
// back as exactly this text: quotes and backslashes escaped, and every
// character YAML does not allow raw (controls, DEL, the C1 range, NEL, the
// line and paragraph separators, the byte-order mark, U+FFFE/U+FFFF) as an
// escape. Text that no YAML can carry is refused: bytes that are not UTF-8
// (YAML is Unicode), and NUL (ROS 2 reads parameters as C strings).
std::string YamlQuoted(std::string_view text, std::string_view what) {
  std::string out = "\"";
  for (size_t i = 0; i < text.size();) {
    char32_t cp = 0;
    const int n = Utf8At(text, i, &cp);
    if (n == 0)
      throw InputError(fmt::format("{} is not UTF-8 text (byte {} of it); YAML cannot carry it", what, i + 1));
    if (cp == 0) throw InputError(fmt::format("{} holds a NUL character; no ROS 2 YAML reader can carry it", what));
    if (cp == '"' || cp == '\\') out += '\\', out += static_cast<char>(cp);
    else if (cp == '\n') out += "\\n";
    else if (cp == '\r') out += "\\r";
    else if (cp == '\t') out += "\\t";
    else if (cp < 0x20 || cp == 0x7f) out += fmt::format("\\x{:02X}", static_cast<unsigned>(cp));
    // The C1 range (NEL among it), the line and paragraph separators, the BOM and the
    // noncharacters as \u: yaml-cpp turns \xNN and \N into one byte, not the
    // character's UTF-8, so only \u reads back alike in every reader.
    else if ((cp >= 0x80 && cp <= 0x9f) || cp == 0x2028 || cp == 0x2029 || cp == 0xfeff || cp == 0xfffe || cp == 0xffff)
      out += fmt::format("\\u{:04X}", static_cast<unsigned>(cp));
    else out.append(text.substr(i, static_cast<size_t>(n)));
    i += static_cast<size_t>(n);
  }
  return out + "\"";
}

// A name (joint, problem) as a YAML plain scalar where that is certainly a
// string to every reader, else double-quoted. Plain: a letter or '_', then
// letters, digits, '_', '-', '.'; never a word that YAML 1.1, yaml-cpp or
// ROS 2's rcl parser takes for a boolean, a null or a number (y, n, yes, no,
// on, off, true, false, null, inf, nan in any case, and ~).
std::string YamlKey(const std::string& name, std::string_view what) {
  bool plain = !name.empty() && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_');
  for (char c : name) plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.');
  std::string lower = name;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* word : {"y", "n", "yes", "no", "on", "off", "true", "false", "null", "nil", "inf", "infinity", "nan"})
    plain = plain && lower != word;
  return plain ? name : YamlQuoted(name, what);
}

// Text for a comment line: printable ASCII kept, every other byte (line
// breaks, CR, NEL, U+2028 and any non-ASCII byte) written as \xNN, so that
// the comment stays one comment line for every reader.
std::string CommentText(std::string_view text) {
  std::string out;
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f && c != '\\') out += c;
    else out += fmt::format("\\x{:02X}", static_cast<unsigned>(u));
  }
  return out;
}

std::string Header(const ParsedTuneReport& r, const std::string& source, std::string_view what) {
  return fmt::format("# Written by armtune export from {}: {}.\n# Problem {} (sha256 {}), controller {}.\n",
                     CommentText(source), what, CommentText(r.spec.source), r.spec.IdentityHash().substr(0, 16),
                     ToString(r.kind));
}

std::vector<std::string> JointKeys(const ParsedTuneReport& r, const std::string& source) {
  std::vector<std::string> keys;
  for (const auto& name : r.spec.joint_names())
    keys.push_back(YamlKey(name, fmt::format("export {}: joint name \"{}\"", CommentText(source), CommentText(name))));
  return keys;
}

// Why a control_toolbox PID per joint (`controller`: pid_controller, or
// the joint_trajectory_controller's effort loop) cannot reproduce this
// report, or "".
std::string NotReproducible(const ParsedTuneReport& r, std::string_view controller) {
  const ControlOptions& c = r.spec.controller;
  if (r.kind != ControllerKind::kPid)
    return fmt::format("its controller is pid-smc; ros2_control's {} runs a PID (export pid-smc gains with --format yaml)",
                       controller);
  if (c.control_law() != ControlLaw::kJoint)
    return fmt::format("it tunes the paper's law tau = B^(q) f, which ros2_control's {} does not compute; tune with "
                       "[controller] law = \"joint\" (independent joint PID, gains in torque units)",
                       controller);
  if (r.spec.sim.mode != SimMode::kSampled)
    return "it was tuned in continuous mode; a ros2_control controller runs at a fixed update rate: tune with "
           "[simulation] mode = \"sampled\" and sample_time = 1 / update rate";
  if (c.compensation != Compensation::kNone)
    return fmt::format("it adds model compensation (compensation = \"{}\"), which {} does not compute",
                       ToString(c.compensation), controller);
  if (c.feedforward && !r.spec.Case().reference.is_step())
    return fmt::format("it feeds the reference's acceleration forward through B^(q) (feedforward = true on a moving "
                       "reference), which {} does not compute{}",
                       controller,
                       controller == "pid_controller"
                           ? ""
                           : " (its ff_velocity_scale feeds velocity forward, not acceleration): tune with "
                             "[controller] feedforward = false");
  const double rate = 1.0 / r.spec.sim.sample_time_s;
  if (std::abs(rate - std::round(rate)) > 1e-9 * rate)
    return fmt::format("its sample_time = {} s is not 1/n s for a whole update rate n [Hz] (controller_manager's "
                       "update_rate is an integer)", r.spec.sim.sample_time_s);
  return {};
}

// One control_toolbox PID's parameters per joint (the gains: block of
// pid_controller and of the joint_trajectory_controller), at `indent`.
std::string PidGainBlocks(const ParsedTuneReport& r, const std::vector<std::string>& keys, const std::string& indent,
                          bool ff_velocity_scale) {
  const PidGains& g = std::get<PidGains>(r.tuned);
  const RunCase c = r.spec.Case();
  const ControlOptions& opt = r.spec.controller;
  const int n = static_cast<int>(keys.size());
  const AntiWindup aw = opt.anti_windup();
  const char* strategy = aw == AntiWindup::kClamp ? "conditional_integration"
                         : aw == AntiWindup::kBackCalculation ? "back_calculation"
                                                              : "none";
  std::string s;
  for (int i = 0; i < n; ++i) {
    const double u = c.limits.max_abs.size() == n ? c.limits.max_abs[i] : std::numeric_limits<double>::infinity();
    const double ilim = opt.integral_limit ? (*opt.integral_limit)[i] : std::numeric_limits<double>::infinity();
    s += fmt::format("{}{}:\n", indent, keys[static_cast<size_t>(i)]);
    const std::string in = indent + "  ";
    s += fmt::format("{}p: {}\n", in, YamlNumber(g.kp[i]));
    s += fmt::format("{}i: {}\n", in, YamlNumber(g.ki[i]));
    s += fmt::format("{}d: {}\n", in, YamlNumber(g.kd[i]));
    s += fmt::format("{}i_clamp_max: {}\n", in, YamlNumber(ilim));
    s += fmt::format("{}i_clamp_min: {}\n", in, YamlNumber(-ilim));
    s += fmt::format("{}u_clamp_max: {}\n", in, YamlNumber(u));
    s += fmt::format("{}u_clamp_min: {}\n", in, YamlNumber(-u));
    s += fmt::format("{}antiwindup_strategy: {}\n", in, strategy);
    if (aw == AntiWindup::kBackCalculation)
      s += fmt::format("{}tracking_time_constant: {}\n", in, YamlNumber(*opt.tracking_time_constant_s));
    if (ff_velocity_scale) s += fmt::format("{}ff_velocity_scale: 0.0\n", in);
  }
  return s;
}

std::string JointTrajectoryController(const ParsedTuneReport& r, const std::string& source) {
  if (const std::string why = NotReproducible(r, "joint_trajectory_controller"); !why.empty())
    throw InputError(fmt::format("export {}: the joint_trajectory_controller cannot reproduce this report: {}", source, why));
  const long rate = std::lround(1.0 / r.spec.sim.sample_time_s);
  std::string s = Header(r, source, "ros2_controllers joint_trajectory_controller parameters (effort command interface)");
  s += "# Equivalent to armtune's sampled joint-law PID: per joint, cmd = ff_velocity_scale v_ref + PID(e, de/dt)\n"
       "# with the control_toolbox PID of pid_controller; ff_velocity_scale is 0 (armtune's law feeds no velocity\n"
       "# forward). The keys of ros2_controllers 5.x (Kilted, Rolling), whose control_toolbox has antiwindup_strategy.\n";
  s += "controller_manager:\n  ros__parameters:\n";
  s += fmt::format("    update_rate: {}  # Hz = 1 / sample_time\n", rate);
  s += "    joint_trajectory_controller:\n      type: joint_trajectory_controller/JointTrajectoryController\n\n";
  s += "joint_trajectory_controller:\n  ros__parameters:\n";
  const std::vector<std::string> keys = JointKeys(r, source);
  s += fmt::format("    joints: [{}]\n", fmt::join(keys, ", "));
  s += "    command_interfaces: [effort]\n";
  s += "    state_interfaces: [position, velocity]\n";
  s += "    gains:\n";
  s += PidGainBlocks(r, keys, "      ", true);
  return s;
}

std::string Ros2Control(const ParsedTuneReport& r, const std::string& source) {
  if (const std::string why = NotReproducible(r, "pid_controller"); !why.empty())
    throw InputError(fmt::format("export {}: ros2_control's PID cannot reproduce this report: {}", source, why));
  const long rate = std::lround(1.0 / r.spec.sim.sample_time_s);
  std::string s = Header(r, source, "ros2_control pid_controller parameters (control_toolbox PID per joint)");
  s += "# Equivalent to armtune's sampled joint-law PID: cmd = p e + d de/dt + i_term, clamped to [u_clamp_min,\n"
       "# u_clamp_max]; i_term (= Ki x) then integrates as antiwindup_strategy says. de/dt comes from the velocity\n"
       "# state interface (reference velocity 0 for a set point).\n";
  s += "controller_manager:\n  ros__parameters:\n";
  s += fmt::format("    update_rate: {}  # Hz = 1 / sample_time\n", rate);
  s += "    pid_controller:\n      type: pid_controller/PidController\n\n";
  s += "pid_controller:\n  ros__parameters:\n";
  const std::vector<std::string> keys = JointKeys(r, source);
  s += fmt::format("    dof_names: [{}]\n", fmt::join(keys, ", "));
  s += "    command_interface: effort\n";
  s += "    reference_and_state_interfaces: [position, velocity]\n";
  s += "    gains:\n";
  s += PidGainBlocks(r, keys, "      ", false);
  return s;
}

std::string ArmtuneYaml(const ParsedTuneReport& r, const std::string& source) {
  const RunCase c = r.spec.Case();
  const ControlOptions& opt = r.spec.controller;
  const int n = r.spec.joints();
  std::string s = Header(r, source, "armtune's own YAML of the tuned gains (docs/usage.md, export)");
  s += "armtune_gains:\n  format: 1\n";
  s += fmt::format("  problem: {}\n", YamlQuoted(r.spec.source, fmt::format("export {}: the problem's path", CommentText(source))));
  s += fmt::format("  problem_sha256: {}\n", r.spec.IdentityHash());
  s += fmt::format("  controller: {}\n", ToString(r.kind));
  s += fmt::format("  law: {}\n", ToString(opt.control_law()));
  s += fmt::format("  compensation: {}\n", ToString(opt.compensation));
  s += fmt::format("  feedforward: {}\n", opt.feedforward ? "true" : "false");
  s += fmt::format("  mode: {}\n", ToString(r.spec.sim.mode));
  s += fmt::format("  sample_time: {}\n", YamlNumber(r.spec.sim.sample_time_s));
  s += fmt::format("  antiwindup: {}\n", ToString(opt.anti_windup()));
  if (opt.tracking_time_constant_s) s += fmt::format("  tracking_time_constant: {}\n", YamlNumber(*opt.tracking_time_constant_s));
  if (opt.integral_limit) s += fmt::format("  integral_limit: {}\n", YamlList(*opt.integral_limit));
  if (c.limits.active()) s += fmt::format("  torque_limit: {}\n", YamlList(c.limits.max_abs));
  const std::vector<std::string> keys = JointKeys(r, source);
  s += fmt::format("  joints: [{}]\n", fmt::join(keys, ", "));
  s += "  gains:\n";
  const PidGains& pid = r.kind == ControllerKind::kPid ? std::get<PidGains>(r.tuned) : std::get<PidSmcGains>(r.tuned).pid;
  s += fmt::format("    kp: {}\n    kd: {}\n    ki: {}\n", YamlList(pid.kp), YamlList(pid.kd), YamlList(pid.ki));
  if (r.kind == ControllerKind::kPidSmc) {
    PidSmcGains smc = std::get<PidSmcGains>(r.tuned);
    smc.Broadcast(n);
    s += fmt::format("    k_sal: {}\n    sigma: {}\n", YamlList(smc.k_sal), YamlList(smc.sigma));
  }
  return s;
}

}  // namespace

std::string ExportGains(const ParsedTuneReport& report, ExportFormat format, const std::string& source) {
  switch (format) {
    case ExportFormat::kRos2Control: return Ros2Control(report, source);
    case ExportFormat::kJointTrajectoryController: return JointTrajectoryController(report, source);
    case ExportFormat::kYaml: break;
  }
  return ArmtuneYaml(report, source);
}

}  // namespace armtune

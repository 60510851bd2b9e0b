#include "problem/problem_file.h"

#include "ident/robot_bag.h"

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <fstream>
#include <memory>
#include <vector>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "common/input_file.h"
#include "common/error.h"
#include "ident/householder.h"
#include "io/json_file.h"
#include "io/sha256.h"
#include "io/toml_archive.h"

namespace armtune {

namespace {
constexpr std::uintmax_t kMaxProblemBytes = 1 << 20;  // a problem file is a page of text

template <class V>
std::string CheckPositive(const char* key, const V& v, const char* unit) {
  for (int i = 0; i < static_cast<int>(v.size()); ++i)
    if (!std::isfinite(v[i]) || v[i] <= 0) return fmt::format("{}[{}] = {} must be finite and > 0 {}", key, i + 1, v[i], unit);
  return {};
}
}  // namespace

std::string TaskSpec::Validate() const {
  if (!std::isfinite(duration_s) || duration_s <= 0 || duration_s > 1e5)
    return fmt::format("duration = {} must lie in (0, 1e5] s", duration_s);
  const std::string_view ref = ToString(reference);
  // Each reference's own keys, and no other reference's.
  auto only_with = [&](const char* key, bool given, ReferenceKind owner) -> std::string {
    if (given && reference != owner)
      return fmt::format("{} is read only with reference = \"{}\" (this task's reference is \"{}\")", key,
                         ToString(owner), ref);
    if (!given && reference == owner)
      return fmt::format("{} is required with reference = \"{}\"", key, ref);
    return {};
  };
  if (std::string e = only_with("move_time", move_time_s.has_value(), ReferenceKind::kQuintic); !e.empty())
    return e + (reference == ReferenceKind::kQuintic ? " (the time of the move from q0 to qf, s)" : "");
  if (std::string e = only_with("amplitude", amplitude.has_value(), ReferenceKind::kSine); !e.empty())
    return e + (reference == ReferenceKind::kSine ? " (rad per joint, e.g. [0.2, 0.1])" : "");
  if (std::string e = only_with("frequency", frequency_hz.has_value(), ReferenceKind::kSine); !e.empty())
    return e + (reference == ReferenceKind::kSine ? " (Hz per joint, e.g. [0.5, 0.5])" : "");
  if (std::string e = only_with("file", file.has_value(), ReferenceKind::kCsv); !e.empty())
    return e + (reference == ReferenceKind::kCsv ? " (a CSV of rows t, q1, ..., qN, relative to the problem file)" : "");
  if (move_time_s && (!std::isfinite(*move_time_s) || *move_time_s <= 0 || *move_time_s > 1e5))
    return fmt::format("move_time = {} must lie in (0, 1e5] s", *move_time_s);
  for (int i = 0; amplitude && i < amplitude->size(); ++i)
    if (!(std::isfinite((*amplitude)[i]) && std::abs((*amplitude)[i]) <= 1e3))
      return fmt::format("amplitude[{}] = {} must be finite, |a| <= 1e3 rad", i + 1, (*amplitude)[i]);
  for (int i = 0; frequency_hz && i < frequency_hz->size(); ++i)
    if (!(std::isfinite((*frequency_hz)[i]) && (*frequency_hz)[i] > 0 && (*frequency_hz)[i] <= 1e4))
      return fmt::format("frequency[{}] = {} must lie in (0, 1e4] Hz", i + 1, (*frequency_hz)[i]);
  if (file && file->empty()) return "file = \"\" must name a CSV file";
  if (std::string e = only_with("log", log.has_value(), ReferenceKind::kLog); !e.empty())
    return e + (reference == ReferenceKind::kLog ? " (a robot log: a CSV of t, q1.., tau1.., or a ROS bag, relative to the problem file)" : "");
  if (log_topic && reference != ReferenceKind::kLog)
    return fmt::format("log_topic is read only with reference = \"log\" (this task's reference is \"{}\")", ref);
  if (log && log->empty()) return "log = \"\" must name a robot log";
  if (log_topic && log_topic->empty()) return "log_topic = \"\" must name a topic";
  return {};
}

std::string NominalArm::Validate() const {
  if (std::string e = drives.ValidateDrives(); !e.empty()) return e;
  if (urdf && urdf->empty()) return "urdf = \"\" must name a URDF file";
  if (urdf && (m || l)) return fmt::format("{}: is not read with urdf (the URDF file gives the arm's masses and geometry)", m ? "m" : "l");
  if (m)
    if (std::string e = CheckPositive("m", *m, "kg"); !e.empty()) return e;
  return l ? CheckPositive("l", *l, "m") : std::string();
}

std::string ActuatorSpec::Validate() const {
  return torque_limit_Nm ? CheckPositive("torque_limit", *torque_limit_Nm, "N m") : std::string();
}

std::string ProblemConfig::Validate() const {
  if (nominal && robot.urdf && (nominal->m || nominal->l))
    return fmt::format("nominal.{}: the robot is a URDF arm, so its nominal model is one too: [nominal] urdf = \"FILE\" "
                       "(default: the robot's)", nominal->m ? "m" : "l");
  if (nominal && !robot.urdf && nominal->urdf)
    return "nominal.urdf: the robot is the built-in two-link arm; its nominal model takes m and l";
  // [simulation]'s rules involve the horizon of [task]; they were checked with
  // the section if the file has one, and are checked here for the defaults.
  if (std::string e = sim.Validate(); !e.empty()) return "simulation." + e;
  // The rates robust training and compare sample at: their own keys' rule
  // (a sample time within the horizon, at most 1e8 samples), blamed on them.
  for (const auto& [key, rates] : {std::pair{"tuning.robust.sample_rates_hz", &tuning.robust.sample_rates_hz},
                                   std::pair{"compare.sample_rates_hz", &compare.sample_rates_hz}})
    for (double hz : *rates)
      if (!(1.0 / hz <= task.duration_s) || task.duration_s * hz > 1e8)
        return fmt::format("{}: {} Hz samples every {} s over duration = {} s; expected a sample time in (0, duration] "
                           "and at most 1e8 samples",
                           key, hz, 1.0 / hz, task.duration_s);
  if (task.reference == ReferenceKind::kSine) {
    // SPEC section 9: a sine has no final value, so these metrics are null.
    const char* why = "has no meaning with reference = \"sine\" (no final value to settle to or overshoot)";
    for (const MetricLimit& l : tuning.constraints)
      if (NeedsFinalValue(l.metric)) return fmt::format("tuning.constraints.{} is a limit that {}", ToString(l.metric), why);
    for (const CostTerm& t : tuning.cost)
      if (NeedsFinalValue(t.metric)) return fmt::format("tuning.cost.{} is a cost term that {}", ToString(t.metric), why);
    for (MetricKey k : pareto.objectives)
      if (NeedsFinalValue(k)) return fmt::format("pareto.objectives lists {}, which {}", ToString(k), why);
    for (const auto* list : {&pareto.constraints, &pareto.best_under})
      for (const MetricLimit& l : *list)
        if (NeedsFinalValue(l.metric))
          return fmt::format("pareto.{}.{} is a limit that {}", list == &pareto.constraints ? "constraints" : "best_under",
                             ToString(l.metric), why);
  }
  return {};
}

Arm ProblemSpec::Plant() const {
  if (arm) return Arm(arm, *robot.urdf);
  return Arm(robot);
}

Arm ProblemSpec::Nominal() const {
  if (!nominal) return Plant();
  // The controller's drives: its own keys, each unset one the plant's.
  const JointDrives d = nominal->drives.Drives(Plant().drives());
  if (nominal_arm) return Arm(nominal_arm, *nominal->urdf).WithDrives(d);
  if (arm) return Plant().WithDrives(d);
  ArmParams p = robot;  // [nominal] changes the masses and lengths; g and the model stay the plant's
  p.m = nominal->m.value_or(robot.m);
  p.l = nominal->l.value_or(robot.l);
  return Arm(p).WithDrives(d);
}

RunCase ProblemSpec::Case() const {
  RunCase c;
  c.plant = Plant();
  c.nominal = nominal_arm || nominal ? Nominal() : c.plant;  // one object: the simulator shares its workspace
  if (actuators.torque_limit_Nm)
    c.limits.max_abs = *actuators.torque_limit_Nm;
  else if (arm && arm->effort_limits().size() > 0)
    c.limits.max_abs = arm->effort_limits();  // the URDF's <limit effort> (SPEC section 11)
  c.q0 = task.q0;
  c.sim = sim;
  c.control = controller;
  switch (task.reference) {
    case ReferenceKind::kStep: c.reference = Reference::Step(task.qf); break;
    case ReferenceKind::kQuintic: c.reference = Reference::Quintic(task.q0, task.qf, *task.move_time_s); break;
    case ReferenceKind::kSine: c.reference = Reference::Sine(task.qf, *task.amplitude, *task.frequency_hz); break;
    case ReferenceKind::kCsv:
    case ReferenceKind::kLog:
      if (!csv_path) throw InputError(fmt::format("{}: [task] file: the csv reference was not loaded", source));
      c.reference = Reference::Csv(csv_path);
      break;
  }
  return c;
}

bool ProblemSpec::HasGains(ControllerKind kind) const {
  return kind == ControllerKind::kPid ? gains.pid.has_value() : gains.pid_smc.has_value();
}

ControllerGains ProblemSpec::PaperGains(ControllerKind kind) const {
  if (kind == ControllerKind::kPid) {
    if (!gains.pid) throw InputError(fmt::format("{}: [gains.pid] is missing (needed for controller pid)", source));
    return *gains.pid;
  }
  if (!gains.pid_smc)
    throw InputError(fmt::format("{}: [gains.pid-smc] is missing (needed for controller pid-smc)", source));
  return *gains.pid_smc;
}

std::string ProblemSpec::IdentityHash() const {
  toml::table t = ParseTomlText(text, source);
  t.erase("name");
  t.erase("compare");
  t.erase("pareto");
  t.erase("identify");
  t.erase("excitation");
  if (toml::table* tun = t["tuning"].as_table()) {
    tun->erase("threads");
    if (tun->empty()) t.erase("tuning");  // [tuning] with only threads says nothing more than no [tuning]
  }
  std::ostringstream os;
  os << t;  // toml++'s canonical form: keys sorted, one layout
  if (!csv_sha256.empty()) os << "\n# reference csv sha256 " << csv_sha256;  // the path itself counts too
  if (!urdf_text.empty()) os << "\n# robot urdf sha256 " << Sha256Hex(urdf_text);
  if (!nominal_urdf_text.empty()) os << "\n# nominal urdf sha256 " << Sha256Hex(nominal_urdf_text);
  if (uncertainty.draws) os << "\n# identified draws sha256 " << uncertainty.draws->sha256;
  return Sha256Hex(os.str());
}

std::vector<std::string> ProblemSpec::joint_names() const { return Plant().joint_names(); }

namespace {
// A reference CSV or a URDF file. Tune reports embed these files, so the
// bound keeps every report within what the report reader accepts
// (kMaxJsonBytes in io/json_file.h).
constexpr std::uintmax_t kMaxCsvBytes = 8u << 20;
constexpr double kMaxCsvTime = 1e5;      // s: the longest [task] duration
constexpr double kMinCsvSpacing = 1e-6;  // s: the closest two rows may be

// Where a file the problem refers to is: `file` as written, relative to the
// problem file's folder.
std::filesystem::path ReferredPath(const std::string& source, const std::string& file) {
  const std::filesystem::path rel(file);
  return rel.is_absolute() ? rel : std::filesystem::path(source).parent_path() / rel;
}

// A file the problem refers to (a reference CSV, a URDF), read whole.
std::string ReadReferredFile(const std::filesystem::path& path, const std::string& where, bool sealed = false) {
  if (sealed) throw InputError(fmt::format("{}: the file is not embedded in the report (a report carries every file its problem refers to)", where));
  // Checked the same way on every rank: the same bytes everywhere (common/input_file.h).
  std::string text = ReadInputFile(path, kMaxCsvBytes,
                                   {fmt::format("{}: no such file ({})", where, path.string()),
                                    fmt::format("{}: not a regular file", where),
                                    fmt::format("{}: larger than {} bytes", where, kMaxCsvBytes),
                                    fmt::format("{}: cannot read {}", where, path.string())});
  if (const size_t bad = FirstInvalidUtf8(text); bad != std::string::npos)
    throw InputError(fmt::format("{}: line {}: not UTF-8 text (byte {} of the file is 0x{:02X})", where,
                                 1 + std::count(text.begin(), text.begin() + static_cast<long>(bad), '\n'), bad + 1,
                                 static_cast<unsigned char>(text[bad])));
  return text;
}

// Reads the reference CSV of [task] file (or its bytes embedded in a report):
// rows "t, q1, q2" (commas and/or blanks), '#' comments and blank lines
// skipped, one optional header line of names first. Every error names the
// file and, where there is one, the line.
void LoadCsvPath(ProblemSpec* spec, bool qf_given, const std::string& bytes, const std::string& where);

void LoadCsvReference(ProblemSpec* spec, bool qf_given, const std::optional<std::string>& embedded, bool sealed) {
  const std::filesystem::path rel(*spec->task.file);
  const std::filesystem::path path = ReferredPath(spec->source, *spec->task.file);
  const std::string where = fmt::format("{}: [task] file = \"{}\"", spec->source, rel.string().substr(0, 200));
  LoadCsvPath(spec, qf_given, embedded ? *embedded : ReadReferredFile(path, where, sealed), where);
}

// [task] reference = "log" (SPEC section 16): the log's q(t), from its first
// sample's time, becomes the csv path's rows "t, q1, ..., qN" (17 digits,
// which read back to the same doubles), and then the path is the csv
// reference's in everything: the spline, qf, the limits. Tune reports embed
// those rows (a report carries its reference, not the robot's bag).
void LoadLogReference(ProblemSpec* spec, bool qf_given, const std::optional<std::string>& embedded, bool sealed) {
  const std::string where = fmt::format("{}: [task] log = \"{}\"", spec->source, spec->task.log->substr(0, 200));
  if (embedded) return LoadCsvPath(spec, qf_given, *embedded, where);
  if (sealed) throw InputError(fmt::format("{}: the log's path is not embedded in the report", where));
  const std::filesystem::path path = ReferredPath(spec->source, *spec->task.log);
  ident::RobotLog log;
  try {
    log = ident::ReadRobotLog(path, spec->joint_names(), spec->task.log_topic.value_or(ident::kDefaultLogTopic));
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", where, e.what()));
  }
  std::string text = "t";
  for (int j = 1; j <= log.q.cols(); ++j) text += fmt::format(",q{}", j);
  text += '\n';
  for (long k = 0; k < log.samples(); ++k) {
    text += fmt::format("{:.17g}", log.t[k] - log.t[0]);
    for (int j = 0; j < log.q.cols(); ++j) text += fmt::format(",{:.17g}", log.q(k, j));
    text += '\n';
    if (text.size() > kMaxCsvBytes)
      throw InputError(fmt::format("{}: the path of its first {} samples is already over {} bytes as text, the most a "
                                   "reference holds (tune reports embed it): use a shorter log",
                                   where, k + 1, kMaxCsvBytes));
  }
  LoadCsvPath(spec, qf_given, text, where);
}

// A reference CSV line's fields, from its first non-blank character `first`:
// separated by commas or semicolons (each one separator, so an empty field
// is an error naming the line), or else by blanks.
std::vector<std::string> CsvFields(const std::string& line, size_t first, const std::string& where, long line_no) {
  std::vector<std::string> fields;
  const std::string rest = line.substr(first);
  if (rest.find_first_of(",;") != std::string::npos) {
    size_t start = 0;
    for (int k = 1;; ++k) {
      const size_t sep = rest.find_first_of(",;", start);
      std::string f = rest.substr(start, sep == std::string::npos ? std::string::npos : sep - start);
      const size_t a = f.find_first_not_of(" \t"), b = f.find_last_not_of(" \t");
      f = a == std::string::npos ? std::string() : f.substr(a, b - a + 1);
      if (f.empty())
        throw InputError(fmt::format("{}: line {}: field {} is empty (a trailing or doubled separator?): \"{}\"", where,
                                     line_no, k, line.substr(0, 80)));
      fields.push_back(f);
      if (sep == std::string::npos) break;
      start = sep + 1;
    }
  } else {
    std::string flat = rest;
    for (char& ch : flat)
      if (ch == '\t') ch = ' ';
    std::istringstream fs(flat);
    for (std::string f; fs >> f;) fields.push_back(f);
  }
  return fields;
}

// The rows of a csv path, `where` naming them in errors.
void LoadCsvPath(ProblemSpec* spec, bool qf_given, const std::string& bytes, const std::string& where) {
  const int nj = spec->joints();
  // t, q1..qN; or, after a header that names 3 N + 1 columns, t, q, dq,
  // ddq (the trajectory armtune excite writes; q alone is read).
  size_t cols = static_cast<size_t>(nj) + 1;
  const std::string names = nj == 2 ? "t, q1, q2" : fmt::format("t, q1, ..., q{}", nj);
  std::vector<double> t;
  std::vector<JVec> q;
  std::istringstream lines(bytes);
  std::string line;
  long line_no = 0;
  bool seen_row = false;
  while (std::getline(lines, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    if (line.find('\0') != std::string::npos)
      throw InputError(fmt::format("{}: line {}: holds a NUL byte; a reference CSV is text", where, line_no));
    const std::vector<std::string> fields = CsvFields(line, first, where, line_no);
    std::vector<double> v;
    bool numeric = true, any_numeric = false;
    for (const std::string& f : fields) {
      char* end = nullptr;
      const double x = std::strtod(f.c_str(), &end);
      const bool ok = end && *end == '\0' && end != f.c_str();
      numeric = numeric && ok && std::isfinite(x);
      any_numeric = any_numeric || ok;
      v.push_back(x);
    }
    if (!seen_row && !any_numeric) {  // a header of column names
      seen_row = true;
      if (fields.size() == 3 * static_cast<size_t>(nj) + 1) cols = fields.size();
      if (fields.size() != cols)
        throw InputError(fmt::format("{}: line {}: the header has {} columns; expected {} ({}), or {} (t, then q, dq and "
                                     "ddq of each joint, as armtune excite writes)",
                                     where, line_no, fields.size(), cols, names, 3 * nj + 1));
      continue;
    }
    seen_row = true;
    if (fields.size() != cols)
      throw InputError(fmt::format("{}: line {}: {} columns; expected {} (t [s], then q [rad] of each of the N = {} joints: {})", where, line_no,
                                   fields.size(), cols, nj, names));
    if (!numeric) throw InputError(fmt::format("{}: line {}: not a row of {} finite numbers: \"{}\"", where, line_no, cols, line.substr(0, 80)));
    if (t.empty() && v[0] != 0.0) throw InputError(fmt::format("{}: line {}: the first row has t = {}; it must start at t = 0", where, line_no, v[0]));
    if (!t.empty() && !(v[0] > t.back()))
      throw InputError(fmt::format("{}: line {}: t = {} is not greater than the previous row's t = {}; t must increase strictly", where, line_no, v[0], t.back()));
    if (v[0] > kMaxCsvTime)
      throw InputError(fmt::format("{}: line {}: t = {} s is beyond the longest horizon armtune runs ({:g} s)", where, line_no,
                                   v[0], kMaxCsvTime));
    if (!t.empty() && v[0] - t.back() < kMinCsvSpacing)
      throw InputError(fmt::format("{}: line {}: t = {} is only {:.3g} s after the previous row; rows must be at least {:g} s "
                                   "apart (closer rows make the spline's accelerations more than the integrator can resolve)",
                                   where, line_no, v[0], v[0] - t.back(), kMinCsvSpacing));
    if (t.size() >= 1'000'000) throw InputError(fmt::format("{}: line {}: more than 1e6 rows", where, line_no));
    t.push_back(v[0]);
    q.push_back(Eigen::Map<const Eigen::VectorXd>(v.data() + 1, nj));
  }
  if (t.size() < 2) throw InputError(fmt::format("{}: {} data rows; a path needs at least 2 (t = 0 and a later time)", where, t.size()));
  const JVec last = q.back();
  if (!qf_given) spec->task.qf = last;
  if (spec->task.qf.size() != last.size() || (spec->task.qf - last).cwiseAbs().maxCoeff() > 1e-9)
    throw InputError(fmt::format("{}: the last row holds q = [{}] but [task] qf = [{}]; qf of a csv reference is its last row "
                                 "(omit qf or make them equal)", where, fmt::join(last, ", "), fmt::join(spec->task.qf, ", ")));
  spec->csv_path = std::make_shared<const CubicSplinePath>(std::move(t), std::move(q));
  spec->csv_sha256 = Sha256Hex(bytes);
  spec->csv_text = bytes;
}


// [robot] urdf (and [nominal] urdf): reads and builds the chains.
void LoadUrdfArms(ProblemSpec* spec, const ProblemAttachments& files) {
  auto load = [&](const std::string& file, const char* section, const std::optional<std::string>& embedded,
                  std::string* text) {
    const std::filesystem::path path = ReferredPath(spec->source, file);
    const std::string where = fmt::format("{}: [{}] urdf = \"{}\"", spec->source, section, file.substr(0, 200));
    *text = embedded ? *embedded : ReadReferredFile(path, where, files.sealed);
    try {
      return std::make_shared<const ChainArm>(
          ChainArm::FromText(*text, path.lexically_normal().string(), *spec->robot.base, *spec->robot.tip, spec->robot.g));
    } catch (const InputError& e) {
      throw InputError(fmt::format("{} (from {})", e.what(), where));
    }
  };
  spec->arm = load(*spec->robot.urdf, "robot", files.robot_urdf, &spec->urdf_text);

  if (spec->nominal && spec->nominal->urdf)
    spec->nominal_arm = load(*spec->nominal->urdf, "nominal", files.nominal_urdf, &spec->nominal_urdf_text);
  if (spec->nominal_arm && spec->nominal_arm->joints() != spec->arm->joints())
    throw InputError(fmt::format("{}: [nominal] urdf: its chain has {} joints, the robot's has N = {}", spec->source,
                                 spec->nominal_arm->joints(), spec->arm->joints()));
}

// [uncertainty] identified (SPEC section 14): the consistent fit's
// coordinates and covariance from an identification report (or the
// canonical extract of them a report embeds), checked against the arm.
void LoadIdentifiedDraws(ProblemSpec* spec, const ProblemAttachments& files) {
  const std::string& file = *spec->uncertainty.identified;
  const std::string where = fmt::format("{}: [uncertainty] identified = \"{}\"", spec->source, file.substr(0, 200));
  auto fail = [&](const std::string& what) { throw InputError(fmt::format("{}: {}", where, what)); };
  if (!spec->arm)
    fail("an identified arm's draws need a URDF arm ([robot] urdf); the built-in arm is identified through its URDF twin, "
         "problems/set2-urdf.toml");
  const std::string text =
      files.identified_draws ? *files.identified_draws : ReadReferredFile(ReferredPath(spec->source, file), where, files.sealed);
  const nlohmann::json j = ParseJsonStrict(text, where);
  if (!j.is_object() || !j.contains("kind") || j["kind"] != "identification")
    fail("not an identification report (report.json of armtune identify, \"kind\": \"identification\")");
  const std::vector<std::string> joints = spec->arm->joint_names();
  const nlohmann::json* names = j.contains("urdf") && j["urdf"].is_object() && j["urdf"].contains("joint_names")
                                    ? &j["urdf"]["joint_names"]
                                    : nullptr;
  if (!names || !names->is_array() || !std::all_of(names->begin(), names->end(), [](const auto& v) { return v.is_string(); }))
    fail("the report names no joints (urdf.joint_names)");
  if (names->get<std::vector<std::string>>() != joints)
    fail(fmt::format("the report identified the joints [{}]; this problem's arm has [{}]",
                     fmt::join(names->get<std::vector<std::string>>(), ", "), fmt::join(joints, ", ")));
  if (!j.contains("consistent") || !j["consistent"].is_object())
    fail("the report has no physically consistent fit (identify ran in a build without Ceres)");
  const nlohmann::json& c = j["consistent"];
  const long p = 13L * static_cast<long>(joints.size());
  auto numbers = [&](const nlohmann::json& v, const char* key) {
    if (!v.is_array() || static_cast<long>(v.size()) != p ||
        !std::all_of(v.begin(), v.end(), [](const auto& x) { return x.is_number() && std::isfinite(x.template get<double>()); }))
      fail(fmt::format("consistent.{}: expected {} finite numbers (13 per joint)", key, p));
    Eigen::VectorXd out(p);
    for (long i = 0; i < p; ++i) out[i] = v[static_cast<size_t>(i)].get<double>();
    return out;
  };
  if (!c.contains("theta") || !c.contains("theta_covariance"))
    fail("the report's consistent fit states no coordinates and covariance (consistent.theta, theta_covariance; a report "
         "of an older armtune: identify again)");
  if (c["theta_covariance"].is_null()) fail("the consistent fit has no covariance (its Gram matrix was singular)");
  auto draws = std::make_shared<IdentifiedDraws>();
  draws->theta = numbers(c["theta"], "theta");
  const nlohmann::json& cj = c["theta_covariance"];
  if (!cj.is_array() || static_cast<long>(cj.size()) != p) fail(fmt::format("consistent.theta_covariance: expected {} rows", p));
  Eigen::MatrixXd cov(p, p);
  for (long r = 0; r < p; ++r) cov.row(r) = numbers(cj[static_cast<size_t>(r)], "theta_covariance rows").transpose();
  // Symmetric up to the rounding of its inversion; the factor reads the
  // lower triangle.
  for (long r = 0; r < p; ++r)
    for (long k = 0; k < r; ++k)
      if (!(std::abs(cov(r, k) - cov(k, r)) <= 1e-8 * std::sqrt(std::abs(cov(r, r) * cov(k, k)))))
        fail(fmt::format("consistent.theta_covariance is not symmetric (entries {0},{1} and {1},{0})", r, k));
  if (!ident::Cholesky(cov, &draws->factor)) fail("consistent.theta_covariance is not positive definite");
  // What reports embed and hash: only what the draws read.
  const nlohmann::json canonical = {{"kind", "identification"},
                                    {"urdf", {{"joint_names", joints}}},
                                    {"consistent", {{"theta", c["theta"]}, {"theta_covariance", cj}}}};
  draws->text = canonical.dump();
  draws->sha256 = Sha256Hex(draws->text);
  spec->uncertainty.draws = std::move(draws);
}

// Throws the URDF chain's joint-limit error if [robot] names a URDF chain
// of more than kMaxJoints joints; does nothing otherwise (whatever else is
// wrong is reported by the caller's own error).
void BlameJointLimit(const toml::table& table, const std::string& source, const ProblemAttachments& files) {
  const auto urdf = table.at_path("robot.urdf").value<std::string>();
  const auto base = table.at_path("robot.base").value<std::string>();
  const auto tip = table.at_path("robot.tip").value<std::string>();
  if (!urdf || !base || !tip || urdf->empty()) return;
  std::string text;
  try {
    text = files.robot_urdf ? *files.robot_urdf : ReadReferredFile(ReferredPath(source, *urdf), source, files.sealed);
  } catch (const InputError&) {
    return;
  }
  const int n = ChainArm::CountJoints(text, *base, *tip);
  if (n > kMaxJoints)
    throw InputError(fmt::format("{}: [robot] urdf = \"{}\": the chain from '{}' to '{}' has {} joints; armtune handles arms of "
                                 "at most {} joints",
                                 source, urdf->substr(0, 200), base->substr(0, 200), tip->substr(0, 200), n, kMaxJoints));
}

// Every per-joint array of the problem has N entries (a scalar k_sal or
// sigma is repeated to N first). Errors point at the key's line.
void FitJointCounts(ProblemSpec* spec, const toml::table& table) {
  const int n = spec->joints();
  auto fail = [&](const char* section, const std::string& sentence) {
    const toml::table* sub = table.at_path(section).as_table();
    toml_archive::FailValidation(toml_archive::Where{spec->source, fmt::format("[{}] ", section)}, sub ? *sub : table,
                                 sentence);
  };
  auto check = [&](const char* section, const char* key, const JVec& v) {
    if (v.size() != n)
      fail(section, fmt::format("{} has {} entr{}; the arm has N = {} joint{}, so it needs {}", key, v.size(),
                                v.size() == 1 ? "y" : "ies", n, n == 1 ? "" : "s", n));
  };
  check("task", "q0", spec->task.q0);
  if (table.at_path("task.qf").node() ||
      (spec->task.reference != ReferenceKind::kCsv && spec->task.reference != ReferenceKind::kLog))
    check("task", "qf", spec->task.qf);
  if (spec->task.amplitude) check("task", "amplitude", *spec->task.amplitude);
  if (spec->task.frequency_hz) check("task", "frequency", *spec->task.frequency_hz);
  if (spec->actuators.torque_limit_Nm) check("actuators", "torque_limit", *spec->actuators.torque_limit_Nm);
  for (auto [key, v] : {std::pair{"armature", &spec->robot.armature}, std::pair{"damping", &spec->robot.damping},
                        std::pair{"friction", &spec->robot.friction}})
    if (*v) check("robot", key, **v);
  if (spec->nominal)
    for (auto [key, v] : {std::pair{"armature", &spec->nominal->drives.armature},
                          std::pair{"damping", &spec->nominal->drives.damping},
                          std::pair{"friction", &spec->nominal->drives.friction}})
      if (*v) check("nominal", key, **v);
  if (spec->controller.integral_limit) check("controller", "integral_limit", *spec->controller.integral_limit);
  if (spec->compare.torque_limit) check("compare", "torque_limit", *spec->compare.torque_limit);
  if (spec->gains.pid)
    if (std::string e = spec->gains.pid->CheckJoints(n); !e.empty()) fail("gains.pid", e);
  if (spec->gains.pid_smc) {
    spec->gains.pid_smc->Broadcast(n);
    if (std::string e = spec->gains.pid_smc->CheckJoints(n); !e.empty()) fail("gains.pid-smc", e);
  }
}
}  // namespace

ProblemSpec ParseProblem(std::string_view text, std::string_view source, const ProblemAttachments& files) {
  ProblemSpec spec;
  spec.source = std::string(source);
  spec.stem = std::filesystem::path(spec.source).stem().string();
  spec.text = std::string(text);
  const toml::table table = ParseTomlText(text, source);
  // A URDF replaces m, l and model (SPEC section 10).
  for (const char* section : {"robot", "nominal"})
    if (const toml::table* sub = table[section].as_table(); sub && sub->get("urdf"))
      for (const char* key : {"m", "l", "model"})
        if (const toml::node* n = sub->get(key))
          toml_archive::Fail(toml_archive::Where{spec.source, fmt::format("[{}] ", section)}, n, *sub, key,
                             "is not read with urdf (the URDF file gives the arm's masses, geometry and dynamics)");
  try {
    ReadToml(text, source, static_cast<ProblemConfig*>(&spec));
  } catch (const InputError&) {
    // An arm of more joints than armtune handles fails first on its per-joint
    // arrays (q0 has 8 entries): blame the arm, not the array.
    BlameJointLimit(table, spec.source, files);
    throw;
  }
  if (spec.robot.urdf) LoadUrdfArms(&spec, files);
  FitJointCounts(&spec, table);
  // [robot] armature, damping, friction, friction_velocity replace a URDF's values (their lengths are checked).
  const ArmParams& r = spec.robot;
  if (spec.arm && (r.armature || r.damping || r.friction || r.friction_velocity))
    spec.arm = std::make_shared<const ChainArm>(spec.arm->WithDrives(r.Drives(spec.arm->drives())));
  if (spec.task.reference == ReferenceKind::kCsv)
    LoadCsvReference(&spec, table.at_path("task.qf").node() != nullptr, files.reference_csv, files.sealed);
  if (spec.task.reference == ReferenceKind::kLog)
    LoadLogReference(&spec, table.at_path("task.qf").node() != nullptr, files.reference_csv, files.sealed);
  if (spec.uncertainty.identified) LoadIdentifiedDraws(&spec, files);
  return spec;
}

ProblemSpec LoadPaperSet(int n, const std::vector<std::filesystem::path>& roots, std::string_view who) {
  std::vector<std::filesystem::path> dirs{"."};
  if (const char* env = std::getenv("ARMTUNE_DATA_DIR"); env && *env) dirs.emplace_back(env);
  for (const auto& r : roots) dirs.push_back(r / "share" / "armtune");
  const std::string rel = fmt::format("problems/set{}.toml", n);
  std::vector<std::string> looked;
  for (const auto& dir : dirs) {
    const std::filesystem::path p = dir == "." ? std::filesystem::path(rel) : dir / rel;  // reports name it as given
    if (InputFileExists(p)) return LoadProblemFile(p);
    looked.push_back((dir / "problems").string());
  }
  throw InputError(fmt::format("{}: no problem file {} (looked in {})", who, rel, fmt::join(looked, ", ")));
}

ProblemSpec LoadProblemFile(const std::filesystem::path& path) {
  if (FirstInvalidUtf8(path.string()) != std::string::npos)
    throw InputError(fmt::format("{}: the problem file's name is not UTF-8; rename it", path.string()));
  if (path.string().size() > 4096) throw InputError(fmt::format("{}...: no such problem file (name too long)", path.string().substr(0, 200)));
  // Read on rank 0 under MPI, parsed on every rank from the same bytes.
  const std::string text =
      ReadInputFile(path, kMaxProblemBytes,
                    {fmt::format("{}: no such problem file", path.string()),
                     fmt::format("{}: not a regular file (a problem file is a TOML text file)", path.string()),
                     fmt::format("{}: larger than {} bytes; not a problem file", path.string(), kMaxProblemBytes),
                     fmt::format("{}: cannot open problem file", path.string())});
  return ParseProblem(text, path.string());
}

std::string DumpResolvedProblem(const ProblemSpec& spec, bool identification) {
  ProblemConfig c = spec;
  if (!identification) {
    const toml::table t = ParseTomlText(spec.text, spec.source);
    c.write_identification = t.contains("identify") || t.contains("excitation");
  }
  return fmt::format("# Resolved from {} (every key written out, defaults filled in).\n", spec.source) + WriteToml(c);
}

}  // namespace armtune

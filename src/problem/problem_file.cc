#include "problem/problem_file.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "common/error.h"
#include "io/sha256.h"
#include "io/toml_archive.h"

namespace armtune {

namespace {
constexpr std::uintmax_t kMaxProblemBytes = 1 << 20;  // a problem file is a page of text

std::string CheckPositive(const char* key, const Vec2& v, const char* unit) {
  for (int i = 0; i < 2; ++i)
    if (!std::isfinite(v[i]) || v[i] <= 0) return fmt::format("{}[{}] = {} must be finite and > 0 {}", key, i + 1, v[i], unit);
  return {};
}
}  // namespace

std::string TaskSpec::Validate() const {
  if (!std::isfinite(duration_s) || duration_s <= 0 || duration_s > 1e5)
    return fmt::format("duration = {} must lie in (0, 1e5] s", duration_s);
  return {};
}

std::string NominalArm::Validate() const {
  if (std::string e = CheckPositive("m", m, "kg"); !e.empty()) return e;
  return CheckPositive("l", l, "m");
}

std::string ActuatorSpec::Validate() const {
  return torque_limit_Nm ? CheckPositive("torque_limit", *torque_limit_Nm, "N m") : std::string();
}

std::string ProblemConfig::Validate() const {
  // [simulation]'s rules involve the horizon of [task]; they were checked with
  // the section if the file has one, and are checked here for the defaults.
  if (std::string e = sim.Validate(); !e.empty()) return "simulation." + e;
  return {};
}

RunCase ProblemSpec::Case() const {
  RunCase c;
  c.plant = robot;
  c.nominal = robot;  // [nominal] changes the masses and lengths; g and the model stay the plant's
  if (nominal) {
    c.nominal.m = nominal->m;
    c.nominal.l = nominal->l;
  }
  if (actuators.torque_limit_Nm) c.limits.max_abs = *actuators.torque_limit_Nm;
  c.q0 = task.q0;
  c.qf = task.qf;
  c.sim = sim;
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
  if (toml::table* tun = t["tuning"].as_table()) {
    tun->erase("threads");
    if (tun->empty()) t.erase("tuning");  // [tuning] with only threads says nothing more than no [tuning]
  }
  std::ostringstream os;
  os << t;  // toml++'s canonical form: keys sorted, one layout
  return Sha256Hex(os.str());
}

ProblemSpec ParseProblem(std::string_view text, std::string_view source) {
  ProblemSpec spec;
  spec.source = std::string(source);
  spec.stem = std::filesystem::path(spec.source).stem().string();
  spec.text = std::string(text);
  ReadToml(text, source, static_cast<ProblemConfig*>(&spec));
  return spec;
}

ProblemSpec LoadProblemFile(const std::filesystem::path& path) {
  if (path.string().size() > 4096) throw InputError(fmt::format("{}...: no such problem file (name too long)", path.string().substr(0, 200)));
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw InputError(fmt::format("{}: no such problem file", path.string()));
  if (!std::filesystem::is_regular_file(status))
    throw InputError(fmt::format("{}: not a regular file (a problem file is a TOML text file)", path.string()));
  if (std::filesystem::file_size(path, ec) > kMaxProblemBytes)
    throw InputError(fmt::format("{}: larger than {} bytes; not a problem file", path.string(), kMaxProblemBytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open problem file", path.string()));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseProblem(ss.str(), path.string());
}

std::string DumpResolvedProblem(const ProblemSpec& spec) {
  return fmt::format("# Resolved from {} (every key written out, defaults filled in).\n", spec.source) +
         WriteToml(static_cast<const ProblemConfig&>(spec));
}

}  // namespace armtune

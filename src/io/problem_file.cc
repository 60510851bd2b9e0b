#include "io/problem_file.h"

#include <cmath>
#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "common/error.h"
#include "io/angle_expr.h"

namespace armtune {
namespace {

// Edit distance, to suggest the key a misspelled one was meant to be.
size_t Distance(std::string_view a, std::string_view b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

// Strict view of one TOML table. The constructor rejects any key not in
// `allowed` (before a required key is reported missing, so a misspelling gets
// the did-you-mean message); each Get* then reads one key.
class Reader {
 public:
  Reader(const toml::table& t, std::string where, std::string_view file,
         std::initializer_list<std::string_view> allowed)
      : t_(t), where_(std::move(where)), file_(file) {
    for (std::string_view k : allowed) known_.insert(std::string(k));
    for (auto&& [k, v] : t_) {
      const std::string key(k.str());
      if (known_.count(key)) continue;
      std::string hint;
      size_t best = 3;
      for (const auto& cand : known_)
        if (size_t d = Distance(key, cand); d < best) best = d, hint = cand;
      Fail(&v, key, hint.empty() ? "unknown key" : fmt::format("unknown key (did you mean '{}'?)", hint));
    }
  }

  [[noreturn]] void Fail(const toml::node* n, std::string_view key, std::string_view msg) const {
    const auto line = n ? n->source().begin.line : t_.source().begin.line;
    throw InputError(fmt::format("{}:{}: {}{}: {}", file_, line, where_, key, msg));
  }

  const toml::node* Take(std::string_view key, bool required) {
    const toml::node* n = t_.get(key);
    if (!n && required) Fail(nullptr, key, "is required but missing");
    return n;
  }

  static std::optional<double> Number(const toml::node& n) {
    if (n.is_integer()) return static_cast<double>(n.as_integer()->get());
    if (n.is_floating_point()) return n.as_floating_point()->get();
    return std::nullopt;
  }

  static std::string Show(const toml::node& n) {
    std::ostringstream os;
    n.visit([&](auto&& v) { os << v; });
    std::string s = os.str();
    return s.size() > 40 ? s.substr(0, 40) + "..." : s;
  }

  double GetNumber(std::string_view key, std::optional<double> def, std::string_view rule,
                   bool (*ok)(double)) {
    const toml::node* n = Take(key, !def.has_value());
    if (!n) return *def;
    const auto v = Number(*n);
    if (!v || !std::isfinite(*v) || !ok(*v))
      Fail(n, key, fmt::format("expected a finite number {}, got {}", rule, Show(*n)));
    return *v;
  }

  // A number, or (angles=true) also a string such as "pi/2".
  std::optional<double> Element(const toml::node& n, bool angles, std::string* why) {
    if (auto v = Number(n)) return v;
    if (angles && n.is_string()) return ParseAngleExpr(n.as_string()->get(), why);
    return std::nullopt;
  }

  // An array of exactly two values; with scalar_ok a single value means both.
  std::optional<Vec2> GetVec2(std::string_view key, bool required, std::string_view rule,
                              bool (*ok)(double), bool angles = false, bool scalar_ok = false,
                              bool* was_scalar = nullptr) {
    const toml::node* n = Take(key, required);
    if (!n) return std::nullopt;
    const std::string expect =
        fmt::format("expected {}{} {}{}", scalar_ok ? "a number or " : "",
                    "an array of 2 numbers", rule,
                    angles ? " (a number or an angle string such as \"pi/2\")" : "");
    std::string why;
    if (scalar_ok && !n->is_array()) {
      const auto v = Element(*n, angles, &why);
      if (!v || !std::isfinite(*v) || !ok(*v)) Fail(n, key, fmt::format("{}, got {}", expect, Show(*n)));
      if (was_scalar) *was_scalar = true;
      return Vec2(*v, *v);
    }
    const toml::array* a = n->as_array();
    if (!a || a->size() != 2)
      Fail(n, key, fmt::format("{}, got {}", expect, Show(*n)));
    Vec2 out;
    for (int i = 0; i < 2; ++i) {
      const auto v = Element(*a->get(static_cast<size_t>(i)), angles, &why);
      if (!v || !std::isfinite(*v) || !ok(*v))
        Fail(n, key, fmt::format("{}; element {} is {}{}", expect, i + 1,
                                 Show(*a->get(static_cast<size_t>(i))),
                                 why.empty() ? "" : " (" + why + ")"));
      out[i] = *v;
    }
    if (was_scalar) *was_scalar = false;
    return out;
  }

  std::optional<bool> GetBool(std::string_view key) {
    const toml::node* n = Take(key, false);
    if (!n) return std::nullopt;
    if (!n->is_boolean()) Fail(n, key, fmt::format("expected true or false, got {}", Show(*n)));
    return n->as_boolean()->get();
  }

  std::optional<std::string> GetString(std::string_view key, bool required) {
    const toml::node* n = Take(key, required);
    if (!n) return std::nullopt;
    if (!n->is_string()) Fail(n, key, fmt::format("expected a string, got {}", Show(*n)));
    return n->as_string()->get();
  }

  const toml::table* GetTable(std::string_view key, bool required) {
    const toml::node* n = Take(key, required);
    if (!n) return nullptr;
    if (!n->is_table()) Fail(n, key, "expected a table");
    return n->as_table();
  }

 private:
  const toml::table& t_;
  std::string where_;
  std::string_view file_;
  std::set<std::string> known_;
};

bool Positive(double v) { return v > 0; }
bool NonNegative(double v) { return v >= 0; }
bool Any(double) { return true; }
bool OpenUnit(double v) { return v > 0 && v < 1; }
bool Sigma(double v) { return v > 0 && v <= 1; }
bool AtLeast100(double v) { return v >= 100 && v <= 1e12; }

ArmParams ReadArm(Reader& r, bool with_model) {
  ArmParams p;
  p.m = *r.GetVec2("m", true, "> 0 (kg)", Positive);
  p.l = *r.GetVec2("l", true, "> 0 (m)", Positive);
  if (with_model) {
    p.g = r.GetNumber("g", 9.81, ">= 0 (m/s^2)", NonNegative);
    const toml::node* n = r.Take("model", false);
    if (n) {
      if (!n->is_string() || !ParseDynamicsModel(n->as_string()->get(), &p.model))
        r.Fail(n, "model", fmt::format("expected \"lagrange\" or \"paper-printed\", got {}", Reader::Show(*n)));
    }
  }
  return p;
}

PidGains ReadPid(Reader& r) {
  PidGains g;
  g.kp = *r.GetVec2("kp", true, ">= 0", NonNegative);
  g.kd = *r.GetVec2("kd", true, ">= 0", NonNegative);
  g.ki = *r.GetVec2("ki", true, ">= 0", NonNegative);
  return g;
}

bool Whole(double v) { return v == std::floor(v) && v >= 0 && v <= 9.007199254740992e15; }
bool AboveOne(double v) { return v > 1; }

// cost = { metric = weight, ... } / constraints = { metric = limit or "<r>x", ... }
void ReadMetricTable(Reader& parent, const toml::table& t, std::string_view key, bool constraints,
                     TuningSpec* out) {
  if (constraints) out->constraints.clear(); else out->cost.clear();
  for (auto&& [k, v] : t) {
    const std::string name(k.str());
    MetricKey metric;
    if (!ParseMetricKey(name, &metric)) {
      std::string all;
      for (MetricKey m : AllMetricKeys()) all += (all.empty() ? "" : ", ") + std::string(ToString(m));
      parent.Fail(&v, fmt::format("{}.{}", key, name), "unknown metric (expected one of " + all + ")");
    }
    const auto num = Reader::Number(v);
    if (!constraints) {
      if (!num || !std::isfinite(*num) || *num < 0)
        parent.Fail(&v, fmt::format("{}.{}", key, name), fmt::format("expected a weight >= 0, got {}", Reader::Show(v)));
      out->cost.push_back({metric, *num});
      continue;
    }
    MetricLimit lim{metric, 0, false};
    if (num) {
      lim.value = *num;
    } else if (v.is_string()) {
      const std::string s = v.as_string()->get();
      char* end = nullptr;
      lim.value = s.empty() || s.back() != 'x' ? -1 : std::strtod(s.c_str(), &end);
      lim.relative = true;
      if (end != s.c_str() + s.size() - 1) lim.value = -1;
    }
    if (!(std::isfinite(lim.value) && lim.value > 0))
      parent.Fail(&v, fmt::format("{}.{}", key, name),
                  fmt::format("expected an absolute limit > 0 or a ratio to the reference gains such as \"1.0x\", got {}",
                              Reader::Show(v)));
    out->constraints.push_back(lim);
  }
  // One canonical order (that of MetricKey), whatever the file's order.
  std::sort(out->cost.begin(), out->cost.end(), [](auto& a, auto& b) { return a.metric < b.metric; });
  std::sort(out->constraints.begin(), out->constraints.end(), [](auto& a, auto& b) { return a.metric < b.metric; });
}

void ReadTuning(const toml::table& t, std::string_view source, TuningSpec* out) {
  Reader r(t, "[tuning] ", source,
           {"cost", "constraints", "optimizer", "max_evals", "seed", "threads", "restarts", "log_scale",
            "per_joint_smc", "bound_factor", "max_rhs_evals", "bounds"});
  if (const toml::table* c = r.GetTable("cost", false)) {
    ReadMetricTable(r, *c, "cost", false, out);
    if (out->cost.empty()) r.Fail(c, "cost", "expected at least one metric = weight");
  }
  if (const toml::table* c = r.GetTable("constraints", false)) ReadMetricTable(r, *c, "constraints", true, out);
  if (auto s = r.GetString("optimizer", false)) out->optimizer = *s;
  out->max_evals = static_cast<long>(r.GetNumber("max_evals", 0, "(a whole number >= 0)", Whole));
  out->seed = static_cast<std::uint64_t>(r.GetNumber("seed", 1, "(a whole number >= 0)", Whole));
  out->threads = static_cast<int>(r.GetNumber("threads", 0, "(a whole number >= 0; 0 = all cores)", Whole));
  out->restarts = static_cast<int>(r.GetNumber("restarts", 0, "(a whole number >= 0)", Whole));
  if (auto b = r.GetBool("log_scale")) out->log_scale = *b;
  if (auto b = r.GetBool("per_joint_smc")) out->per_joint_smc = *b;
  out->bound_factor = r.GetNumber("bound_factor", 10.0, "> 1", AboveOne);
  out->max_rhs_evals = static_cast<long>(r.GetNumber("max_rhs_evals", 200000, "between 100 and 1e12", AtLeast100));
  if (const toml::table* b = r.GetTable("bounds", false)) {
    for (auto&& [k, v] : *b) {
      const toml::array* a = v.as_array();
      std::optional<double> lo, hi;
      if (a && a->size() == 2) lo = Reader::Number(*a->get(0)), hi = Reader::Number(*a->get(1));
      if (!lo || !hi) r.Fail(&v, "bounds." + std::string(k.str()), fmt::format("expected [lower, upper], got {}", Reader::Show(v)));
      out->bounds[std::string(k.str())] = {*lo, *hi};
    }
  }
}

bool Fraction(double v) { return v >= 0 && v < 1; }
bool PositiveWhole(double v) { return Whole(v) && v >= 1 && v <= 1e6; }

void ReadCompare(const toml::table& t, std::string_view source, CompareSpec* out) {
  Reader r(t, "[compare] ", source,
           {"scenarios", "sample_rates_hz", "torque_limit", "torque_limit_ratio", "draws", "mass_tolerance",
            "length_tolerance", "payload_max", "seed", "noise_q", "noise_dq", "noise_rate_hz", "threads"});
  if (const toml::node* n = r.Take("scenarios", false)) {
    const toml::array* a = n->as_array();
    if (!a || a->empty()) r.Fail(n, "scenarios", "expected a non-empty array of scenario names");
    out->scenarios.clear();
    for (const toml::node& e : *a) {
      const auto& names = CompareScenarioNames();
      if (!e.is_string() || std::find(names.begin(), names.end(), e.as_string()->get()) == names.end())
        r.Fail(&e, "scenarios", fmt::format("expected names from {}, got {}", fmt::join(names, ", "), Reader::Show(e)));
      out->scenarios.push_back(e.as_string()->get());
    }
  }
  if (const toml::node* n = r.Take("sample_rates_hz", false)) {
    const toml::array* a = n->as_array();
    if (!a || a->empty()) r.Fail(n, "sample_rates_hz", "expected a non-empty array of rates > 0 Hz");
    out->sample_rates_hz.clear();
    for (const toml::node& e : *a) {
      const auto v = Reader::Number(e);
      if (!v || !(*v > 0) || !std::isfinite(*v)) r.Fail(&e, "sample_rates_hz", "expected rates > 0 Hz");
      out->sample_rates_hz.push_back(*v);
    }
  }
  out->torque_limit = r.GetVec2("torque_limit", false, "> 0 (N m)", Positive);
  out->torque_limit_ratio = r.GetNumber("torque_limit_ratio", 0.8, "> 0", Positive);
  out->draws = static_cast<int>(r.GetNumber("draws", 200, "(a whole number >= 1)", PositiveWhole));
  out->mass_tolerance = r.GetNumber("mass_tolerance", 0.2, "in [0, 1)", Fraction);
  out->length_tolerance = r.GetNumber("length_tolerance", 0.2, "in [0, 1)", Fraction);
  if (r.Take("payload_max", false)) out->payload_max = r.GetNumber("payload_max", 0.0, ">= 0 (kg)", NonNegative);
  out->seed = static_cast<std::uint64_t>(r.GetNumber("seed", 1, "(a whole number >= 0)", Whole));
  out->noise_q = r.GetNumber("noise_q", 1e-3, ">= 0 (rad)", NonNegative);
  out->noise_dq = r.GetNumber("noise_dq", 1e-2, ">= 0 (rad/s)", NonNegative);
  out->noise_rate_hz = r.GetNumber("noise_rate_hz", 1000, "> 0 (Hz)", Positive);
  out->threads = static_cast<int>(r.GetNumber("threads", 0, "(a whole number >= 0; 0 = all cores)", Whole));
}

void ReadPareto(const toml::table& t, std::string_view source, ParetoSpec* out) {
  Reader r(t, "[pareto] ", source,
           {"objectives", "algorithm", "pop", "gens", "seed", "threads", "constraints", "ref_factor", "eps_points",
            "eps_evals", "cross_check", "best_under"});
  if (const toml::node* n = r.Take("objectives", false)) {
    const toml::array* a = n->as_array();
    if (!a || a->size() < 2 || a->size() > 4) r.Fail(n, "objectives", "expected an array of 2 to 4 metric names");
    out->objectives.clear();
    for (const toml::node& e : *a) {
      MetricKey k;
      if (!e.is_string() || !ParseMetricKey(e.as_string()->get(), &k))
        r.Fail(&e, "objectives", fmt::format("expected metric names, got {}", Reader::Show(e)));
      out->objectives.push_back(k);
    }
  }
  if (auto s = r.GetString("algorithm", false)) {
    if (*s != "nsga2" && *s != "moead" && *s != "nspso" && *s != "eps-constraint")
      r.Fail(r.Take("algorithm", false), "algorithm", "expected nsga2, moead, nspso or eps-constraint");
    out->algorithm = *s;
  }
  out->pop = static_cast<int>(r.GetNumber("pop", 64, "(a whole number >= 8)", [](double v) { return Whole(v) && v >= 8 && v <= 1e5; }));
  out->gens = static_cast<int>(r.GetNumber("gens", 100, "(a whole number >= 1)", PositiveWhole));
  out->seed = static_cast<std::uint64_t>(r.GetNumber("seed", 1, "(a whole number >= 0)", Whole));
  out->threads = static_cast<int>(r.GetNumber("threads", 0, "(a whole number >= 0)", Whole));
  out->ref_factor = r.GetNumber("ref_factor", 2.0, "> 1", AboveOne);
  out->eps_points = static_cast<int>(r.GetNumber("eps_points", 40, "(a whole number >= 2)", [](double v) { return Whole(v) && v >= 2 && v <= 1000; }));
  out->eps_evals = static_cast<long>(r.GetNumber("eps_evals", 1000, "(a whole number >= 50)", [](double v) { return Whole(v) && v >= 50 && v <= 1e7; }));
  if (auto b = r.GetBool("cross_check")) out->cross_check = *b;
  TuningSpec scratch;
  if (const toml::table* c = r.GetTable("constraints", false)) {
    ReadMetricTable(r, *c, "constraints", true, &scratch);
    out->constraints = scratch.constraints;
  }
  if (const toml::table* c = r.GetTable("best_under", false)) {
    ReadMetricTable(r, *c, "best_under", true, &scratch);
    out->best_under = scratch.constraints;
  }
}

}  // namespace

ControllerGains ProblemSpec::RequireGains(ControllerKind kind) const {
  if (kind == ControllerKind::kPid) {
    if (!pid) throw InputError(fmt::format("{}: [gains.pid] is missing (needed for controller pid)", source));
    return *pid;
  }
  if (!pid_smc)
    throw InputError(fmt::format("{}: [gains.pid-smc] is missing (needed for controller pid-smc)", source));
  return *pid_smc;
}

ProblemSpec ParseProblem(std::string_view text, std::string_view source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}: TOML syntax error: {}", source, e.source().begin.line,
                                 e.description()));
  }
  ProblemSpec spec;
  spec.source = std::string(source);
  spec.stem = std::filesystem::path(spec.source).stem().string();
  spec.text = std::string(text);

  Reader top(root, "", source, {"name", "robot", "task", "gains", "simulation", "nominal", "actuators", "tuning", "compare", "pareto"});
  spec.name = *top.GetString("name", true);

  Reader robot(*top.GetTable("robot", true), "[robot] ", source, {"m", "l", "g", "model"});
  spec.robot = ReadArm(robot, true);

  Reader task(*top.GetTable("task", true), "[task] ", source, {"q0", "qf", "duration"});
  spec.q0 = *task.GetVec2("q0", true, "(rad)", Any, true);
  spec.qf = *task.GetVec2("qf", true, "(rad)", Any, true);
  spec.duration_s = task.GetNumber("duration", std::nullopt, "> 0 (s)", Positive);

  if (const toml::table* gains = top.GetTable("gains", false)) {
    Reader gr(*gains, "[gains] ", source, {"pid", "pid-smc"});
    if (const toml::table* t = gr.GetTable("pid", false)) {
      Reader r(*t, "[gains.pid] ", source, {"kp", "kd", "ki"});
      spec.pid = ReadPid(r);
    }
    if (const toml::table* t = gr.GetTable("pid-smc", false)) {
      Reader r(*t, "[gains.pid-smc] ", source, {"kp", "kd", "ki", "k_sal", "sigma"});
      PidSmcGains g;
      g.pid = ReadPid(r);
      bool ks_scalar = false, sg_scalar = false;
      g.k_sal = *r.GetVec2("k_sal", true, ">= 0", NonNegative, false, true, &ks_scalar);
      g.sigma = *r.GetVec2("sigma", true, "in (0, 1]", Sigma, false, true, &sg_scalar);
      g.per_joint = !(ks_scalar && sg_scalar);
      spec.pid_smc = g;
    }
  }

  spec.sim.duration_s = spec.duration_s;
  if (const toml::table* sim = top.GetTable("simulation", false)) {
    Reader r(*sim, "[simulation] ", source,
             {"mode", "rtol", "atol", "sample_time", "metric_step", "max_step", "max_rhs_evals"});
    if (const toml::node* n = r.Take("mode", false)) {
      if (!n->is_string() || !ParseSimMode(n->as_string()->get(), &spec.sim.mode))
        r.Fail(n, "mode", fmt::format("expected \"continuous\" or \"sampled\", got {}", Reader::Show(*n)));
    }
    spec.sim.rtol = r.GetNumber("rtol", 1e-8, "in (0, 1)", OpenUnit);
    spec.sim.atol = r.GetNumber("atol", 1e-10, "> 0", Positive);
    spec.sim.sample_time_s = r.GetNumber("sample_time", 1e-3, "> 0 (s)", Positive);
    spec.sim.metric_step_s = r.GetNumber("metric_step", 1e-3, "> 0 (s)", Positive);
    spec.sim.max_step_s = r.GetNumber("max_step", 0.0, ">= 0 (s; 0 = 0.1 duration)", NonNegative);
    spec.sim.max_rhs_evals =
        static_cast<long>(r.GetNumber("max_rhs_evals", 1e6, "between 100 and 1e12", AtLeast100));
    const auto line = sim->source().begin.line;
    if (spec.sim.sample_time_s > spec.duration_s)
      throw InputError(fmt::format("{}:{}: [simulation] sample_time: expected at most the duration ({} s), got {}",
                                   source, line, spec.duration_s, spec.sim.sample_time_s));
    if (spec.sim.metric_step_s > spec.duration_s)
      throw InputError(fmt::format("{}:{}: [simulation] metric_step: expected at most the duration ({} s), got {}",
                                   source, line, spec.duration_s, spec.sim.metric_step_s));
  }

  if (const toml::table* nom = top.GetTable("nominal", false)) {
    Reader r(*nom, "[nominal] ", source, {"m", "l"});
    ArmParams p = ReadArm(r, false);
    p.g = spec.robot.g;
    p.model = spec.robot.model;
    spec.nominal = p;
  }
  if (const toml::table* act = top.GetTable("actuators", false)) {
    Reader r(*act, "[actuators] ", source, {"torque_limit"});
    if (auto lim = r.GetVec2("torque_limit", false, "> 0 (N m)", Positive)) spec.limits.max_abs = *lim;
  }
  if (const toml::table* tun = top.GetTable("tuning", false)) ReadTuning(*tun, source, &spec.tuning);
  if (const toml::table* cmp = top.GetTable("compare", false)) ReadCompare(*cmp, source, &spec.compare);
  if (const toml::table* par = top.GetTable("pareto", false)) ReadPareto(*par, source, &spec.pareto);
  return spec;
}

ProblemSpec LoadProblemFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open problem file", path.string()));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseProblem(ss.str(), path.string());
}

namespace {
std::string Arr(const Vec2& v) { return fmt::format("[{:.17g}, {:.17g}]", v[0], v[1]); }
}  // namespace

std::string DumpResolvedProblem(const ProblemSpec& s) {
  std::string out;
  out += fmt::format("# Resolved from {} (every default filled in).\n", s.source);
  toml::table name_tbl{{"name", s.name}};
  std::ostringstream name_os;
  name_os << name_tbl;
  out += name_os.str() + "\n";
  out += fmt::format("\n[robot]\nm = {}\nl = {}\ng = {:.17g}\nmodel = \"{}\"\n", Arr(s.robot.m),
                     Arr(s.robot.l), s.robot.g, ToString(s.robot.model));
  out += fmt::format("\n[task]\nq0 = {}\nqf = {}\nduration = {:.17g}\n", Arr(s.q0), Arr(s.qf),
                     s.duration_s);
  if (s.pid)
    out += fmt::format("\n[gains.pid]\nkp = {}\nkd = {}\nki = {}\n", Arr(s.pid->kp), Arr(s.pid->kd),
                       Arr(s.pid->ki));
  if (s.pid_smc) {
    const auto& g = *s.pid_smc;
    out += fmt::format("\n[gains.pid-smc]\nkp = {}\nkd = {}\nki = {}\n", Arr(g.pid.kp), Arr(g.pid.kd),
                       Arr(g.pid.ki));
    if (g.per_joint)
      out += fmt::format("k_sal = {}\nsigma = {}\n", Arr(g.k_sal), Arr(g.sigma));
    else
      out += fmt::format("k_sal = {:.17g}\nsigma = {:.17g}\n", g.k_sal[0], g.sigma[0]);
  }
  out += fmt::format(
      "\n[simulation]\nmode = \"{}\"\nrtol = {:.17g}\natol = {:.17g}\nsample_time = {:.17g}\n"
      "metric_step = {:.17g}\nmax_step = {:.17g}\nmax_rhs_evals = {}\n",
      ToString(s.sim.mode), s.sim.rtol, s.sim.atol, s.sim.sample_time_s, s.sim.metric_step_s,
      s.sim.max_step_s, s.sim.max_rhs_evals);
  if (s.nominal) out += fmt::format("\n[nominal]\nm = {}\nl = {}\n", Arr(s.nominal->m), Arr(s.nominal->l));
  if (s.limits.active()) out += fmt::format("\n[actuators]\ntorque_limit = {}\n", Arr(s.limits.max_abs));
  const TuningSpec& t = s.tuning;
  out += "\n[tuning]\ncost = {";
  for (size_t i = 0; i < t.cost.size(); ++i)
    out += fmt::format("{} {} = {:.17g}", i ? "," : "", ToString(t.cost[i].metric), t.cost[i].weight);
  out += " }\nconstraints = {";
  for (size_t i = 0; i < t.constraints.size(); ++i) {
    const MetricLimit& c = t.constraints[i];
    out += c.relative ? fmt::format("{} {} = \"{:.17g}x\"", i ? "," : "", ToString(c.metric), c.value)
                      : fmt::format("{} {} = {:.17g}", i ? "," : "", ToString(c.metric), c.value);
  }
  out += fmt::format(
      " }}\noptimizer = \"{}\"\nmax_evals = {}\nseed = {}\nthreads = {}\nrestarts = {}\nlog_scale = {}\n"
      "per_joint_smc = {}\nbound_factor = {:.17g}\nmax_rhs_evals = {}\n",
      t.optimizer, t.max_evals, t.seed, t.threads, t.restarts, t.log_scale, t.per_joint_smc, t.bound_factor,
      t.max_rhs_evals);
  if (!t.bounds.empty()) {
    out += "\n[tuning.bounds]\n";
    for (const auto& [k, b] : t.bounds) out += fmt::format("{} = [{:.17g}, {:.17g}]\n", k, b.first, b.second);
  }
  return out;
}

}  // namespace armtune

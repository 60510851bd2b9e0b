#include "runs/requests.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <algorithm>
#include <filesystem>

#include <fmt/format.h>

#include "common/error.h"
#include "common/input_file.h"
#include "common/parallel.h"
#include "cost/metric_key.h"
#include "ident/robot_log.h"
#include "io/json_file.h"
#include "tune/versions.h"
#include "report/tune_report.h"
#include "report/identify_report.h"
#include "io/sha256.h"
#include "model/chain_arm.h"
#include "report/gains_json.h"
#include "runs/replay.h"

namespace armtune {

std::filesystem::path DefaultOutDir(const ProblemSpec& spec, std::string_view command) {
  return std::filesystem::path("results") / spec.stem / std::string(command);
}

std::string TuneFolder(ControllerKind kind, bool robust) {
  return fmt::format("tune-{}{}", ToString(kind), robust ? "-robust" : "");
}

std::string ParetoFolder(ControllerKind kind, const std::vector<MetricKey>& objectives) {
  std::string name = fmt::format("pareto-{}", ToString(kind));
  if (objectives != std::vector<MetricKey>{MetricKey::kIse, MetricKey::kPeakTorque})
    for (MetricKey k : objectives) name += fmt::format("-{}", ToString(k));
  return name;
}

std::vector<CompareScenario> ParseScenarios(const std::vector<std::string>& names, std::string_view where) {
  std::vector<CompareScenario> out;
  for (const std::string& item : names) {
    CompareScenario s;
    if (!EnumFromString(item, &s)) {
      std::vector<std::string_view> all;
      for (const auto& e : EnumNames(CompareScenario{})) all.push_back(e.name);
      throw InputError(fmt::format("{} {}: unknown scenario (expected {})", where, item, fmt::join(all, ", ")));
    }
    out.push_back(s);
  }
  return out;
}

namespace {
SimulateRun RunOne(const RunCase& c, ControllerKind kind, const ControllerGains& gains, std::string label) {
  SimulateRun run{std::move(label), kind, gains, c.sim, c.plant.dynamics_name(), c.plant.Label(), {}, {}};
  run.result = SimulateCase(c, gains, &run.trajectory);
  return run;
}
}  // namespace

SimulateRun SimulateGains(const ProblemSpec& spec, ControllerKind kind, const ControllerGains& gains, std::string label) {
  return RunOne(spec.Case(), kind, gains, std::move(label));
}

SimulateOutcome RunSimulate(const ProblemSpec& spec, const SimulateRequest& rq) {
  SimulateOutcome out;
  RunCase& run_case = out.run_case;
  run_case = spec.Case();
  SimConfig& cfg = run_case.sim;
  if (rq.model) run_case.plant = run_case.plant.WithDynamicsModel(*rq.model, fmt::format("--model {}", ToString(*rq.model)));
  if (rq.mode) cfg.mode = *rq.mode;
  if (rq.antiwindup) {
    const AntiWindup aw = *rq.antiwindup;
    run_case.control.antiwindup = aw;
    if (aw != AntiWindup::kBackCalculation) run_case.control.tracking_time_constant_s.reset();
    if (aw == AntiWindup::kBackCalculation && !run_case.control.tracking_time_constant_s)
      throw InputError("--antiwindup back_calculation: the problem sets no [controller] tracking_time_constant (its Tt)");
  }
  if (rq.rtol > 0) cfg.rtol = rq.rtol;
  if (rq.atol > 0) cfg.atol = rq.atol;
  if (rq.sample_time_s > 0) cfg.sample_time_s = rq.sample_time_s;
  if (std::string err = cfg.Validate(); !err.empty()) throw InputError("flags: " + err);

  const ControllerKind kind = rq.kind;
  auto reference_run = [&](ControllerKind k) {
    return RunOne(run_case, k, spec.PaperGains(k), fmt::format("{} ({} gains)", ToString(k), spec.reference_label()));
  };
  out.runs.push_back(rq.gains ? RunOne(run_case, kind, *rq.gains, fmt::format("{} ({})", ToString(kind), rq.gains_label))
                              : reference_run(kind));
  const ControllerKind other = kind == ControllerKind::kPid ? ControllerKind::kPidSmc : ControllerKind::kPid;
  if (spec.HasGains(other)) out.runs.push_back(reference_run(other));
  if (out.runs.size() == 2 && kind == ControllerKind::kPidSmc) std::swap(out.runs[0], out.runs[1]);
  out.main = out.runs[0].kind == kind ? 0 : 1;
  return out;
}

ControllerGains ReadGainsFile(const std::string& path, ControllerKind kind, int joints, std::string* label) {
  const nlohmann::json j = ReadJsonFile(path, "--gains");
  *label = std::filesystem::path(path).filename().string();
  if (j.is_object() && j.contains("gains") && j["gains"].is_object() && j["gains"].contains("tuned"))
    return GainsFromJson(j["gains"]["tuned"], kind, "--gains " + path + " (gains.tuned)", joints);
  return GainsFromJson(j, kind, "--gains " + path, joints);
}

namespace {
std::vector<std::string> VerifyIdentification(const nlohmann::json& r, const std::string& path);
}  // namespace

VerifyOutcome RunVerify(const std::string& path) {
  const nlohmann::json r = ReadJsonFile(path, "verify");
  VerifyOutcome out;
  if (r.is_object() && r.contains("kind") && r["kind"] == "identification") {
    out.identification = true;
    try {
      out.fails = VerifyIdentification(r, path);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(fmt::format("verify {}: not an identification report ({})", path, e.what()));
    }
    return out;
  }
  try {
    out.fails = VerifyTuneReport(r, path);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("verify {}: not a tuning report ({})", path, e.what()));
  }
  out.interrupted = r.contains("interrupted") && r["interrupted"] == true;
  out.urdf = r["problem"].is_object() && r["problem"].contains("robot_urdf");
  out.robust = r.contains("robust");
  return out;
}

std::string RunExport(const std::string& path, ExportFormat format) {
  const nlohmann::json r = ReadJsonFile(path, "export");
  const ParsedTuneReport parsed = ParseTuneReport(r, "export " + path);
  // A report changed after armtune wrote it: its gains need not belong to
  // the problem it carries.
  if (!r["problem"]["sha256"].is_string() || parsed.spec.IdentityHash() != r["problem"]["sha256"].get<std::string>())
    throw InputError(fmt::format("export {}: problem.sha256 does not match the report's embedded problem (the report "
                                 "was changed after armtune wrote it; `armtune verify` says what differs)",
                                 path));
  return ExportGains(parsed, format, path);
}

namespace {
// The first line of every file armtune export writes (report/export.cc).
constexpr std::string_view kExportMarker = "# Written by armtune export";
}  // namespace

void WriteExportFile(const std::string& path, const std::string& text, std::string_view where) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::symlink_status(path, ec);
  if (fs::exists(status)) {
    if (!fs::is_regular_file(status))
      throw InputError(fmt::format("{} {}: exists and is not a regular file; name a new file", where, path));
    std::ifstream in(path, std::ios::binary);
    std::string first(kExportMarker.size(), '\0');
    in.read(first.data(), static_cast<std::streamsize>(first.size()));
    if (!in || first != kExportMarker)
      throw InputError(fmt::format("{} {}: the file exists and armtune export did not write it; it is left "
                                   "as it is (name a new file, or remove it yourself)",
                                   where, path));
  }
  // A temporary file of this run's own beside the target: a fresh name that
  // mkostemp creates with O_EXCL (so it never opens an existing file, nor
  // follows a symlink planted under that name), renamed over the target.
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string tmp = (dir / fmt::format(".{}.armtune-XXXXXX", target.filename().string())).string();
  const int fd = mkostemp(tmp.data(), O_CLOEXEC);
  if (fd < 0)
    throw OutputError(fmt::format("{} {}: cannot create a file in {} ({})", where, path, dir.string(), std::strerror(errno)));
  const mode_t mask = umask(0);
  umask(mask);
  bool ok = fchmod(fd, 0666 & ~mask) == 0;
  for (size_t done = 0; ok && done < text.size();) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<size_t>(n);
  }
  ok = (fsync(fd) == 0 || errno == EINVAL) && ok;
  ok = close(fd) == 0 && ok;
  if (!ok) {
    fs::remove(tmp, ec);
    throw OutputError(fmt::format("{} {}: cannot write the file", where, path));
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw OutputError(fmt::format("{} {}: cannot write the file ({})", where, path, ec.message()));
  }
}

CompareRun ResolveCompare(const ProblemSpec& spec, const CompareRequest& request) {
  std::vector<std::string> reports = request.tuned;
  if (reports.empty() && request.discover_reports) {
    for (const bool robust : {false, true})
      for (const ControllerKind kind : {ControllerKind::kPid, ControllerKind::kPidSmc}) {
        const auto p = DefaultOutDir(spec, TuneFolder(kind, robust)) / "report.json";
        if (InputFileExists(p)) reports.push_back(p.string());
      }
  }
  CompareRun run;
  run.rows = CompareRows(spec, reports);
  run.rows.insert(run.rows.end(), request.given.begin(), request.given.end());
  run.scenarios = request.scenarios ? *request.scenarios : spec.compare.scenarios;
  run.threads = ResolveThreads(request.threads, spec.compare.threads);
  return run;
}

CompareResult RunCompare(const ProblemSpec& spec, const CompareRun& run, const CompareRequest& request) {
  return RunCompare(spec.Case(), spec.compare, spec.uncertainty, run.rows, run.scenarios, run.threads,
                    request.keep_samples, request.stop);
}

std::vector<MetricKey> ParseObjectives(const ProblemSpec& spec, const std::vector<std::string>& names, std::string_view where) {
  std::vector<MetricKey> out;
  for (const std::string& item : names) {
    MetricKey k;
    if (!ParseMetricKey(item, &k)) throw InputError(fmt::format("{}: unknown metric '{}'", where, item));
    if (NeedsFinalValue(k) && spec.task.reference == ReferenceKind::kSine)
      throw InputError(fmt::format("{}: {} has no meaning with reference = \"sine\" in {} (no final value)", where, item, spec.source));
    if (std::find(out.begin(), out.end(), k) != out.end())
      throw InputError(fmt::format("{}: {} is named twice; give 2 to 4 different metrics", where, item));
    out.push_back(k);
  }
  if (out.size() < 2 || out.size() > 4) throw InputError(fmt::format("{}: give 2 to 4 metrics", where));
  return out;
}

ParetoSpec ResolvePareto(const ProblemSpec& spec, const ParetoRequest& request) {
  ParetoSpec ps = spec.pareto;
  // 0 keeps the problem's value; anything else replaces it and meets ParetoSpec::Validate's range.
  if (request.pop < 0 || request.gens < 0)
    throw InputError(fmt::format("pareto: {} = {} must be 0 (the problem's) or in its range", request.pop < 0 ? "pop" : "gens",
                                 request.pop < 0 ? request.pop : request.gens));
  if (request.objectives) ps.objectives = *request.objectives;
  if (request.algorithm) ps.algorithm = *request.algorithm;
  if (request.pop != 0) ps.pop = request.pop;
  if (request.gens != 0) ps.gens = request.gens;
  if (request.seed >= 0) ps.seed = static_cast<std::uint64_t>(request.seed);
  if (!request.cross_check) ps.cross_check = false;
  if (std::string e = ps.Validate(); !e.empty()) throw InputError("pareto: " + e);
  if (ps.algorithm == ParetoAlgorithm::kEpsConstraint && ps.objectives.size() != 2)
    throw InputError(fmt::format("pareto: the epsilon-constraint sweep takes exactly 2 objectives, not {}", ps.objectives.size()));
  return ps;
}

namespace {
// The problem's arm as a chain; the built-in arm is identified through its URDF twin.
const ChainArm& ChainOf(const ProblemSpec& spec, const Arm& plant, std::string_view command) {
  const ChainArm* chain = plant.chain();
  if (!chain)
    throw InputError(fmt::format("{}: {} is the built-in two-link arm; identification works on a URDF arm: use "
                                 "problems/set2-urdf.toml, its URDF twin",
                                 command, spec.source));
  return *chain;
}
}  // namespace

ident::Excitation RunExcite(const ProblemSpec& spec, int threads) {
  const Arm plant = spec.Plant();
  const ChainArm& chain = ChainOf(spec, plant, "excite");
#ifdef ARMTUNE_HAVE_EXCITE
  return ident::Excite(chain, spec.excitation, ResolveThreads(threads, 0));
#else
  (void)chain, (void)threads;
  throw InputError("excite: this armtune was built without NLopt (rebuild with -DARMTUNE_WITH_NLOPT=ON)");
#endif
}

ident::Identification RunIdentify(const ProblemSpec& spec, const IdentifyRequest& request) {
  const Arm plant = spec.Plant();
  const ChainArm* chain = &ChainOf(spec, plant, "identify");
  const std::vector<std::string> joints = chain->joint_names();
  std::string log_sha, validate_sha;
  const ident::RobotLog log = ident::ReadRobotLog(request.log, joints, request.topic, &log_sha);
  std::optional<ident::RobotLog> validate;
  if (!request.validate.empty()) validate = ident::ReadRobotLog(request.validate, joints, request.topic, &validate_sha);
  ident::IdentifySpec s = spec.identify;
  if (request.threads > 0) s.threads = request.threads;
  ident::Identification id = ident::Identify(*chain, log, validate ? &*validate : nullptr, s);
  id.log_sha256 = log_sha;
  id.validation_sha256 = validate_sha;
  const bool bag = ident::LogFormatOf(request.log) != ident::LogFormat::kCsv ||
                   (!request.validate.empty() && ident::LogFormatOf(request.validate) != ident::LogFormat::kCsv);
  if (bag) id.log_topic = request.topic;
  // The closed-loop replay of the run a log states: the validation log's,
  // else the fitted log's (a build with Ceres).
  const ident::RobotLog* stated = validate && validate->states_run() ? &*validate : log.states_run() ? &log : nullptr;
  if (stated)
    if (const std::optional<IdentifiedModel> model = IdentifiedProblem(spec, id))  // needs the whole arm
      id.replay = ReplayLog(spec, *model, *stated, stated == &log ? "log" : "validation");
  return id;
}

namespace {
// `verify` of an identification report: the embedded problem and the logs
// (at the paths the report names, as given or beside the report; their
// sha256 must match) identified again, and every entry but the library
// versions compared.
std::vector<std::string> VerifyIdentification(const nlohmann::json& r, const std::string& path) {
  const std::string where = "verify " + path;
  const ProblemSpec spec = ParseEmbeddedProblem(r["problem"], where, "an identification report");
  std::vector<std::string> fails;
  if (!r["problem"]["sha256"].is_string() || spec.IdentityHash() != r["problem"]["sha256"].get<std::string>())
    fails.push_back("problem.sha256 does not match the embedded problem");
  auto locate = [&](const nlohmann::json& entry, const char* what) -> std::string {
    if (!entry.is_object() || !entry["source"].is_string() || !entry["sha256"].is_string())
      throw InputError(fmt::format("{}: not an identification report ({}.source, {}.sha256)", where, what, what));
    const std::string given = entry["source"].get<std::string>();
    // As given; beside the report; then the path as given from each folder
    // above the report (a report committed in a repository names its logs
    // from the repository's top). The sha256 below says whether it is the log.
    std::string found = given;
    namespace fs = std::filesystem;
    if (!InputFileExists(found)) found = (fs::path(path).parent_path() / fs::path(given).filename()).string();
    if (fs::path(given).is_relative())
      for (fs::path up = fs::absolute(fs::path(path)).parent_path(); !InputFileExists(found) && up.has_relative_path();
           up = up.parent_path())
        if (InputFileExists((up / given).string())) found = (up / given).string();
    if (!InputFileExists(found))
      throw InputError(fmt::format("{}: the {} {} is needed to verify it (looked for it as given, beside the report and "
                                   "from each folder above it)",
                                   where, what, given));
    return found;
  };
  IdentifyRequest rq;
  rq.log = locate(r["log"], "log");
  if (r["validation"].is_object() && r["validation"].contains("sha256")) rq.validate = locate(r["validation"], "validation");
  if (r["log"].contains("topic")) {
    if (!r["log"]["topic"].is_string()) throw InputError(fmt::format("{}: log.topic is not a string", where));
    rq.topic = r["log"]["topic"].get<std::string>();
  }
  // The sha256 says whether a file found is the log (of a bag: of the log it decodes to).
  auto check = [&](const std::string& found, const nlohmann::json& entry, const char* what) {
    std::string sha;
    ident::ReadRobotLog(found, spec.joint_names(), rq.topic, &sha);
    if (sha != entry["sha256"].get<std::string>())
      throw InputError(fmt::format("{}: {} is not the {} the report was made from (its sha256 differs)", where, found, what));
  };
  check(rq.log, r["log"], "log");
  if (!rq.validate.empty()) check(rq.validate, r["validation"], "validation");
  ident::Identification id = RunIdentify(spec, rq);
  // The report names the files as they were given when it was made.
  id.log_source = r["log"]["source"].get<std::string>();
  if (!rq.validate.empty()) id.validation_source = r["validation"]["source"].get<std::string>();
  const nlohmann::json now = IdentifyJson(spec, id, r.contains("libraries") ? r["libraries"] : LibraryVersions());
  for (const auto& [key, value] : now.items()) {
    if (key == "libraries" || key == "armtune") continue;
    if (!r.contains(key)) fails.push_back(fmt::format("{} is missing", key));
    else if (r[key] != value) fails.push_back(fmt::format("{} differs from the identification run again", key));
  }
  return fails;
}
}  // namespace

}  // namespace armtune

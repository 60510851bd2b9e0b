#include "runs/tune_runs.h"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <thread>

#include <fmt/format.h>

#include "common/cluster.h"
#include "common/error.h"
#include "common/parallel.h"
#include "io/json_file.h"
#include "report/gains_json.h"
#include "tune/tuning_spec.h"

namespace armtune {

PairedRuns SimulatePair(const ProblemSpec& spec, const ControllerGains& paper, const ControllerGains& other) {
  PairedRuns r;
  const RunCase run = spec.Case();
  r.paper = SimulateCase(run, paper, &r.paper_trajectory);
  r.other = SimulateCase(run, other, &r.other_trajectory);
  return r;
}

std::vector<GainSet> PaperGainSets(const ProblemSpec& spec) {
  std::vector<GainSet> rows;
  const std::string ref = spec.reference_label();
  if (spec.gains.pid) rows.push_back({"pid (" + ref + ")", "paper", ControllerKind::kPid, *spec.gains.pid});
  if (spec.gains.pid_smc) rows.push_back({"pid-smc (" + ref + ")", "paper", ControllerKind::kPidSmc, *spec.gains.pid_smc});
  return rows;
}

// A tuning report's tuned gains, checked to belong to this problem.
GainSet TunedGainSet(const ProblemSpec& spec, const std::string& path) {
  const nlohmann::json r = ReadJsonFile(path, "--tuned");
  ControllerKind kind;
  if (!r.is_object() || !r.contains("command") || r["command"] != "tune" || !r.contains("gains") ||
      !r["gains"].is_object() || !r["gains"].contains("tuned") ||
      !r.contains("controller") || !r["controller"].is_string() || !ParseControllerKind(r["controller"].get<std::string>(), &kind) ||
      !r.contains("problem") || !r["problem"].is_object() || !r["problem"].contains("sha256") ||
      !r["problem"]["sha256"].is_string())
    throw InputError(fmt::format("--tuned {}: not a tuning report written by armtune tune", path));
  const std::string sha = spec.IdentityHash();
  if (r["problem"]["sha256"] != sha)
    throw InputError(fmt::format("--tuned {}: tuned for another problem ({}, sha256 {}...), not {} (sha256 {}...)", path,
                                 (r["problem"].contains("source") && r["problem"]["source"].is_string() ? r["problem"]["source"].get<std::string>() : std::string("?")), r["problem"]["sha256"].get<std::string>().substr(0, 12),
                                 spec.source, sha.substr(0, 12)));
  const bool interrupted = r.contains("interrupted") && r["interrupted"] == true;
  return {fmt::format("{} ({}{})", ToString(kind), r.contains("robust") ? "robust" : "tuned",
                      interrupted ? ", interrupted: best so far" : ""),
          path, kind,
          GainsFromJson(r["gains"]["tuned"], kind, "--tuned " + path + " (gains.tuned)", spec.joints())};
}

std::vector<GainSet> CompareRows(const ProblemSpec& spec, const std::vector<std::string>& reports) {
  std::vector<GainSet> rows = PaperGainSets(spec);
  for (const std::string& p : reports) {
    rows.push_back(TunedGainSet(spec, p));
    // Two reports of one controller: tell their rows apart.
    int same = 0;
    for (const GainSet& g : rows) same += g.label.rfind(rows.back().label, 0) == 0;
    if (same > 1) rows.back().label += fmt::format(" #{}", same);
  }
  return rows;
}

namespace {

// What relaxing each binding constraint by 10% buys: a COBYLA polish from the
// tuned point under the looser limit.
std::vector<Sensitivity> Sensitivities(const RunCase& run, const Objective& obj, const TuneResult& res,
                                       const TuneOptions& base, long* evaluations, std::ostream* log) {
  std::vector<Sensitivity> out;
  const auto names = obj.ConstraintNames();
  auto is_binding = [&](size_t j) { return res.best.ok && res.best.g[j] >= -1e-3; };
  long binding = 0;
  for (size_t j = 0; j < obj.limits().size(); ++j) binding += is_binding(j);
  if (binding > 0 && !(base.stop && base.stop->load()) && log)
    *log << fmt::format("armtune: sensitivity: a 300-evaluation polish under each of the {} binding limit{} x 1.1\n",
                             binding, binding == 1 ? "" : "s");
  for (size_t j = 0; j < obj.limits().size(); ++j) {
    Sensitivity s;
    s.constraint = names[j];
    s.binding = is_binding(j);
    s.relaxed_cost = res.best.feasible ? res.best.cost : std::nan("");
    if (s.binding && !(base.stop && base.stop->load())) {
      TuningSpec relaxed = obj.tuning();
      relaxed.constraints[j].value *= 1.1;
      const Objective o2(run, obj.paper_gains(), relaxed);
      TuneOptions o = base;
      o.optimizer = {OptimizerKind::kNlopt, "LN_COBYLA"};
      o.restarts = 1;
      o.threads = 1;
      o.max_evals = 300;
      o.start = res.x;
      o.progress = nullptr;
      const TuneResult r2 = Tune(o2, o);
      // The tuned point stays feasible under the looser limit, so the cost
      // there is at most the tuned cost, whatever the short polish finds.
      s.relaxed_cost = r2.found_feasible ? r2.best.cost : std::nan("");
      if (res.best.feasible && !(s.relaxed_cost <= res.best.cost)) s.relaxed_cost = res.best.cost;
      *evaluations += r2.evaluations;
    }
    out.push_back(s);
  }
  return out;
}

std::vector<RunOutcome> TrainingRuns(const Objective& obj, const ControllerGains& gains) {
  std::vector<RunOutcome> runs;
  for (const auto& m : obj.PerPlant(gains)) runs.push_back({m.has_value(), m ? "" : "did not complete", m ? *m : Metrics{}});
  return runs;
}

// The tracking metrics came later (SPEC section 9): older reports verify without them.
bool AddedLater(const std::string& key) { return key == "max_error" || key == "rms_error"; }

void Compare(const nlohmann::json& want, const nlohmann::json& got, const std::string& path,
             std::vector<std::string>* fails) {
  if (want.is_array() && got.is_array() && want.size() == got.size()) {
    for (size_t i = 0; i < want.size(); ++i) Compare(want[i], got[i], fmt::format("{}[{}]", path, i), fails);
    return;
  }
  if (want.is_object() && got.is_object()) {
    for (auto it = got.begin(); it != got.end(); ++it) {
      if (!want.contains(it.key())) {
        if (!AddedLater(it.key())) fails->push_back(fmt::format("{}.{}: missing in the report", path, it.key()));
      } else Compare(want[it.key()], *it, fmt::format("{}.{}", path, it.key()), fails);
    }
    return;
  }
  if (want.is_null() || got.is_null()) {
    if (want.is_null() != got.is_null()) fails->push_back(fmt::format("{}: report {} but recomputed {}", path, ShowJson(want), ShowJson(got)));
    return;
  }
  if ((want.is_string() || want.is_boolean()) && want.type() == got.type()) {
    if (want != got) fails->push_back(fmt::format("{}: report {} but recomputed {}", path, ShowJson(want), ShowJson(got)));
    return;
  }
  if (!want.is_number() || !got.is_number()) {
    fails->push_back(fmt::format("{}: not a number in the report ({})", path, ShowJson(want)));
    return;
  }
  const double a = want.get<double>(), b = got.get<double>();
  if (!(std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)) + 1e-300))
    fails->push_back(fmt::format("{}: report {:.17g} but recomputed {:.17g} (relative difference {:.2g})", path, a, b,
                                 std::abs(a - b) / std::max(std::abs(a), std::abs(b))));
}

}  // namespace

RobustCheck CheckRobust(const ProblemSpec& spec, const Objective& obj, const ControllerGains& tuned, int threads,
                        const std::atomic<bool>* stop) {
  RobustCheck c;
  c.train_paper_runs = TrainingRuns(obj, obj.paper_gains());
  c.train_tuned_runs = TrainingRuns(obj, tuned);
  c.train_paper = SummarizeDraws(c.train_paper_runs);
  c.train_tuned = SummarizeDraws(c.train_tuned_runs);
  c.tuned_aggregate = obj.EvaluateGains(tuned);
  CompareSpec cs;
  cs.draws = spec.tuning.robust.validate_draws;
  cs.seed = spec.tuning.robust.seed;
  const ControllerKind kind = obj.kind();
  const std::vector<GainSet> rows{{fmt::format("{} ({})", ToString(kind), spec.reference_label()), "paper", kind, obj.paper_gains()},
                                  {fmt::format("{} (robust)", ToString(kind)), "tuned", kind, tuned}};
  c.validation = RunCompare(spec.Case(), cs, spec.uncertainty, rows, {CompareScenario::kMismatch}, threads, false, stop);
  return c;
}

TuneRun RunTune(const ProblemSpec& spec, const TuneRequest& rq,
                const std::function<TuneProgress*(const TuneOptions&)>& progress) {
  TuneRun t;
  const RunCase run = spec.Case();
  // The problem's name was checked when the file was read.
  const OptimizerName optimizer =
      rq.optimizer ? *rq.optimizer : ParseOptimizerName(spec.tuning.optimizer, "[tuning] optimizer");
  if (rq.robust && optimizer.kind == OptimizerKind::kCeres)
    throw InputError("--robust: the ceres optimizer tunes the nominal plant only (use default or nlopt:<ALGORITHM>)");
  TuneOptions& o = t.options;
  o.optimizer = optimizer;
  o.max_evals = rq.max_evals >= 0 ? rq.max_evals : spec.tuning.max_evals;
  o.seed = rq.seed >= 0 ? static_cast<std::uint64_t>(rq.seed) : spec.tuning.seed;
  o.threads = ResolveThreads(rq.threads, spec.tuning.threads);
  o.restarts = spec.tuning.restarts;
  o.stop = rq.stop;
  const PlantSet plants = rq.robust ? TrainingPlantSet(run, spec.uncertainty, spec.tuning.robust) : NominalPlantSet(run);
  if (rq.robust && rq.log)
    *rq.log << fmt::format("armtune: robust tuning on {} training runs ({} aggregate)\n", plants.cases.size(),
                           ToString(plants.aggregate));
  t.objective = std::make_unique<Objective>(plants, spec.PaperGains(rq.kind), spec.tuning);
  const Objective& obj = *t.objective;
  if (progress) o.progress = progress(o);
  auto stopped = [&] { return rq.stop && rq.stop->load(); };

  const auto t0 = std::chrono::steady_clock::now();
  t.result = Tune(obj, o);
  // The sensitivity study re-tunes per binding limit: nominal tuning only
  // (on the training set it would cost as much as the search itself), and
  // not under --max-evals, which caps every evaluation of the command.
  if (!rq.robust && rq.max_evals >= 0)
    t.sensitivity_skipped = fmt::format("--max-evals {} caps every evaluation of the command", rq.max_evals);
  if (!rq.robust && t.sensitivity_skipped.empty())
    t.sensitivity = Sensitivities(run, obj, t.result, o, &t.sensitivity_evaluations, rq.log);
  if (rq.robust && !stopped()) {
    if (rq.log)
      *rq.log << fmt::format("armtune: validating on {} unseen plants (Ctrl-C stops)\n", spec.tuning.robust.validate_draws);
    t.robust = CheckRobust(spec, obj, t.result.gains, o.threads, o.stop);
    if (t.robust->validation.interrupted) {
      if (rq.log) *rq.log << "armtune: validation interrupted; the report keeps the tuned gains without it\n";
      t.robust.reset();
    }
  }
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.result.interrupted = t.result.interrupted || stopped();
  t.nominal = SimulatePair(spec, obj.paper_gains(), t.result.gains);
  return t;
}

TuneReportInput TuneRun::ReportInput(const ProblemSpec& spec, const nlohmann::json& libraries) const {
  return TuneReportInput{&spec, objective.get(), &result, &nominal, options.seed, sensitivity, libraries,
                         robust ? &*robust : nullptr, sensitivity_skipped};
}

nlohmann::json TuneRun::Timing() const {
  return {{"wall_seconds", seconds}, {"threads", options.threads}, {"ranks", cluster::Size()}, {"mpi_collectives", cluster::Counted().messages}, {"mpi_bytes", cluster::Counted().bytes}, {"evaluations", result.evaluations},
          {"sensitivity_evaluations", sensitivity_evaluations},
          {"evaluations_per_second", static_cast<double>(result.evaluations) / std::max(seconds, 1e-9)}};
}

std::vector<std::string> VerifyTuneReport(const nlohmann::json& r, const std::string& where) {
  const ParsedTuneReport in = ParseTuneReport(r, where);
  const ProblemSpec& spec = in.spec;
  const ControllerKind kind = in.kind;
  const ControllerGains& ref = in.paper;
  const ControllerGains& tuned = in.tuned;
  std::vector<std::string> fails;
  // The cheap checks first: a report whose problem or reference gains were
  // changed fails at once, without minutes of re-simulation.
  if (spec.IdentityHash() != r["problem"]["sha256"])
    fails.push_back(fmt::format("problem.sha256: report {} but the embedded problem's identity is {}",
                                ShowJson(r["problem"]["sha256"]), spec.IdentityHash()));
  if (GainsToJson(ref) != GainsToJson(spec.PaperGains(kind)))
    fails.push_back("gains.paper: not the paper's gains of the embedded problem");
  if (!fails.empty()) return fails;
  const RunCase run = spec.Case();
  for (const auto& [name, gains] : {std::pair{"paper", ref}, std::pair{"tuned", tuned}}) {
    const SimResult s = SimulateCase(run, gains);
    const nlohmann::json want = r["metrics"][name];
    if (!s.status.ok()) {
      if (!want.is_null()) fails.push_back(fmt::format("metrics.{}: the run did not complete ({})", name, s.status.reason));
      continue;
    }
    const nlohmann::json got = MetricsToJson(s.metrics);
    if (!want.is_object()) {
      fails.push_back(fmt::format("metrics.{}: missing in the report", name));
      continue;
    }
    for (auto it = got.begin(); it != got.end(); ++it) {
      if (!want.contains(it.key())) {
        if (AddedLater(it.key())) continue;
        fails.push_back(fmt::format("metrics.{}.{}: missing in the report", name, it.key()));
        continue;
      }
      Compare(want[it.key()], *it, fmt::format("metrics.{}.{}", name, it.key()), &fails);
    }
  }
  // The nominal runs take a fraction of a second; the robust re-run (training
  // and validation plants) only follows if they reproduce.
  if (!fails.empty()) return fails;
  if (r.contains("robust")) {
    // Rebuild the training set from the embedded problem and re-run training and validation.
    const Objective obj(TrainingPlantSet(spec.Case(), spec.uncertainty, spec.tuning.robust), ref, spec.tuning);
    const RobustCheck check = CheckRobust(spec, obj, tuned, ResolveThreads(0, 0));
    Compare(r["robust"], RobustJson(spec, obj, check), "robust", &fails);
  }
  return fails;
}

}  // namespace armtune

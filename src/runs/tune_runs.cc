#include "runs/tune_runs.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include <fmt/format.h>

#include "common/error.h"
#include "io/json_file.h"
#include "report/gains_json.h"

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

namespace {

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
    const RobustCheck check = CheckRobust(spec, obj, tuned, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    Compare(r["robust"], RobustJson(spec, obj, check), "robust", &fails);
  }
  return fails;
}

}  // namespace armtune

// Tune: restarts of one optimizer on threads, deterministic for any thread count.
//
// Start points are drawn up front from one seeded generator (restart 0 is the
// paper's gains), each restart has its own seed (seed + restart) and its own
// tracker, and results are combined in restart order afterwards, so the
// thread count changes only the wall time.
#include <algorithm>
#include <stdexcept>
#include <map>
#include <random>

#include <fmt/format.h>

#include "common/error.h"
#include "common/cluster.h"
#include "tune/optimizer.h"

namespace armtune {
namespace {

bool Better(const Evaluation& a, const Evaluation& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (a.feasible) return a.cost < b.cost;
  if (a.ok != b.ok) return a.ok;
  if (a.MaxViolation() != b.MaxViolation()) return a.MaxViolation() < b.MaxViolation();
  return a.cost < b.cost;
}

// What one restart found: every evaluation and the best. It travels between
// the ranks of an MPI job, so it holds values only.
struct RestartRecord {
  bool have_ = false;
  Evaluation best_;
  std::vector<double> best_x_;
  std::vector<HistoryPoint> history_;
  double best_feasible_ = std::numeric_limits<double>::infinity();
  StopReason stop_reason_ = StopReason::kStopped;
  nlohmann::json settings_;
  template <class Ar>
  friend void Wire(Ar& ar, RestartRecord& r) {
    ar(r.have_, r.best_, r.best_x_, r.history_, r.best_feasible_, r.stop_reason_, r.settings_);
  }
};

// Records every evaluation of one restart and keeps its best.
class Tracker : public RestartRecord {
 public:
  Tracker(const Objective& obj, int restart, const TuneOptions& o) : obj_(obj), restart_(restart), o_(o) {}

  void Record(const double* x, const Evaluation& ev) {
    if (o_.progress) o_.progress->OnEvaluation(ev);
    if (!have_ || Better(ev, best_)) {
      best_ = ev;
      best_x_.assign(x, x + obj_.num_params());
      have_ = true;
    }
    if (ev.feasible) best_feasible_ = std::min(best_feasible_, ev.cost);
    HistoryPoint h;
    h.restart = restart_;
    h.cost = ev.cost;
    h.max_violation = ev.ok ? ev.MaxViolation() : std::numeric_limits<double>::infinity();
    h.feasible = ev.feasible;
    h.best_feasible = best_feasible_;
    history_.push_back(h);
  }

  BoxProblem Box(const std::vector<double>& start) {
    BoxProblem p;
    p.n = obj_.num_params();
    p.num_constraints = static_cast<int>(obj_.limits().size() + 1);
    p.lower = obj_.codec().lower();
    p.upper = obj_.codec().upper();
    p.start = start;
    p.eval = [this](const double* x, double* cost, std::vector<double>* g) {
      const Evaluation ev = obj_.Evaluate(x);
      Record(x, ev);
      *cost = ev.cost;
      *g = ev.g;
      return ev.ok;
    };
    p.num_residuals = obj_.num_residuals();
    const double penalty = 1e3 * obj_.paper_metrics().ise;
    p.residuals = [this, penalty](const double* x, double* r) {
      Evaluation ev;
      const bool ok = obj_.Residuals(x, penalty, r, &ev);
      Record(x, ev);
      return ok;
    };
    return p;
  }

 private:
  const Objective& obj_;
  int restart_;
  const TuneOptions& o_;
};

struct Plan {
  enum Kind { kNlopt, kCeres } kind;
  std::string algorithm;  // NLopt name
  long budget;            // total evaluations
  int restarts;
  long polish;            // default pipeline: evaluations of the polish from the best point
  std::string polish_algorithm;
};

// The default pipeline, chosen by measurement (docs/results.md "Optimizers compared"): multi-start
// COBYLA (constraints handled natively) from the paper's gains and seeded
// random points, then an augmented-Lagrangian polish (AUGLAG around LN_SBPLX)
// of the best point.
Plan MakePlan(const TuneOptions& o) {
  if (o.optimizer.kind == OptimizerKind::kDefault) {
    const long budget = o.max_evals > 0 ? o.max_evals : 3000;
    const int restarts = o.restarts > 0 ? o.restarts : 8;
    const long polish = budget >= 100 ? budget / 4 : 0;  // a tiny budget is all search
    return {Plan::kNlopt, "LN_COBYLA", budget, static_cast<int>(std::min<long>(restarts, budget - polish)), polish,
            "AUGLAG"};
  }
  if (o.optimizer.kind == OptimizerKind::kCeres) {
    const long budget = o.max_evals > 0 ? o.max_evals : 600;
    return {Plan::kCeres, "", budget, static_cast<int>(std::min<long>(std::max(1, o.restarts), budget)), 0, ""};
  }
  const std::string& algo = o.optimizer.nlopt_algorithm;
  const auto all = NloptAlgorithms();
  if (std::find(all.begin(), all.end(), algo) == all.end())  // names from the edge were checked there
    throw std::logic_error("Tune: unknown NLopt algorithm " + algo);
  const long budget = o.max_evals > 0 ? o.max_evals : 3000;
  return {Plan::kNlopt, algo, budget, static_cast<int>(std::min<long>(std::max(1, o.restarts), budget)), 0, ""};
}

}  // namespace

long PlannedBudget(const TuneOptions& o) { return MakePlan(o).budget; }

std::span<const EnumName<StopReason>> EnumNames(StopReason) {
  static constexpr EnumName<StopReason> kNames[] = {
      {StopReason::kSuccess, "success"},
      {StopReason::kStopvalReached, "stopval reached"},
      {StopReason::kFtolReached, "ftol reached"},
      {StopReason::kXtolReached, "xtol reached"},
      {StopReason::kMaxEvaluations, "max evaluations reached"},
      {StopReason::kMaxTime, "max time reached"},
      {StopReason::kStopped, "stopped"},
      {StopReason::kRoundoffLimited, "roundoff limited (best point kept)"},
      {StopReason::kInterrupted, "interrupted"},
      {StopReason::kCeresConvergence, "CONVERGENCE"},  // Ceres's TerminationTypeToString
      {StopReason::kCeresNoConvergence, "NO_CONVERGENCE"},
      {StopReason::kCeresFailure, "FAILURE"},
      {StopReason::kCeresUserSuccess, "USER_SUCCESS"},
      {StopReason::kCeresUserFailure, "USER_FAILURE"},
  };
  return kNames;
}

std::string StopSummary(const std::vector<StopReason>& restarts) {
  std::map<std::string_view, int> counts;
  for (StopReason r : restarts) ++counts[EnumToString(r)];
  std::string out;
  for (const auto& [r, c] : counts) out += (out.empty() ? "" : "; ") + (c > 1 ? fmt::format("{} x{}", r, c) : std::string(r));
  return out;
}

namespace {
// Restart 0 starts at o.start (else the objective's start, the reference
// gains); the others uniform in the bounds, drawn from o.seed before any
// thread starts.
std::vector<std::vector<double>> StartPoints(const Objective& obj, const TuneOptions& o, int restarts) {
  const int n = obj.num_params();
  std::mt19937_64 rng(o.seed);
  std::vector<std::vector<double>> starts{o.start.empty() ? obj.start() : o.start};
  for (int r = 1; r < restarts; ++r) {
    std::vector<double> x(n);
    for (int i = 0; i < n; ++i)
      x[i] = std::uniform_real_distribution<double>(obj.codec().lower()[i], obj.codec().upper()[i])(rng);
    starts.push_back(x);
  }
  return starts;
}
}  // namespace

TuneResult Tune(const Objective& obj, const TuneOptions& o) {
  const Plan plan = MakePlan(o);
  const std::vector<std::vector<double>> starts = StartPoints(obj, o, plan.restarts);
  // The budget is honoured exactly: restarts never get fewer than one
  // evaluation each (so a tiny budget means fewer restarts), and the
  // adapters stop every run at its share.
  const long per_restart = std::max(1L, (plan.budget - plan.polish) / plan.restarts);

  auto run_one = [&](Tracker& t, const std::vector<double>& start, long budget, std::uint64_t seed,
                     const std::string& algorithm) {
    BoxProblem box = t.Box(start);
    RestartOutcome out = plan.kind == Plan::kCeres ? RunCeres(box, budget, o.stop, &t.settings_)
                                                   : RunNlopt(box, algorithm, budget, seed, o.stop, &t.settings_);
    t.stop_reason_ = out.stop_reason;
  };
  // The restarts: on threads, and under MPI across ranks (restart r on rank
  // r mod ranks); every rank then holds every restart's record, in order.
  std::vector<RestartRecord> records =
      cluster::DistributedMap<RestartRecord>(plan.restarts, o.threads, [&](long r) {
        Tracker t(obj, static_cast<int>(r), o);
        run_one(t, starts[static_cast<size_t>(r)], per_restart, o.seed + static_cast<std::uint64_t>(r), plan.algorithm);
        return RestartRecord(std::move(t));  // the record, without the tracker
      });
  std::vector<std::unique_ptr<Tracker>> trackers;
  for (int r = 0; r < plan.restarts; ++r) {
    trackers.push_back(std::make_unique<Tracker>(obj, r, o));
    static_cast<RestartRecord&>(*trackers.back()) = std::move(records[static_cast<size_t>(r)]);
  }

  // Best over restarts, ties to the lower restart index.
  int best = 0;
  for (int r = 1; r < plan.restarts; ++r)
    if (trackers[r]->have_ && (!trackers[best]->have_ || Better(trackers[r]->best_, trackers[best]->best_))) best = r;
  std::vector<std::unique_ptr<Tracker>> all = std::move(trackers);
  const bool interrupted_early = o.stop && o.stop->load();
  if (plan.polish > 0 && all[best]->have_ && !interrupted_early) {
    auto polish = std::make_unique<Tracker>(obj, plan.restarts, o);
    run_one(*polish, all[best]->best_x_, plan.polish, o.seed + static_cast<std::uint64_t>(plan.restarts),
            plan.polish_algorithm);
    if (polish->have_ && Better(polish->best_, all[best]->best_)) best = plan.restarts;
    all.push_back(std::move(polish));
  }

  TuneResult res;
  double best_feasible = std::numeric_limits<double>::infinity();
  for (auto& t : all) {
    for (HistoryPoint h : t->history_) {
      h.eval = static_cast<long>(res.history.size()) + 1;
      if (h.feasible) best_feasible = std::min(best_feasible, h.cost);
      h.best_feasible = best_feasible;
      res.history.push_back(h);
    }
    res.restart_stops.push_back(t->stop_reason_);
  }
  res.evaluations = static_cast<long>(res.history.size());
  res.x = all[best]->best_x_;
  res.best = all[best]->best_;
  // Stopped before any evaluation (Ctrl-C at once): the start point, with
  // no evaluation of it (best stays not ok).
  if (!all[best]->have_) res.x = starts.front();
  res.gains = obj.codec().Decode(res.x.data());
  res.found_feasible = res.best.feasible;
  res.interrupted = o.stop && o.stop->load();
  res.settings = all.front()->settings_;
  res.settings["optimizer"] = ToString(o.optimizer);
  res.settings["budget"] = plan.budget;
  res.settings["restarts"] = plan.restarts;
  res.settings["evaluations_per_restart"] = per_restart;
  res.settings["start_points"] = "restart 0: the paper gains; others: uniform in the bounds (seeded)";
  if (plan.polish > 0)
    res.settings["polish"] = fmt::format("{} (local LN_SBPLX) from the best point, {} evaluations",
                                         plan.polish_algorithm, plan.polish);
  res.settings.erase("max_evals");
  return res;
}

}  // namespace armtune

#include "pareto/pareto.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <mutex>

#include <fmt/format.h>
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/moead.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/algorithms/nspso.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/utils/hypervolume.hpp>
#include <pagmo/utils/multi_objective.hpp>

#include "common/error.h"
#include "common/cluster.h"
#include "tune/optimizer.h"

namespace armtune {
namespace {

constexpr double kFailFactor = 1000.0;

// Objectives of one evaluation (feasible or penalized).
std::vector<double> ObjectivesOf(const Evaluation& ev, const std::vector<MetricKey>& objs,
                                 const std::vector<double>& paper) {
  std::vector<double> f(objs.size());
  const double viol = ev.ok ? std::min(ev.MaxViolation(), 1e3) : 1e3;
  for (size_t i = 0; i < objs.size(); ++i) {
    if (ev.feasible) {
      f[i] = MetricValue(ev.metrics, objs[i]);
    } else {
      f[i] = kFailFactor * paper[i] * (1.0 + viol);
    }
  }
  return f;
}

// Every evaluation of a run, by decision vector: the final population and
// the archive need the full metrics, which pagmo's fitness drops, and
// evaluating them again would double the cost of a stopped run.
class EvaluationCache {
 public:
  void Put(const std::vector<double>& x, const Evaluation& ev) {
    const std::lock_guard<std::mutex> lock(mu_);
    map_.emplace(x, ev);
  }
  std::optional<Evaluation> Get(const std::vector<double>& x) const {
    const std::lock_guard<std::mutex> lock(mu_);
    const auto it = map_.find(x);
    if (it == map_.end()) return std::nullopt;
    return it->second;
  }

 private:
  mutable std::mutex mu_;
  std::map<std::vector<double>, Evaluation> map_;
};

// Shared by every copy of the problem that pagmo makes.
struct UdpState {
  std::atomic<long> evals{0};
  EvaluationCache cache;
  const std::atomic<bool>* stop = nullptr;
  std::function<void(long)> on_evaluation;  // while the initial population is evaluated
};

// The arm as a pagmo user-defined problem. Once `stop` is set, fitness
// skips the simulation and returns NaN objectives: the caller discards the
// batch they belong to.
struct ArmUdp {
  std::shared_ptr<const Objective> obj;
  std::vector<MetricKey> objs;
  std::vector<double> paper;
  std::shared_ptr<UdpState> state;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    if (state->stop && state->stop->load()) return pagmo::vector_double(objs.size(), std::nan(""));
    return Record(x, obj->Evaluate(x.data()));
  }
  // An evaluation made (cached, counted, its objectives); nullopt: skipped by a stop.
  pagmo::vector_double Record(const pagmo::vector_double& x, const std::optional<Evaluation>& ev) const {
    if (ev) Count();
    return Store(x, ev);
  }
  // Counted (the progress line) ...
  void Count() const {
    const long n = state->evals.fetch_add(1) + 1;
    if (state->on_evaluation) state->on_evaluation(n);
  }
  // ... and cached, its objectives returned.
  pagmo::vector_double Store(const pagmo::vector_double& x, const std::optional<Evaluation>& ev) const {
    if (!ev) return pagmo::vector_double(objs.size(), std::nan(""));
    state->cache.Put(x, *ev);
    return ObjectivesOf(*ev, objs, paper);
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {obj->codec().lower(), obj->codec().upper()};
  }
  pagmo::vector_double::size_type get_nobj() const { return objs.size(); }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::constant; }
  std::string get_name() const { return "armtune gains of a robot arm"; }
};


// Batch fitness evaluation (common/cluster.h): on our own threads, and
// under MPI spread over the ranks, each evaluating its share. Every
// Evaluation lands at its index and every rank receives all of them in
// index order, caches them and hands pagmo the same fitness vector, so
// neither the thread nor the rank count can change a result. Each counts
// toward the progress line when it is made (under MPI the root's share
// live, the rest at the gather).
struct PoolBfe {
  int threads = 1;
  pagmo::vector_double operator()(const pagmo::problem& p, const pagmo::vector_double& dvs) const {
    const size_t nx = p.get_nx(), nf = p.get_nf(), n = dvs.size() / nx;
    pagmo::vector_double out(n * nf);
    const ArmUdp& udp = *p.extract<ArmUdp>();
    auto x_at = [&](size_t i) {
      return pagmo::vector_double(dvs.begin() + static_cast<long>(i * nx), dvs.begin() + static_cast<long>((i + 1) * nx));
    };
    const long before = udp.state->evals.load();
    const std::vector<std::optional<Evaluation>> evs =
        cluster::DistributedMap<std::optional<Evaluation>>(static_cast<long>(n), threads, [&](long i) {
          if (udp.state->stop && udp.state->stop->load()) return std::optional<Evaluation>();
          std::optional<Evaluation> ev(udp.obj->Evaluate(x_at(static_cast<size_t>(i)).data()));
          udp.Count();
          return ev;
        });
    long made = 0;
    for (size_t i = 0; i < n; ++i) {
      made += evs[i].has_value();
      const pagmo::vector_double f = udp.Store(x_at(i), evs[i]);
      std::copy(f.begin(), f.end(), out.begin() + static_cast<long>(i * nf));
    }
    udp.state->evals.store(before + made);  // every rank's count, not only its own share
    return out;
  }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::constant; }
  std::string get_name() const { return "armtune thread pool"; }
};

bool Dominates(const std::vector<double>& a, const std::vector<double>& b) {
  bool strict = false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i] > b[i]) return false;
    strict = strict || a[i] < b[i];
  }
  return strict;
}

std::vector<FrontPoint> NonDominated(std::vector<FrontPoint> pts) {
  std::vector<FrontPoint> out;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].feasible) continue;
    bool dominated = false;
    for (size_t j = 0; j < pts.size() && !dominated; ++j)
      dominated = j != i && pts[j].feasible && (Dominates(pts[j].f, pts[i].f) || (pts[j].f == pts[i].f && j < i));
    if (!dominated) out.push_back(pts[i]);
  }
  std::sort(out.begin(), out.end(), [](const FrontPoint& a, const FrontPoint& b) { return a.f < b.f; });
  return out;
}

std::vector<std::vector<double>> Objectives(const std::vector<FrontPoint>& pts) {
  std::vector<std::vector<double>> v;
  for (const auto& p : pts) v.push_back(p.f);
  return v;
}

int Knee(const std::vector<FrontPoint>& all, const std::vector<double>& ref) {
  // Only points inside the reference box count: a front can run out to
  // torques no actuator has, and its knee should not be there.
  std::vector<FrontPoint> front;
  std::vector<int> index;
  for (size_t k = 0; k < all.size(); ++k) {
    bool in = true;
    for (size_t i = 0; i < ref.size(); ++i) in = in && all[k].f[i] < ref[i];
    if (in) front.push_back(all[k]), index.push_back(static_cast<int>(k));
  }
  if (front.empty()) return -1;
  const size_t m = front[0].f.size();
  std::array<double, 4> lo, hi;  // at most 4 objectives
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (const auto& p : front)
    for (size_t i = 0; i < m; ++i) lo[i] = std::min(lo[i], p.f[i]), hi[i] = std::max(hi[i], p.f[i]);
  auto norm = [&](const FrontPoint& p, size_t i) { return hi[i] > lo[i] ? (p.f[i] - lo[i]) / (hi[i] - lo[i]) : 0.0; };
  int best = 0;
  double score = -std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < front.size(); ++k) {
    double s;
    if (m == 2) {
      // Distance to the line x + y = 1 through the extremes (0,1) and (1,0).
      s = (1.0 - norm(front[k], 0) - norm(front[k], 1)) / std::sqrt(2.0);
    } else {
      double d = 0;
      for (size_t i = 0; i < m; ++i) d += norm(front[k], i) * norm(front[k], i);
      s = -std::sqrt(d);
    }
    if (s > score) score = s, best = static_cast<int>(k);
  }
  return index[static_cast<size_t>(best)];
}

FrontPoint MakePoint(const Objective& obj, const std::vector<double>& x, const std::vector<MetricKey>& objs,
                     const std::vector<double>& paper, const EvaluationCache* cache = nullptr) {
  FrontPoint p;
  p.x = x;
  p.gains = obj.codec().Decode(x.data());
  std::optional<Evaluation> cached = cache ? cache->Get(x) : std::nullopt;
  const Evaluation ev = cached ? *cached : obj.Evaluate(x.data());
  p.f = ObjectivesOf(ev, objs, paper);
  p.metrics = ev.metrics;
  p.feasible = ev.feasible;
  return p;
}

}  // namespace

double Hypervolume(const std::vector<std::vector<double>>& points, const std::vector<double>& ref) {
  std::vector<pagmo::vector_double> inside;
  for (const auto& p : points) {
    bool in = true;
    for (size_t i = 0; i < p.size(); ++i) in = in && p[i] < ref[i];
    if (in) inside.push_back(p);
  }
  if (inside.empty()) return 0.0;
  return pagmo::hypervolume(inside).compute(ref);
}

namespace {

// The state one run carries from phase to phase.
struct Run {
  const ParetoSpec& ps;
  const ParetoOptions& o;
  std::shared_ptr<const Objective> obj;  // objective 1 as cost, the [pareto] constraints
  ParetoResult res;
  bool Stopped() const { return o.stop && o.stop->load(); }
};

// pagmo seeds are 32-bit: fold the high half of a 64-bit seed in, so that
// seeds that differ only above bit 31 give different runs (a seed below
// 2^32 is used as it is).
unsigned PagmoSeed(std::uint64_t seed) { return static_cast<unsigned>(seed ^ (seed >> 32)); }

pagmo::algorithm MakeAlgorithm(const ParetoSpec& ps, const ParetoOptions& o) {
  const unsigned seed = PagmoSeed(ps.seed);
  if (ps.algorithm == ParetoAlgorithm::kNsga2) {
    pagmo::nsga2 a(1u, 0.95, 10., 0.01, 50., seed);
    a.set_bfe(pagmo::bfe{PoolBfe{o.threads}});
    return pagmo::algorithm{a};
  }
  if (ps.algorithm == ParetoAlgorithm::kNspso) {
    pagmo::nspso a(1u, 0.6, 2.0, 2.0, 1.0, 0.5, 60u, "crowding distance", false, seed);
    a.set_bfe(pagmo::bfe{PoolBfe{o.threads}});
    return pagmo::algorithm{a};
  }
  if (ps.algorithm == ParetoAlgorithm::kMoead)
    return pagmo::algorithm{pagmo::moead(1u, "grid", "tchebycheff",
                                         std::min<pagmo::population::size_type>(20u, static_cast<pagmo::population::size_type>(ps.pop - 1)),
                                         1.0, 0.5, 20., 0.9, 2u, true, seed)};
  throw std::logic_error("MakeAlgorithm: eps-constraint is not an evolutionary algorithm");
}

// Phase 1: evolution, with an external archive of every non-dominated point.
// The points of a population that were evaluated (a stop skips the rest of a
// batch; those carry NaN objectives), feasible unless penalized (the first
// objective at kFailFactor x the paper gains' or more).
std::vector<FrontPoint> EvaluatedPoints(const pagmo::population& p, double paper_first) {
  std::vector<FrontPoint> pts;
  const auto xs = p.get_x();
  const auto fs = p.get_f();
  for (size_t i = 0; i < fs.size(); ++i) {
    if (std::isnan(fs[i][0])) continue;
    FrontPoint q;
    q.x = xs[i];
    q.f = fs[i];
    q.feasible = fs[i][0] < kFailFactor * paper_first;
    pts.push_back(q);
  }
  return pts;
}

void Evolve(Run& run) {
  const ParetoSpec& ps = run.ps;
  const ParetoOptions& o = run.o;
  ParetoResult& res = run.res;
  const Objective& obj = *run.obj;
  if (ps.algorithm == ParetoAlgorithm::kNsga2 && (ps.pop < 8 || ps.pop % 4 != 0))
    throw InputError(fmt::format("--pop {}: NSGA-II needs a population that is a multiple of 4 and at least 8", ps.pop));
  pagmo::algorithm algo = MakeAlgorithm(ps, o);
  auto state = std::make_shared<UdpState>();
  state->stop = o.stop;
  if (o.on_initial) state->on_evaluation = [&o, &ps](long n) { if (n < ps.pop) o.on_initial(n, ps.pop); };
  pagmo::problem prob{ArmUdp{run.obj, run.ps.objectives, res.paper, state}};
  pagmo::population pop(prob, pagmo::bfe{PoolBfe{o.threads}}, static_cast<pagmo::population::size_type>(ps.pop - 1),
                        PagmoSeed(ps.seed));
  pop.push_back(obj.start());  // the paper's gains join the initial population
  state->on_evaluation = nullptr;
  if (o.on_initial) o.on_initial(ps.pop, ps.pop);
  auto evaluated = [&res](const pagmo::population& p) { return EvaluatedPoints(p, res.paper[0]); };
  // NSGA-II's crowding truncation drops front points once the front fills
  // the population; the archive never does (its hypervolume is monotone).
  std::vector<FrontPoint> archive;
  for (int g = 0; g < ps.gens && !run.Stopped(); ++g) {
    pagmo::population next;
    try {
      next = algo.evolve(pop);
    } catch (const std::exception&) {
      if (run.Stopped()) break;  // pagmo may object to the NaN objectives of a skipped batch
      throw;
    }
    if (run.Stopped()) break;  // a generation cut short is discarded whole
    pop = std::move(next);
    std::vector<FrontPoint> pts = archive;
    for (FrontPoint& p : evaluated(pop)) pts.push_back(std::move(p));
    archive = NonDominated(pts);
    res.hv_history.push_back(Hypervolume(Objectives(archive), res.ref_point));
    res.front_size_history.push_back(archive.size());
    if (o.on_generation) o.on_generation(g + 1, res.hv_history.back(), archive.size());
  }
  // Stopped before a generation completed: the front of what was evaluated.
  if (archive.empty()) archive = NonDominated(evaluated(pop));
  res.evaluations = state->evals.load();
  // Final population with full metrics (from the cache: the fitness keeps only objectives).
  const std::vector<FrontPoint> pop_points = evaluated(pop);
  res.population = cluster::DistributedMap<FrontPoint>(static_cast<long>(pop_points.size()), o.threads, [&](long i) {
    return MakePoint(obj, pop_points[static_cast<size_t>(i)].x, run.ps.objectives, res.paper, &state->cache);
  });
  std::vector<pagmo::vector_double> fs;
  for (const auto& p : res.population) fs.push_back(p.f);
  const auto ranks = std::get<3>(pagmo::fast_non_dominated_sorting(fs));
  for (size_t i = 0; i < res.population.size(); ++i) res.population[i].rank = static_cast<int>(ranks[i]);
  std::stable_sort(res.population.begin(), res.population.end(), [](const FrontPoint& a, const FrontPoint& b) {
    return a.rank != b.rank ? a.rank < b.rank : a.f < b.f;
  });
  // The evolutionary front is the archive, re-evaluated for its full metrics.
  res.evolution_front = cluster::DistributedMap<FrontPoint>(static_cast<long>(archive.size()), o.threads, [&](long i) {
    return MakePoint(obj, archive[static_cast<size_t>(i)].x, run.ps.objectives, res.paper, &state->cache);
  });
  res.evolution_front = NonDominated(res.evolution_front);
  const std::string method(ToString(ps.algorithm));
  for (FrontPoint& p : res.evolution_front) p.method = method;
  for (FrontPoint& p : res.population) p.method = method;
  res.evolution_hypervolume = Hypervolume(Objectives(res.evolution_front), res.ref_point);
  res.settings = {{"algorithm", method}, {"library", "pagmo " PAGMO_VERSION}, {"pop", ps.pop}, {"gens", ps.gens},
                  {"seed", ps.seed}, {"initial_population", "seeded uniform in the bounds, plus the paper's gains"},
                  {"front", "external archive of every non-dominated point evaluated"}};
  if (ps.algorithm == ParetoAlgorithm::kNsga2) res.settings["parameters"] = {{"cr", 0.95}, {"eta_c", 10.0}, {"m", 0.01}, {"eta_m", 50.0}};
}

// Phase 2: minimize objective 1 subject to objective 2 <= eps (and the
// [pareto] constraints), eps spaced evenly over the front's range of
// objective 2.
//   After an evolutionary front: each point is a short local solve (one
//   restart of eps_evals evaluations) from the evolutionary point with the
//   lowest objective 1 among those within the bound, so the sweep polishes
//   the front where the evolution left it; the points are independent, so
//   they run in parallel, and each result depends only on its index.
//   Alone (--algorithm eps-constraint): continuation from the tightest
//   bound up, each point starting from the previous solution (restart 0)
//   and from seeded random points (restarts 1..2, on threads).
void EpsilonSweep(Run& run, const RunCase& rc, const ControllerGains& paper, const TuningSpec& tuning) {
  const ParetoSpec& ps = run.ps;
  const ParetoOptions& o = run.o;
  ParetoResult& res = run.res;
  const bool polish = !res.evolution_front.empty();
  double lo, hi;
  if (polish) {
    lo = res.evolution_front.front().f[1];
    hi = res.evolution_front.back().f[1];
    for (const auto& p : res.evolution_front) lo = std::min(lo, p.f[1]), hi = std::max(hi, p.f[1]);
  } else {
    lo = 0.5 * res.paper[1];
    hi = 1.5 * res.paper[1];
  }
  hi = std::min(hi, res.ref_point[1]);
  const int n = ps.eps_points;
  auto bound = [&](int k) { return lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(n - 1); };
  auto solve = [&](int k, const std::vector<double>& start, int restarts, int threads) {
    TuningSpec t2 = tuning;
    t2.cost = {{ps.objectives[0], 1.0}};
    t2.constraints = ps.constraints;
    t2.constraints.push_back({ps.objectives[1], bound(k), false});
    const Objective o2(rc, paper, t2);
    TuneOptions to;
    to.optimizer = OptimizerName{};  // the default pipeline
    to.max_evals = polish ? ps.eps_evals : std::max(ps.eps_evals, 1000L);  // alone, a sweep needs a real search
    to.restarts = restarts;
    to.threads = threads;
    to.seed = ps.seed + static_cast<std::uint64_t>(k);
    to.start = start;
    to.stop = o.stop;
    const TuneResult tr = Tune(o2, to);
    FrontPoint p = MakePoint(*run.obj, tr.x, ps.objectives, res.paper);
    p.feasible = tr.found_feasible && p.feasible;
    p.method = "eps-constraint";
    return std::pair{p, tr.evaluations};
  };
  std::vector<FrontPoint> eps_pts;
  long used = 0;
  if (polish) {
    int finished = 0;
    std::mutex progress;  // the callback prints; one thread at a time
    // One point per bound: on threads, and under MPI across ranks.
    const auto solved = cluster::DistributedMap<std::optional<std::pair<FrontPoint, long>>>(n, o.threads, [&](long k) {
      if (run.Stopped()) return std::optional<std::pair<FrontPoint, long>>();
      // The evolutionary point that is best in objective 1 within this bound (feasible from the start).
      const FrontPoint* from = nullptr;
      for (const FrontPoint& p : res.evolution_front)
        if (p.f[1] <= bound(static_cast<int>(k)) && (!from || p.f[0] < from->f[0])) from = &p;
      auto point = solve(static_cast<int>(k), from ? from->x : run.obj->start(), 1, 1);
      if (o.on_eps_point) {
        const std::lock_guard<std::mutex> lock(progress);
        o.on_eps_point(++finished, n);
      }
      return std::optional<std::pair<FrontPoint, long>>(std::move(point));
    });
    for (const auto& s : solved)
      if (s) {
        eps_pts.push_back(s->first);
        used += s->second;
      }
  } else {
    std::vector<double> warm = run.obj->start();
    for (int k = 0; k < n && !run.Stopped(); ++k) {
      auto [p, e] = solve(k, warm, 3, o.threads);
      if (p.feasible) warm = p.x;
      eps_pts.push_back(p);
      used += e;
      if (o.on_eps_point) o.on_eps_point(k + 1, n);
    }
  }
  res.evaluations += used;
  res.eps_front = NonDominated(eps_pts);
  res.eps_hypervolume = Hypervolume(Objectives(res.eps_front), res.ref_point);
  if (ps.algorithm == ParetoAlgorithm::kEpsConstraint) {
    res.population = eps_pts;
    res.settings = {{"algorithm", "eps-constraint"}, {"points", ps.eps_points}, {"evaluations_per_point", std::max(ps.eps_evals, 1000L)},
                    {"solver", "armtune default pipeline (COBYLA restarts + AUGLAG polish), continuation from the tightest bound"}};
  }
}

// The front every method found, together: the non-dominated union. A point
// both methods found (equal objectives) keeps the evolutionary one, which
// comes first.
void UniteFronts(Run& run) {
  ParetoResult& res = run.res;
  std::vector<FrontPoint> all = res.evolution_front;
  all.insert(all.end(), res.eps_front.begin(), res.eps_front.end());
  res.front = NonDominated(all);
  res.hypervolume = Hypervolume(Objectives(res.front), res.ref_point);
}

// Phase 3: knee, lowest first objective under limits, dominance of the paper's gains.
void DecisionSupport(Run& run) {
  ParetoResult& res = run.res;
  res.knee = Knee(res.front, res.ref_point);
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < res.front.size(); ++k) {
    bool ok = true;
    for (const MetricLimit& l : run.ps.best_under) {
      const double limit = l.relative ? l.value * MetricValue(run.obj->paper_metrics(), l.metric) : l.value;
      ok = ok && MetricValue(res.front[k].metrics, l.metric) <= limit;
    }
    if (ok && !run.ps.best_under.empty() && res.front[k].f[0] < best) best = res.front[k].f[0], res.best_under = static_cast<int>(k);
  }
  double balance = -std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < res.front.size(); ++k) {
    if (!Dominates(res.front[k].f, res.paper)) continue;
    double worst = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < res.paper.size(); ++i) worst = std::min(worst, (res.paper[i] - res.front[k].f[i]) / res.paper[i]);
    if (worst > balance) balance = worst, res.dominates_paper = static_cast<int>(k);
  }
}

}  // namespace

ParetoResult RunPareto(const RunCase& rc, const ControllerGains& paper, const TuningSpec& tuning, const ParetoSpec& ps,
                       const ParetoOptions& o) {
  if (ps.objectives.size() < 2 || ps.objectives.size() > 4) throw InputError("--objectives: give 2 to 4 metrics");
  if (ps.algorithm == ParetoAlgorithm::kEpsConstraint && ps.objectives.size() != 2)
    throw InputError(fmt::format("--algorithm eps-constraint: needs exactly 2 objectives, got {}", ps.objectives.size()));
  // The objective carries the [pareto] constraints (the objectives themselves stay free).
  TuningSpec t = tuning;
  t.cost = {{ps.objectives[0], 1.0}};
  t.constraints = ps.constraints;
  Run run{ps, o, std::make_shared<const Objective>(rc, paper, t), {}};
  ParetoResult& res = run.res;
  res.objectives = ps.objectives;
  for (MetricKey k : ps.objectives) res.paper.push_back(MetricValue(run.obj->paper_metrics(), k));
  for (double v : res.paper) res.ref_point.push_back(ps.ref_factor * v);
  const bool alone = ps.algorithm == ParetoAlgorithm::kEpsConstraint;
  if (!alone) Evolve(run);
  if (ps.objectives.size() == 2 && (alone || ps.cross_check) && !run.Stopped())
    EpsilonSweep(run, rc, paper, tuning);
  UniteFronts(run);
  DecisionSupport(run);
  res.interrupted = run.Stopped();
  return std::move(res);
}

}  // namespace armtune

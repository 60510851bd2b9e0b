// The Python module `armtune` (SPEC section 13): the engine of the command
// line, numpy in and numpy out. Every call goes through the same functions
// the commands use (problem loading, SimulateCase, Objective, RunTune,
// RunCompare, RunPareto, VerifyTuneReport), so the numbers are the CLI's,
// bit for bit. Long calls run with the GIL released on a worker thread while
// the calling thread polls for Ctrl-C; a KeyboardInterrupt stops the engine
// within one evaluation.
#include <dlfcn.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "common/error.h"
#include "common/parallel.h"
#include "cost/metric_key.h"
#include "io/json_file.h"
#include "problem/problem_file.h"
#include "report/compare_report.h"
#include "report/excite_report.h"
#include "report/identify_report.h"
#include "report/gains_json.h"
#include "report/report_folder.h"
#include "report/tune_report.h"
#include "runs/requests.h"
#include "runs/tune_runs.h"
#include "sim/trajectory_recorder.h"
#include "tune/gain_codec.h"
#include "tune/objective.h"
#include "tune/versions.h"
#ifdef ARMTUNE_HAVE_PAGMO
#include "pareto/pareto.h"
#include "runs/pareto_runs.h"
#include "report/pareto_report.h"
#endif

namespace py = pybind11;
using namespace armtune;

namespace {

// ---- JSON <-> Python ----
py::object ToPy(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& e : j) l.append(ToPy(e));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = ToPy(*it);
      return d;
    }
    default: return py::none();
  }
}

nlohmann::json FromPy(py::handle h) {
  if (h.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(h)) return h.cast<bool>();
  if (py::isinstance<py::int_>(h)) return h.cast<long long>();
  if (py::isinstance<py::float_>(h)) return h.cast<double>();
  if (py::isinstance<py::str>(h)) return h.cast<std::string>();
  if (py::isinstance<py::array>(h) || py::hasattr(h, "tolist")) return FromPy(h.attr("tolist")());
  if (py::isinstance<py::dict>(h)) {
    nlohmann::json j = nlohmann::json::object();
    for (auto item : h.cast<py::dict>()) j[py::str(item.first).cast<std::string>()] = FromPy(item.second);
    return j;
  }
  if (py::isinstance<py::sequence>(h)) {
    nlohmann::json j = nlohmann::json::array();
    for (auto item : h.cast<py::sequence>()) j.push_back(FromPy(item));
    return j;
  }
  throw InputError(fmt::format("gains: cannot read a {} (expected a dict of numbers and arrays)",
                               py::str(py::type::of(h).attr("__name__")).cast<std::string>()));
}

ControllerKind Kind(const std::string& name) {
  ControllerKind k;
  if (!ParseControllerKind(name, &k)) throw InputError(fmt::format("controller = \"{}\": expected pid or pid-smc", name));
  return k;
}

// The command line's ranges (its CLI11 validators): threads 1 .. kMaxThreads,
// max_evals 0 .. 1e8, seed 0 .. 2^53; -1 (and 0 for threads) = the
// problem's value, as the flag left out.
int CheckThreads(int threads) {
  if (threads < -1 || threads > kMaxThreads)
    throw InputError(fmt::format("threads = {}: expected 1 to {} (0 or -1: the problem's [..] threads, else all cores)",
                                 threads, kMaxThreads));
  return threads;
}
long CheckMaxEvals(long max_evals) {
  if (max_evals < -1 || max_evals > 100000000)
    throw InputError(fmt::format("max_evals = {}: expected 0 to 1e8 (0: the optimizer's default; -1: the problem's)", max_evals));
  return max_evals;
}
long long CheckSeed(long long seed) {
  if (seed < -1 || seed > 9007199254740992LL)
    throw InputError(fmt::format("seed = {}: expected 0 to 2^53 (-1: the problem's)", seed));
  return seed;
}
// A decision vector or matrix: real numbers only (booleans and integers are
// taken as doubles; complex, strings and objects are refused, rather than
// cast with their imaginary part dropped).
void CheckReal(const py::array& x, const char* what) {
  const char kind = x.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw InputError(fmt::format("{}: expected an array of real numbers, got dtype {}", what,
                                 py::str(x.dtype()).cast<std::string>()));
}

// Runs f on a worker thread with the GIL released; the calling thread polls
// for signals every 50 ms. On Ctrl-C `stop` is set, the worker finishes its
// current evaluation, and KeyboardInterrupt is raised.
template <class F>
auto Interruptible(std::atomic<bool>& stop, F&& f) -> decltype(f()) {
  py::gil_scoped_release release;
  auto fut = std::async(std::launch::async, std::forward<F>(f));
  while (fut.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) {
      stop.store(true);
      {
        py::gil_scoped_release again;
        fut.wait();
      }
      throw py::error_already_set();
    }
  }
  return fut.get();
}

// Where this module lives, and the folders above it: Problem.paper_set looks
// for <root>/share/armtune in each (a build tree's <build>/python/armtune.so,
// or <prefix>/lib/python3/dist-packages/armtune.so once installed).
std::vector<std::filesystem::path> ModuleRoots() {
  std::vector<std::filesystem::path> roots;
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&ModuleRoots), &info) && info.dli_fname) {
    std::filesystem::path p = std::filesystem::absolute(info.dli_fname).parent_path();
    for (int up = 0; up < 5 && !p.empty(); ++up, p = p.parent_path()) roots.push_back(p);
  }
  return roots;
}

py::dict SimulateDict(const ProblemSpec& spec, ControllerKind kind, const ControllerGains& gains) {
  TrajectoryRecorder rec;
  SimResult r;
  {
    py::gil_scoped_release release;
    r = SimulateCase(spec.Case(), gains, &rec);
  }
  const int n = rec.joints();
  const auto& rows = rec.rows();
  const auto m = static_cast<py::ssize_t>(rows.size());
  py::array_t<double> t(m);
  std::vector<py::array_t<double>> groups;
  for (int g = 0; g < 6; ++g) groups.emplace_back(std::vector<py::ssize_t>{m, n});
  auto tv = t.mutable_unchecked<1>();
  for (py::ssize_t k = 0; k < m; ++k) {
    const auto& row = rows[static_cast<size_t>(k)];
    tv(k) = row[0];
    for (int g = 0; g < 6; ++g) {
      auto a = groups[static_cast<size_t>(g)].mutable_unchecked<2>();
      for (int i = 0; i < n; ++i) a(k, i) = row[static_cast<size_t>(1 + g * n + i)];
    }
  }
  py::dict d;
  d["controller"] = std::string(ToString(kind));
  d["gains"] = ToPy(GainsToJson(gains));
  d["t"] = t;
  const char* names[] = {"x", "q", "dq", "tau", "e", "q_d"};
  for (int g = 0; g < 6; ++g) d[names[g]] = groups[static_cast<size_t>(g)];
  d["metrics"] = r.status.ok() ? ToPy(MetricsToJson(r.metrics)) : py::none();
  d["completed"] = r.status.ok();
  d["status"] = r.status.ok() ? std::string("completed") : r.status.reason;
  d["rhs_evals"] = r.rhs_evals;
  return d;
}

class Problem {
 public:
  explicit Problem(ProblemSpec spec) : spec_(std::make_shared<const ProblemSpec>(std::move(spec))) {}

  static Problem Load(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError(fmt::format("{}: no such file", path));
    return Problem(LoadProblemFile(path));
  }
  static Problem PaperSet(int n) { return Problem(LoadPaperSet(n, ModuleRoots(), fmt::format("paper_set({})", n))); }

  const ProblemSpec& spec() const { return *spec_; }

  ControllerGains Gains(const py::object& gains, ControllerKind kind) const {
    if (gains.is_none()) return spec_->PaperGains(kind);
    return GainsFromJson(FromPy(gains), kind, "gains", spec_->joints());
  }

  py::dict Simulate(const py::object& gains, const std::string& controller) const {
    const ControllerKind kind = Kind(controller);
    return SimulateDict(*spec_, kind, Gains(gains, kind));
  }

  std::vector<std::string> DecisionNames(const std::string& controller) const {
    return GainCodec(spec_->PaperGains(Kind(controller)), spec_->tuning).names();
  }

  py::object Decode(const py::array& raw, const std::string& controller) const {
    CheckReal(raw, "decode");
    const auto x = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
    const GainCodec codec(spec_->PaperGains(Kind(controller)), spec_->tuning);
    if (x.ndim() != 1 || x.shape(0) != codec.size())
      throw InputError(fmt::format("decode: expected a vector of {} entries ({})", codec.size(), fmt::join(codec.names(), ", ")));
    for (py::ssize_t i = 0; i < x.shape(0); ++i)
      if (!std::isfinite(x.data()[i]))
        throw InputError(fmt::format("decode: x[{}] ({}) = {} is not a finite number", i, codec.names()[static_cast<size_t>(i)],
                                     x.data()[i]));
    return ToPy(GainsToJson(codec.Decode(x.data())));
  }

  py::dict Evaluate(const py::array& raw, const std::string& controller, int threads) const {
    CheckReal(raw, "evaluate");
    CheckThreads(threads);
    const auto x = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
    const Objective& obj = ObjectiveOf(Kind(controller));
    if (x.ndim() != 2 || x.shape(1) != obj.num_params())
      throw InputError(fmt::format("evaluate: expected a matrix of shape (rows, {}) with columns {}, got shape ({})",
                                   obj.num_params(), fmt::join(obj.codec().names(), ", "),
                                   x.ndim() == 2 ? fmt::format("{}, {}", x.shape(0), x.shape(1)) : fmt::format("ndim {}", x.ndim())));
    const long rows = static_cast<long>(x.shape(0));
    const int d = obj.num_params();
    std::vector<Evaluation> ev(static_cast<size_t>(rows));
    std::vector<double> data(x.data(), x.data() + rows * d);
    std::atomic<bool> stop{false};
    const int nt = ResolveThreads(threads, 0);
    Interruptible(stop, [&] {
      ParallelFor(rows, nt, [&](long i) {
        if (stop.load()) return;
        ev[static_cast<size_t>(i)] = obj.Evaluate(data.data() + i * d);
      });
      return 0;
    });
    py::dict out;
    const std::vector<MetricKey> keys = AllMetricKeys();
    for (MetricKey k : keys) {
      py::array_t<double> a(rows);
      auto v = a.mutable_unchecked<1>();
      for (long i = 0; i < rows; ++i) {
        const Evaluation& e = ev[static_cast<size_t>(i)];
        v(i) = e.ok ? MetricValue(e.metrics, k) : std::numeric_limits<double>::quiet_NaN();
      }
      out[py::str(std::string(ToString(k)))] = a;
    }
    py::array_t<double> cost(rows);
    py::array_t<bool> feasible(rows), completed(rows);
    for (long i = 0; i < rows; ++i) {
      cost.mutable_at(i) = ev[static_cast<size_t>(i)].cost;
      feasible.mutable_at(i) = ev[static_cast<size_t>(i)].feasible;
      completed.mutable_at(i) = ev[static_cast<size_t>(i)].ok;
    }
    out["cost"] = cost;
    out["feasible"] = feasible;
    out["completed"] = completed;
    return out;
  }

  py::object Tune(const std::string& controller, long max_evals, long long seed, int threads, bool robust,
                const std::string& optimizer, const std::string& out) const {
    TuneRequest rq;
    rq.kind = Kind(controller);
    rq.robust = robust;
    if (!optimizer.empty()) rq.optimizer = ParseOptimizerName(optimizer, "optimizer");
    rq.max_evals = CheckMaxEvals(max_evals);
    rq.seed = CheckSeed(seed);
    rq.threads = CheckThreads(threads);
    std::optional<ReportFolder> folder;
    if (!out.empty()) folder.emplace(out);  // a bad folder fails now, not after the search
    std::atomic<bool> stop{false};
    rq.stop = &stop;
    TuneRun tr = Interruptible(stop, [&] { return RunTune(*spec_, rq); });
    const TuneReportInput in = tr.ReportInput(*spec_, LibraryVersions());
    if (folder) {
      WriteTuneReport(*folder, in, tr.Timing());
      folder->Commit();
    }
    return ToPy(TuneReportJson(in));
  }

  py::object Compare(const std::vector<std::string>& tuned, const std::optional<std::vector<std::string>>& scenarios,
                   int threads, const std::string& out) const {
    CompareRequest request;
    request.tuned = tuned;
    if (scenarios) request.scenarios = ParseScenarios(*scenarios, "scenarios");
    request.threads = CheckThreads(threads);
    request.keep_samples = !out.empty();
    std::atomic<bool> stop{false};
    request.stop = &stop;
    const CompareRun run = ResolveCompare(*spec_, request);
    std::optional<ReportFolder> folder;
    if (!out.empty()) folder.emplace(out);
    const CompareResult res = Interruptible(stop, [&] { return RunCompare(*spec_, run, request); });
    if (folder) {
      WriteCompareReport(*folder, *spec_, res);
      folder->Commit();
    }
    return ToPy(CompareJson(*spec_, res));
  }

  // SPEC section 14, through the command's own run and report functions.
  py::object Identify(const std::string& log, const std::string& validate, int threads, const std::string& out) const {
    IdentifyRequest request;
    request.log = log;
    request.validate = validate;
    request.threads = CheckThreads(threads);
    const ident::Identification id = RunIdentify(*spec_, request);
    if (!out.empty()) {
      ReportFolder folder(out);
      WriteIdentifyReport(folder, *spec_, id, LibraryVersions());
      folder.Commit();
    }
    return ToPy(IdentifyJson(*spec_, id, LibraryVersions()));
  }
  py::object Excite(const std::string& out) const {
    const ident::Excitation e = RunExcite(*spec_, 0);
    if (!out.empty()) {
      ReportFolder folder(out);
      WriteExciteReport(folder, *spec_, e);
      folder.Commit();
    }
    return ToPy(ExcitationJson(*spec_, e));
  }

#ifdef ARMTUNE_HAVE_PAGMO
  py::object Pareto(const std::string& controller, const std::optional<std::vector<std::string>>& objectives, int pop,
                  int gens, long long seed, int threads, bool cross_check, const std::string& out) const {
    const ControllerKind kind = Kind(controller);
    ProblemSpec spec = *spec_;
    ParetoRequest request;
    if (objectives) request.objectives = ParseObjectives(spec, *objectives, "objectives");
    request.pop = pop;
    request.gens = gens;
    request.seed = CheckSeed(seed);
    request.cross_check = cross_check;
    spec.pareto = ResolvePareto(spec, request);
    const ParetoSpec& ps = spec.pareto;
    ParetoOptions o;
    o.threads = ResolveThreads(CheckThreads(threads), ps.threads);
    std::optional<ReportFolder> folder;
    if (!out.empty()) folder.emplace(out);
    std::atomic<bool> stop{false};
    o.stop = &stop;
    ParetoResult r = Interruptible(stop, [&] { return RunPareto(spec.Case(), spec.PaperGains(kind), spec.tuning, ps, o); });
    const nlohmann::json j = ParetoFrontJson(spec, kind, r, LibraryVersions());
    if (folder) {
      const std::optional<PairedRuns> knee = ParetoKneeRun(spec, kind, r);
      WriteParetoReport(*folder, spec, kind, r, knee ? &*knee : nullptr, LibraryVersions(), {{"threads", o.threads}});
      folder->Commit();
    }
    py::dict d = ToPy(j).cast<py::dict>();
    // The front as an array: one row per point, its objectives in order.
    py::array_t<double> f(std::vector<py::ssize_t>{static_cast<py::ssize_t>(r.front.size()),
                                                   static_cast<py::ssize_t>(ps.objectives.size())});
    auto fv = f.mutable_unchecked<2>();
    for (size_t i = 0; i < r.front.size(); ++i)
      for (size_t k = 0; k < ps.objectives.size(); ++k) fv(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(k)) = r.front[i].f[k];
    d["front_objectives"] = f;
    return d;
  }
#endif

 private:
  // The objective of a controller, built once (it evaluates the reference
  // gains) and shared by every evaluate call; Evaluate is const and thread-safe.
  const Objective& ObjectiveOf(ControllerKind kind) const {
    auto& slot = objectives_[kind == ControllerKind::kPid ? 0 : 1];
    if (!slot) slot = std::make_shared<const Objective>(spec_->Case(), spec_->PaperGains(kind), spec_->tuning);
    return *slot;
  }

  std::shared_ptr<const ProblemSpec> spec_;
  mutable std::array<std::shared_ptr<const Objective>, 2> objectives_;
};

}  // namespace

PYBIND11_MODULE(armtune, m) {
  m.doc() = R"(armtune: measured, reproducible gain tuning for PID and PID-SMC control of robot arms.

The engine of the `armtune` command line, numpy in and numpy out:

    import armtune
    p = armtune.Problem.paper_set(2)          # or armtune.Problem.load("problems/puma560.toml")
    run = p.simulate(controller="pid-smc")    # time series (numpy) and metrics (dict)
    report = p.tune(max_evals=200)            # what `armtune tune` reports
    ev = p.evaluate(X)                        # every metric of each row of a decision matrix

Numbers equal the command line's bit for bit. Bad input raises armtune.InputError
(a ValueError) with the command line's message; Ctrl-C raises KeyboardInterrupt.)";
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<OutputError>(m, "OutputError", PyExc_OSError);
  m.attr("__version__") = ARMTUNE_VERSION;

  py::class_<Problem>(m, "Problem", "A problem file as loaded: the arm, the task, the reference gains and every setting.")
      .def_static("load", &Problem::Load, py::arg("path"), "Reads a problem file (TOML). Raises InputError naming the file and key.")
      .def_static("paper_set", &Problem::PaperSet, py::arg("n"),
                  "The paper's parameter set n (problems/setN.toml from the working folder, $ARMTUNE_DATA_DIR or the "
                  "data folder beside the module).")
      .def_property_readonly("name", [](const Problem& p) { return p.spec().name; }, "The problem's title.")
      .def_property_readonly("source", [](const Problem& p) { return p.spec().source; }, "The file it was read from.")
      .def_property_readonly("joints", [](const Problem& p) { return p.spec().joints(); }, "N, the arm's joint count.")
      .def_property_readonly("joint_names", [](const Problem& p) { return p.spec().joint_names(); }, "The joints' names.")
      .def_property_readonly("sha256", [](const Problem& p) { return p.spec().IdentityHash(); },
                             "The problem's identity, as reports carry it.")
      .def("paper_gains", [](const Problem& p, const std::string& c) { return ToPy(GainsToJson(p.spec().PaperGains(Kind(c)))); },
           py::arg("controller") = "pid-smc", "The problem's own gains of a controller, as a dict.")
      .def("decision_names", &Problem::DecisionNames, py::arg("controller") = "pid-smc",
           "The columns of evaluate's decision matrix (Kp1 Kd1 Ki1 ... [Ksal sigma]), in the search space of "
           "[tuning] (log10 of the gains unless log_scale = false).")
      .def("simulate", &Problem::Simulate, py::arg("gains") = py::none(), py::arg("controller") = "pid-smc",
           R"(One closed-loop run, as `armtune simulate --json` reports it.

gains: None (the problem's own), or a dict with the keys of a [gains.*] table
(kp, kd, ki, and k_sal, sigma for pid-smc), values numbers, lists or arrays.
Returns a dict: t (n,), x, q, dq, tau, e, q_d (n, N) on the metric grid, metrics
(dict of the SPEC section 4/9 metrics, None if the run did not complete),
completed, status, rhs_evals, gains, controller.)")
      .def("decode", &Problem::Decode, py::arg("x"), py::arg("controller") = "pid-smc",
           "The gains (a dict, as simulate takes them) of one decision vector: what evaluate runs for that row.")
      .def("evaluate", &Problem::Evaluate, py::arg("x"), py::arg("controller") = "pid-smc", py::arg("threads") = 0,
           R"(Every metric of each row of a decision matrix, in parallel with the GIL released.

x: array of shape (rows, len(decision_names(controller))).
Returns a dict of arrays of shape (rows,): each metric (NaN where the run did not
complete, inf for a settling time never reached), cost (as tune defines it),
feasible and completed (bool).)")
      .def("tune", &Problem::Tune, py::arg("controller") = "pid-smc", py::arg("max_evals") = -1, py::arg("seed") = -1,
           py::arg("threads") = -1, py::arg("robust") = false, py::arg("optimizer") = "", py::arg("out") = "",
           R"(Tunes the gains of a controller, as `armtune tune` does; returns its report.json as a dict.

-1 / "" keep the problem's [tuning] settings. out: a folder to write the report
to (the same transactional folders as the command line).)")
      .def("compare", &Problem::Compare, py::arg("tuned") = std::vector<std::string>{}, py::arg("scenarios") = py::none(),
           py::arg("threads") = 0, py::arg("out") = "",
           "The problem's own gains and the tuned gains of the given tuning reports under each scenario, as "
           "`armtune compare --json` reports it.")
      .def("identify", &Problem::Identify, py::arg("log"), py::arg("validate") = "", py::arg("threads") = 0,
           py::arg("out") = "",
           "The arm's base and physically consistent parameters from a CSV log of t, q and tau, as `armtune "
           "identify` reports it (report.json as a dict); out: a folder for the whole report.")
      .def("excite", &Problem::Excite, py::arg("out") = "",
           "An exciting trajectory for identification, as `armtune excite` reports it (excitation.json as a dict).")
#ifdef ARMTUNE_HAVE_PAGMO
      .def("pareto", &Problem::Pareto, py::arg("controller") = "pid-smc", py::arg("objectives") = py::none(),
           py::arg("pop") = 0, py::arg("gens") = 0, py::arg("seed") = -1, py::arg("threads") = 0,
           py::arg("cross_check") = true, py::arg("out") = "",
           "The Pareto front of 2 to 4 metrics, as `armtune pareto` reports it (front.json as a dict), plus "
           "front_objectives: the front as an array of shape (points, objectives).")
#endif
      .def("__repr__", [](const Problem& p) { return fmt::format("<armtune.Problem '{}' ({}, N = {})>", p.spec().name, p.spec().source, p.spec().joints()); });

  m.def("verify", [](const std::string& path) {
        std::atomic<bool> stop{false};
        return Interruptible(stop, [&] { return RunVerify(path).fails; });
      }, py::arg("path"),
        "Re-simulates a tuning report and checks every number in it; returns the list of failures (empty: verified).");
}

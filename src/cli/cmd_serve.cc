// armtune serve (--set N | --problem FILE) [--port P] [--bind ADDR] [--open]
//
// The tuner in a browser (SPEC section 15): an HTTP server in the binary
// (cpp-httplib, Debian's libcpp-httplib-dev: a maintained embeddable server
// with a thread pool, request size limits and pre-routing hooks, so that
// armtune writes no HTTP parsing of its own) serving one page and a small
// JSON API over the engine the commands use. A gain change is simulated by
// SimulateGains, the run `simulate` makes of the same gains, so every number
// the page shows is the CLI's.
//
// Security: it binds 127.0.0.1 unless --bind says otherwise; every request
// needs the random token of the printed URL (as ?token= or the cookie the
// page's first load sets); the Host header must name this server (DNS
// rebinding) and an Origin, when sent, must be this server's (cross-site
// requests); bodies are bounded; the server opens only its own fixed files
// (the page, its script, the chart library), never a path a request names.
#include <openssl/crypto.h>
#include <openssl/rand.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cmath>
#include <functional>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "common/error.h"
#include "common/name_value.h"
#include "common/parallel.h"
#include "io/json_file.h"
#include "report/compare_report.h"
#include "report/gains_json.h"
#include "report/report_folder.h"
#include "report/simulate_report.h"
#include "report/tune_report.h"
#include "runs/requests.h"
#ifdef ARMTUNE_HAVE_PAGMO
#include "pareto/pareto.h"
#include "report/pareto_report.h"
#include "runs/pareto_runs.h"
#endif
#include "runs/tune_runs.h"
#include "tune/gain_codec.h"
#include "tune/versions.h"

// Last: it includes <resolv.h>, whose macro _res breaks Eigen's headers after it.
#include <httplib.h>

extern char** environ;

namespace armtune::cli {
namespace {

namespace fs = std::filesystem;

struct ServeOptions {
  ProblemArgs problem;
  std::string bind = "127.0.0.1";
  int port = 8765;
  bool open = false;
};

constexpr size_t kMaxBody = 64 * 1024;  // a request body: a gain vector is under 1 kB
constexpr long kMaxChartPoints = 500;   // points per trace sent to the page (a chart is some 500 pixels wide)

std::string NewToken() {
  unsigned char bytes[16];
  if (RAND_bytes(bytes, sizeof bytes) != 1) throw std::runtime_error("serve: OpenSSL gave no random bytes for the token");
  std::string hex;
  for (unsigned char b : bytes) hex += fmt::format("{:02x}", b);
  return hex;
}

// The page's folder: share/armtune/web beside the binary (installed:
// <prefix>/share/armtune/web; a build tree: <build>/share/armtune/web).
fs::path WebFolder() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (const fs::path& root : {exe.parent_path().parent_path(), exe.parent_path()})
      if (fs::exists(root / "share/armtune/web/index.html", ec)) return root / "share/armtune/web";
  throw std::runtime_error("serve: the page's folder share/armtune/web is not beside the binary (reinstall armtune)");
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("serve: cannot read " + p.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

#ifdef ARMTUNE_HAVE_PAGMO
constexpr bool kCanRunPareto = true;
#else
constexpr bool kCanRunPareto = false;
#endif

// j[key] of a const JSON value without operator[]'s undefined behaviour for
// a key that is not there (a crash found by the browser test): a missing key,
// or a j that is no object, reads as null.
const nlohmann::json& At(const nlohmann::json& j, const char* key) {
  static const nlohmann::json kNull;
  if (!j.is_object()) return kNull;
  const auto it = j.find(key);
  return it == j.end() ? kNull : *it;
}

// Thrown for a second compare while one runs: 409 with its text.
struct Busy : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class App {
 public:
  App(ProblemSpec spec, std::string token) : spec_(std::move(spec)), token_(std::move(token)) {
    for (ControllerKind k : {ControllerKind::kPid, ControllerKind::kPidSmc})
      if (spec_.HasGains(k)) codecs_.emplace(k, GainCodec(spec_.PaperGains(k), spec_.tuning));
    if (codecs_.empty()) throw InputError(fmt::format("serve: {} has no [gains.pid] or [gains.pid-smc] to start from", spec_.source));
  }

  void Allow(const std::string& host) {
    hosts_.push_back(host);
    origins_.push_back("http://" + host);
  }
  const std::string& token() const { return token_; }

  // Whether the request may be served: its Host names this server, its
  // Origin (if any) is this server's, and it carries the token.
  std::string Refusal(const httplib::Request& req) const {
    const std::string host = req.get_header_value("Host");
    if (std::find(hosts_.begin(), hosts_.end(), host) == hosts_.end()) return "the Host header does not name this server";
    const std::string origin = req.get_header_value("Origin");
    if (!origin.empty() && std::find(origins_.begin(), origins_.end(), origin) == origins_.end())
      return "a request from another origin";
    std::string given = req.has_param("token") ? req.get_param_value("token") : std::string();
    if (given.empty()) {
      const std::string cookies = req.get_header_value("Cookie");
      const std::string key = "armtune_token=";
      for (size_t at = cookies.find(key); at != std::string::npos; at = cookies.find(key, at + 1))
        if (at == 0 || cookies[at - 1] == ' ' || cookies[at - 1] == ';') {
          given = cookies.substr(at + key.size(), token_.size());
          break;
        }
    }
    if (given.size() != token_.size() || CRYPTO_memcmp(given.data(), token_.data(), token_.size()) != 0)
      return "no token, or a wrong one (open the URL armtune serve printed)";
    return {};
  }

  nlohmann::json Problem() const {
    nlohmann::json j;
    j["problem"] = spec_.source;
    j["joints"] = spec_.joint_names();
    nlohmann::json controllers = nlohmann::json::array();
    for (const auto& [kind, codec] : codecs_) {
      const ControllerGains ref = spec_.PaperGains(kind);
      nlohmann::json c;
      c["controller"] = ToString(kind);
      c["names"] = codec.names();
      std::vector<bool> log;
      for (int i = 0; i < codec.size(); ++i) log.push_back(codec.log_scaled(i));
      c["log_scaled"] = log;
      c["lower"] = codec.lower();
      c["upper"] = codec.upper();
      c["reference_x"] = codec.EncodeClamped(ref);
      c["reference_gains"] = GainsToJson(ref);
      c["reference_label"] = spec_.reference_label();
      controllers.push_back(c);
    }
    j["controllers"] = controllers;
    return j;
  }

  nlohmann::json Simulate(const nlohmann::json& body) {
    const ControllerKind kind = Kind(body);
    return Respond(body, kind, GainsOf(body, kind));
  }

  // compare's scenarios for the page's gains, beside the problem's own gains
  // (the rows `armtune compare` starts from): CompareJson, compare.json's object.
  nlohmann::json Compare(const nlohmann::json& body, const std::atomic<bool>* stop) {
    const ControllerKind kind = Kind(body);
    CompareRequest rq;
    rq.given.push_back({fmt::format("{} (page)", ToString(kind)), "page", kind, GainsOf(body, kind)});
    rq.keep_samples = false;
    rq.stop = stop;
    std::unique_lock lock(compare_mutex_, std::try_to_lock);
    if (!lock.owns_lock()) throw Busy("a compare is running: one at a time per server");
    const CompareResult r = RunCompare(spec_, ResolveCompare(spec_, rq), rq);
    if (r.interrupted) throw InputError("serve: compare stopped (the server is closing)");
    return CompareJson(spec_, r);
  }

  // --- Pareto fronts `armtune pareto` wrote for this problem, found in its
  // output folder (results/<problem>/pareto-*/front.json) and named by their
  // folder: a request names a listed front, never a path.
  nlohmann::json Fronts() const {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& [name, file] : FrontFiles()) {
      try {
        const nlohmann::json f = ReadFront(file);
        list.push_back({{"name", name}, {"controller", At(f, "controller")}, {"objectives", At(f, "objectives")},
                        {"points", At(f, "front").size()}});
      } catch (const InputError& e) {
        list.push_back({{"name", name}, {"error", e.what()}});
      }
    }
    return {{"fronts", list}, {"folder", DefaultOutDir(spec_, "").string()}, {"can_run", kCanRunPareto}};
  }
  nlohmann::json LoadFront(const nlohmann::json& body) const {
    const std::string name = body.is_object() && At(body, "name").is_string() ? At(body, "name").get<std::string>() : "";
    for (const auto& [listed, file] : FrontFiles())
      if (listed == name) return FrontForPage(ReadFront(file), file.string());
    throw InputError(fmt::format("serve: no front named '{}' in {} (the list /api/pareto gives)", name,
                                 DefaultOutDir(spec_, "").string()));
  }

  // --- searches (tune, pareto): one at a time per server, on a thread; the
  // progress read by the event stream.
  std::string StartTune(const nlohmann::json& body) {
    const ControllerKind kind = Kind(body);
    TuneRequest rq;
    rq.kind = kind;
    rq.max_evals = Integer(body, "max_evals", -1);
    rq.seed = Integer(body, "seed", -1);
    if (rq.max_evals == 0 || rq.max_evals < -1 || rq.max_evals > 1000000)
      throw InputError("serve: max_evals must be a whole number in [1, 1e6]");
    rq.stop = &job_stop_;
    return StartJob("tune", [this, rq] {
      Progress progress(this);
      auto run = std::make_shared<TuneRun>(RunTune(spec_, rq, [&](const TuneOptions& o) {
        budget_ = PlannedBudget(o);
        return &progress;
      }));
      const TuneResult& r = run->result;
      nlohmann::json result = {{"gains", GainsToJson(r.gains)},
                               {"x", codecs_.at(rq.kind).EncodeClamped(r.gains)},
                               {"evaluations", r.evaluations},
                               {"feasible", r.found_feasible},
                               {"interrupted", r.interrupted || job_stop_.load()},
                               {"controller", ToString(rq.kind)}};
      std::lock_guard guard(mutex_);
      tune_run_ = run;
      tune_kind_ = rq.kind;
      return result;
    });
  }

  // A Pareto search with the problem's [pareto] and the body's pop, gens,
  // seed and objectives (checked by the rules `armtune pareto` applies).
  std::string StartPareto(const nlohmann::json& body) {
#ifdef ARMTUNE_HAVE_PAGMO
    const ControllerKind kind = Kind(body);
    ParetoRequest rq;
    rq.pop = static_cast<int>(Integer(body, "pop", 0));
    rq.gens = static_cast<int>(Integer(body, "gens", 0));
    rq.seed = Integer(body, "seed", -1);
    if (body.contains("objectives")) {
      if (!At(body, "objectives").is_array()) throw InputError("serve: objectives must be a list of metric names");
      std::vector<std::string> names;
      for (const auto& v : At(body, "objectives"))
        names.push_back(v.is_string() ? v.get<std::string>() : std::string("(not a string)"));
      rq.objectives = ParseObjectives(spec_, names, "serve: objectives");
    }
    auto spec = std::make_shared<ProblemSpec>(spec_);
    spec->pareto = ResolvePareto(*spec, rq);
    return StartJob("pareto", [this, spec, kind] {
      const auto t0 = std::chrono::steady_clock::now();
      ParetoOptions o;
      o.threads = ResolveThreads(0, spec->pareto.threads);
      o.stop = &job_stop_;
      budget_ = spec->pareto.gens;
      o.on_generation = [this](int g, double hv, size_t) {
        progress_ = g;
        best_ = hv;
      };
      auto run = std::make_shared<ParetoRun>(ParetoRun{spec, kind, RunPareto(spec->Case(), spec->PaperGains(kind), spec->tuning, spec->pareto, o), 0, o.threads});
      if (run->result.interrupted) run->result.stopped_by = "the page's stop";
      run->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      nlohmann::json result = {{"front", FrontForPage(ParetoFrontJson(*spec, kind, run->result, LibraryVersions()), "")},
                               {"interrupted", run->result.interrupted}, {"controller", ToString(kind)}};
      std::lock_guard guard(mutex_);
      pareto_run_ = run;
      return result;
    });
#else
    (void)body;
    throw InputError("serve: this armtune was built without pagmo (no pareto command); load a front instead");
#endif
  }

  void StopJob() { job_stop_ = true; }
  void JoinJob() {
    job_stop_ = true;
    if (job_thread_.joinable()) job_thread_.join();
  }
  // One event of the search's stream.
  nlohmann::json JobStatus() {
    std::lock_guard lock(mutex_);
    nlohmann::json j = {{"job", job_}, {"progress", progress_.load()}, {"budget", budget_.load()},
                        {"done", job_done_.load()}, {"running", job_thread_.joinable() && !job_done_}};
    // A tune's evaluations and best feasible cost; a Pareto search's generations and hypervolume.
    j[job_ == "pareto" ? "generation" : "evaluations"] = progress_.load();
    const double best = best_.load();
    j[job_ == "pareto" ? "hypervolume" : "best"] = std::isfinite(best) ? nlohmann::json(best) : nlohmann::json(nullptr);
    if (job_done_) j["result"] = job_result_;
    return j;
  }

  // The last finished search's report folder, as the command writes it, in
  // the problem's default output folder (the only place the page writes):
  // a stopped search's beside it, named .interrupted, as after Ctrl-C.
  std::string Save(const nlohmann::json& body) {
    const std::string what = body.is_object() && At(body, "what").is_string() ? At(body, "what").get<std::string>() : "tune";
    if (what == "tune") {
      std::shared_ptr<TuneRun> run;
      ControllerKind kind;
      {
        std::lock_guard lock(mutex_);
        run = tune_run_;
        kind = tune_kind_;
      }
      if (!run) throw InputError("serve: no finished tune to save");
      const fs::path dir = DefaultOutDir(spec_, TuneFolder(kind, false));
      ReportFolder out(run->result.interrupted ? dir.string() + ".interrupted" : dir.string());
      WriteTuneReport(out, run->ReportInput(spec_, LibraryVersions()), run->Timing());
      out.Commit();
      std::lock_guard lock(mutex_);
      saved_tune_ = out.target();
      return out.target().string();
    }
#ifdef ARMTUNE_HAVE_PAGMO
    if (what == "pareto") {
      std::shared_ptr<ParetoRun> run;
      {
        std::lock_guard lock(mutex_);
        run = pareto_run_;
      }
      if (!run) throw InputError("serve: no finished Pareto search to save");
      const ProblemSpec& spec = *run->spec;
      const fs::path dir = DefaultOutDir(spec, ParetoFolder(run->kind, spec.pareto.objectives));
      ReportFolder out(run->result.interrupted ? dir.string() + ".interrupted" : dir.string());
      const std::optional<PairedRuns> knee = ParetoKneeRun(spec, run->kind, run->result);
      WriteParetoReport(out, spec, run->kind, run->result, knee ? &*knee : nullptr, LibraryVersions(),
                        {{"wall_seconds", run->seconds}, {"threads", run->threads}});
      out.Commit();
      return out.target().string();
    }
#endif
    throw InputError("serve: save what? expected {\"what\": \"tune\"} or {\"what\": \"pareto\"}");
  }

  // The saved tune report's export file (the text `armtune export` prints),
  // written as results/<problem>/export/<report folder>-<format>.yaml
  // (ros2_control, joint_trajectory_controller, or gains for yaml). Not into
  // the report folder: a file there that its manifest does not list would
  // stop the next tune from replacing the folder.
  nlohmann::json Export(const nlohmann::json& body) {
    fs::path folder;
    {
      std::lock_guard lock(mutex_);
      folder = saved_tune_;
    }
    if (folder.empty()) throw InputError("serve: save the tune's report first; export reads it, as armtune export does");
    const ExportFormat format =
        ParseExportFormat(body.is_object() && At(body, "format").is_string() ? At(body, "format").get<std::string>() : "");
    const std::string text = RunExport((folder / "report.json").string(), format);
    const std::string base = format == ExportFormat::kYaml ? "gains" : std::string(EnumToString(format));
    const fs::path file = DefaultOutDir(spec_, "export") / fmt::format("{}-{}.yaml", folder.filename().string(), base);
    std::error_code ec;
    fs::create_directories(file.parent_path(), ec);
    if (ec) throw OutputError(fmt::format("serve: export: cannot create {} ({})", file.parent_path().string(), ec.message()));
    WriteExportFile(file.string(), text, "serve: export");
    return {{"file", file.string()}, {"text", text}};
  }

 private:
  class Progress final : public TuneProgress {
   public:
    explicit Progress(App* app) : app_(app) {}
    void OnEvaluation(const Evaluation& ev) override {
      ++app_->progress_;
      if (ev.feasible)
        for (double b = app_->best_.load(); ev.cost < b && !app_->best_.compare_exchange_weak(b, ev.cost);) {
        }
    }

   private:
    App* app_;
  };

#ifdef ARMTUNE_HAVE_PAGMO
  struct ParetoRun {
    std::shared_ptr<const ProblemSpec> spec;  // the problem with the search's [pareto]
    ControllerKind kind;
    ParetoResult result;
    double seconds;
    int threads;
  };
#endif

  // Runs `work` on the search thread unless a search runs (then: why not).
  std::string StartJob(std::string what, std::function<nlohmann::json()> work) {
    std::lock_guard lock(mutex_);
    if (job_thread_.joinable()) {
      if (!job_done_) return fmt::format("a {} is running: one search at a time per server (stop it first)", job_);
      job_thread_.join();
    }
    job_ = std::move(what);
    job_done_ = false;
    job_stop_ = false;
    progress_ = 0;
    budget_ = 0;
    best_ = job_ == "pareto" ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    job_result_ = nlohmann::json();
    job_thread_ = std::thread([this, work = std::move(work)] {
      nlohmann::json result;
      try {
        result = work();
      } catch (const std::exception& e) {
        result = {{"error", e.what()}};
      }
      std::lock_guard guard(mutex_);
      job_result_ = result;
      job_done_ = true;
    });
    return {};
  }

  static long long Integer(const nlohmann::json& body, const char* key, long long absent) {
    if (!body.is_object() || !body.contains(key)) return absent;
    if (!At(body, key).is_number_integer()) throw InputError(fmt::format("serve: {} must be a whole number", key));
    return At(body, key).get<long long>();
  }

  // The gains a body names: "gains", exact (a tune's result or a front's
  // point, as a gains file holds them), or "x" in the tuning's coordinates.
  ControllerGains GainsOf(const nlohmann::json& body, ControllerKind kind) const {
    if (!body.is_object() || !(At(body, "x").is_array() || At(body, "gains").is_object()))
      throw InputError("serve: expected {\"controller\": \"pid\" | \"pid-smc\", \"x\": [numbers]} (or \"gains\": {...})");
    if (At(body, "gains").is_object()) return GainsFromJson(At(body, "gains"), kind, "serve: gains", spec_.joints());
    const GainCodec& codec = codecs_.at(kind);
    if (At(body, "x").size() != static_cast<size_t>(codec.size()))
      throw InputError(fmt::format("serve: x has {} entries; the controller has {} gains", At(body, "x").size(), codec.size()));
    std::vector<double> x;
    for (const auto& v : At(body, "x")) {
      if (!v.is_number() || !std::isfinite(v.get<double>()) || std::abs(v.get<double>()) > 1e6)
        throw InputError("serve: every entry of x must be a finite number");
      x.push_back(v.get<double>());
    }
    return codec.Decode(x.data());
  }

  // The front.json files in the problem's output folder, by folder name
  // (regular files in real folders only: no symlink is followed).
  std::vector<std::pair<std::string, fs::path>> FrontFiles() const {
    std::vector<std::pair<std::string, fs::path>> out;
    std::error_code ec;
    const fs::path root = DefaultOutDir(spec_, "");
    for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      const fs::path file = it->path() / "front.json";
      if (name.rfind("pareto-", 0) == 0 && fs::is_directory(it->symlink_status()) &&
          fs::is_regular_file(fs::symlink_status(file)))
        out.emplace_back(name, file);
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  // A front.json of this problem (its sha256) and of a controller the page has.
  nlohmann::json ReadFront(const fs::path& file) const {
    nlohmann::json f = ReadJsonFile(file, "serve: front");
    ControllerKind kind{};
    if (!f.is_object() || At(f, "command") != "pareto" || !At(f, "front").is_array() || !At(f, "objectives").is_array() ||
        !At(f, "controller").is_string() || !EnumFromString(At(f, "controller").get<std::string>(), &kind))
      throw InputError(fmt::format("{}: not a front.json armtune pareto wrote", file.string()));
    if (!codecs_.count(kind)) throw InputError(fmt::format("{}: a front of {}, which this problem has no gains for", file.string(), ToString(kind)));
    if (!At(f, "problem").is_object() || At(At(f, "problem"), "sha256") != spec_.IdentityHash())
      throw InputError(fmt::format("{}: a front of another problem, or of this one before it changed (problem.sha256)", file.string()));
    return f;
  }

  // What the page draws of a front: each point's gains (exact, and in the
  // tuning's coordinates for the sliders), metrics and method; the knee.
  nlohmann::json FrontForPage(const nlohmann::json& f, const std::string& file) const {
    ControllerKind kind{};
    EnumFromString(At(f, "controller").get<std::string>(), &kind);
    const GainCodec& codec = codecs_.at(kind);
    nlohmann::json points = nlohmann::json::array();
    for (const auto& p : At(f, "front")) {
      if (!p.is_object() || !At(p, "metrics").is_object())
        throw InputError(fmt::format("{}: a front point without metrics", file.empty() ? "serve: front" : file));
      const ControllerGains g = GainsFromJson(At(p, "gains"), kind, file.empty() ? "serve: front" : file, spec_.joints());
      points.push_back({{"gains", GainsToJson(g)}, {"x", codec.EncodeClamped(g)}, {"metrics", At(p, "metrics")},
                        {"method", At(p, "method")}});
    }
    return {{"controller", At(f, "controller")}, {"objectives", At(f, "objectives")}, {"knee", At(f, "knee")},
            {"points", points}, {"file", file}, {"hypervolume", At(f, "hypervolume")}};
  }

  ControllerKind Kind(const nlohmann::json& body) const {
    ControllerKind kind{};
    if (!body.is_object() || !At(body, "controller").is_string() || !EnumFromString(At(body, "controller").get<std::string>(), &kind) ||
        !codecs_.count(kind))
      throw InputError("serve: this problem has no such controller");
    return kind;
  }

  nlohmann::json Respond(const nlohmann::json& body, ControllerKind kind, const ControllerGains& gains) {
    const SimulateRun run = SimulateGains(spec_, kind, gains, fmt::format("{} (page)", ToString(kind)));
    nlohmann::json out;
    out["gains"] = GainsToJson(gains);
    out["simulate"] = SimulateJson(spec_, run);
    out["trace"] = Trace(run);
    // The reference gains' run only when asked (the page keeps it per controller).
    if (body.contains("reference") && At(body, "reference") == true) out["reference"] = Reference(kind);
    return out;
  }

  // The joint errors and torques, thinned to at most kMaxChartPoints.
  static nlohmann::json Trace(const SimulateRun& run) {
    const auto& rows = run.trajectory.rows();
    const int n = run.trajectory.joints();
    const long count = static_cast<long>(rows.size());
    const long stride = std::max<long>(1, (count + kMaxChartPoints - 1) / kMaxChartPoints);
    nlohmann::json t = nlohmann::json::array(), e = nlohmann::json::array(), tau = nlohmann::json::array();
    for (int j = 0; j < n; ++j) e.push_back(nlohmann::json::array()), tau.push_back(nlohmann::json::array());
    for (long k = 0; k < count; k += stride) {
      const auto& r = rows[static_cast<size_t>(k)];
      t.push_back(r[0]);
      for (int j = 0; j < n; ++j) {
        e[static_cast<size_t>(j)].push_back(r[static_cast<size_t>(TrajectoryRecorder::Column(n, 4, j) - 1)]);
        tau[static_cast<size_t>(j)].push_back(r[static_cast<size_t>(TrajectoryRecorder::Column(n, 3, j) - 1)]);
      }
    }
    return {{"t", t}, {"e", e}, {"tau", tau}};
  }

  // The reference gains' run, simulated once per controller.
  nlohmann::json Reference(ControllerKind kind) {
    std::lock_guard lock(mutex_);
    auto it = reference_.find(kind);
    if (it == reference_.end()) {
      const SimulateRun run = SimulateGains(spec_, kind, spec_.PaperGains(kind),
                                            fmt::format("{} ({} gains)", ToString(kind), spec_.reference_label()));
      it = reference_.emplace(kind, nlohmann::json{{"simulate", SimulateJson(spec_, run)}, {"trace", Trace(run)}}).first;
    }
    return it->second;
  }

  ProblemSpec spec_;
  std::string token_;
  std::map<ControllerKind, GainCodec> codecs_;
  std::vector<std::string> hosts_, origins_;
  std::mutex mutex_;
  std::map<ControllerKind, nlohmann::json> reference_;
  std::mutex compare_mutex_;  // one compare at a time
  // The search (guarded by mutex_ but for the atomics).
  std::string job_ = "tune";
  std::thread job_thread_;
  std::atomic<bool> job_done_{false}, job_stop_{false};
  std::atomic<long> progress_{0}, budget_{0};
  std::atomic<double> best_{std::numeric_limits<double>::infinity()};
  nlohmann::json job_result_;
  std::shared_ptr<TuneRun> tune_run_;
  ControllerKind tune_kind_ = ControllerKind::kPidSmc;
  fs::path saved_tune_;  // the tune report the page saved last (export reads it)
#ifdef ARMTUNE_HAVE_PAGMO
  std::shared_ptr<ParetoRun> pareto_run_;
#endif
};

void OpenBrowser(const std::string& url) {
  // xdg-open with the URL as one argument: no shell reads it.
  pid_t pid = 0;
  char* argv[] = {const_cast<char*>("xdg-open"), const_cast<char*>(url.c_str()), nullptr};
  if (posix_spawnp(&pid, "xdg-open", nullptr, nullptr, argv, environ) != 0)
    std::cerr << "armtune: serve --open: could not run xdg-open; open the URL yourself\n";
}

// Headers on every answer of ours: nothing cached, no type sniffing, and no
// script, style or fetch from anywhere but this server.
void CommonHeaders(httplib::Response& res) {
  res.set_header("Cache-Control", "no-store");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Content-Security-Policy", "default-src 'self'; style-src 'self' 'unsafe-inline'");
}

// The page and its scripts, read once at start (the only files the server sends).
struct PageFiles {
  std::string page, script, chart;
};

void ConfigureServer(httplib::Server& server, App& app) {
  server.set_payload_max_length(kMaxBody);
  server.set_read_timeout(5, 0);
  server.set_write_timeout(5, 0);
  server.set_keep_alive_timeout(2);
  // One request per connection, for every answer, httplib's own 404s
  // included (they were sent keep-alive): a browser must not send a POST on
  // a connection the server is about to time out, which fails with no retry.
  server.set_keep_alive_max_count(1);
  server.set_pre_routing_handler([&app](const httplib::Request& req, httplib::Response& res) {
    if (const std::string why = app.Refusal(req); !why.empty()) {
      res.status = 403;
      res.set_content("armtune serve: refused: " + why + "\n", "text/plain");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
}

void AddFileRoutes(httplib::Server& server, const App& app, const PageFiles& files) {
  server.Get("/", [&](const httplib::Request&, httplib::Response& res) {
    CommonHeaders(res);
    res.set_header("Set-Cookie", "armtune_token=" + app.token() + "; Path=/; HttpOnly; SameSite=Strict");
    res.set_content(files.page, "text/html; charset=utf-8");
  });
  server.Get("/app.js", [&](const httplib::Request&, httplib::Response& res) {
    CommonHeaders(res);
    res.set_content(files.script, "text/javascript");
  });
  server.Get("/chart.min.js", [&](const httplib::Request&, httplib::Response& res) {
    CommonHeaders(res);
    res.set_content(files.chart, "text/javascript");
  });
}

// A JSON POST route: the body parsed, input errors 400, a busy server 409 and
// output errors 500, each saying why.
template <class Fn>
void JsonPost(httplib::Server& server, const char* path, Fn fn) {
  server.Post(path, [fn](const httplib::Request& req, httplib::Response& res) {
    CommonHeaders(res);
    try {
      const nlohmann::json body = req.body.empty() ? nlohmann::json::object() : nlohmann::json::parse(req.body);
      fn(body, res);
    } catch (const nlohmann::json::exception&) {
      res.status = 400;
      res.set_content(R"({"error":"the body is not JSON"})", "application/json");
    } catch (const InputError& e) {
      res.status = 400;
      res.set_content(nlohmann::json{{"error", e.what()}}.dump(), "application/json");
    } catch (const Busy& e) {
      res.status = 409;
      res.set_content(nlohmann::json{{"error", e.what()}}.dump(), "application/json");
    } catch (const OutputError& e) {
      res.status = 500;
      res.set_content(nlohmann::json{{"error", e.what()}}.dump(), "application/json");
    }
  });
}

void JsonGet(httplib::Server& server, const char* path, std::function<nlohmann::json()> fn) {
  server.Get(path, [fn](const httplib::Request&, httplib::Response& res) {
    CommonHeaders(res);
    res.set_content(fn().dump(), "application/json");
  });
}

void AddApiRoutes(httplib::Server& server, App& app, const std::atomic<bool>* interrupt) {
  using Json = nlohmann::json;
  using Res = httplib::Response;
  JsonGet(server, "/api/problem", [&app] { return app.Problem(); });
  JsonGet(server, "/api/pareto", [&app] { return app.Fronts(); });
  JsonPost(server, "/api/simulate", [&app](const Json& body, Res& res) { res.set_content(app.Simulate(body).dump(), "application/json"); });
  JsonPost(server, "/api/compare", [&app, interrupt](const Json& body, Res& res) {
    res.set_content(app.Compare(body, interrupt).dump(), "application/json");
  });
  JsonPost(server, "/api/pareto/load", [&app](const Json& body, Res& res) { res.set_content(app.LoadFront(body).dump(), "application/json"); });
  JsonPost(server, "/api/export", [&app](const Json& body, Res& res) { res.set_content(app.Export(body).dump(), "application/json"); });
  JsonPost(server, "/api/save", [&app](const Json& body, Res& res) {
    res.set_content(Json{{"folder", app.Save(body)}}.dump(), "application/json");
  });
  // A search started: 409 with the reason when one runs.
  auto started = [](const std::string& busy, Res& res) {
    if (!busy.empty()) throw Busy(busy);
    res.set_content(R"({"started":true})", "application/json");
  };
  JsonPost(server, "/api/tune/start", [&app, started](const Json& body, Res& res) { started(app.StartTune(body), res); });
  JsonPost(server, "/api/pareto/start", [&app, started](const Json& body, Res& res) { started(app.StartPareto(body), res); });
  // Stop either search (the page's stop button; Ctrl-C semantics).
  for (const char* path : {"/api/tune/stop", "/api/pareto/stop"})
    JsonPost(server, path, [&app](const Json&, Res& res) {
      app.StopJob();
      res.set_content(R"({"stopping":true})", "application/json");
    });
  // Server-sent events: the search's progress (a tune's evaluations and best
  // feasible cost, a Pareto search's generations and hypervolume). Each
  // response is one event and ends (no stream held open, so no worker thread
  // is tied to a page); its `retry: 200` has the browser's EventSource ask
  // again 200 ms later, until the page closes it on the event that says done.
  for (const char* path : {"/api/tune/events", "/api/pareto/events"})
    server.Get(path, [&app](const httplib::Request&, Res& res) {
      CommonHeaders(res);
      res.set_content("retry: 200\ndata: " + app.JobStatus().dump() + "\n\n", "text/event-stream");
    });
}

// Binds --bind:--port (0: any free port), allows the names the server
// answers to, and returns the URL with the token.
std::string Bind(httplib::Server& server, const ServeOptions& o, App& app) {
  int port = o.port;
  if (port == 0) port = server.bind_to_any_port(o.bind);
  else if (!server.bind_to_port(o.bind, port)) port = -1;
  if (port <= 0)
    throw InputError(fmt::format("serve --bind {} --port {}: cannot listen there (in use, or not this machine's address)",
                                 o.bind, o.port));
  const std::string hostport = fmt::format("{}:{}", o.bind, port);
  app.Allow(hostport);
  if (o.bind == "127.0.0.1" || o.bind == "localhost" || o.bind == "::1") {
    app.Allow(fmt::format("127.0.0.1:{}", port));
    app.Allow(fmt::format("localhost:{}", port));
    app.Allow(fmt::format("[::1]:{}", port));
  }
  return fmt::format("http://{}/?token={}", o.bind == "::1" ? fmt::format("[::1]:{}", port) : hostport, app.token());
}

void Run(const ServeOptions& o) {
  // A browser may close a connection while the server writes to it: this
  // cpp-httplib (0.11) sends without MSG_NOSIGNAL, and the SIGPIPE would end
  // the server. The write fails with EPIPE instead, and that request alone ends.
  std::signal(SIGPIPE, SIG_IGN);
  const ProblemSpec spec = LoadProblem(o.problem);
  App app(spec, NewToken());
  const fs::path web = WebFolder();
  const PageFiles files{Slurp(web / "index.html"), Slurp(web / "app.js"), Slurp(web / "chart.min.js")};
  const std::atomic<bool>* interrupt = CatchInterrupt();
  httplib::Server server;
  ConfigureServer(server, app);
  AddFileRoutes(server, app, files);
  AddApiRoutes(server, app, interrupt);
  const std::string url = Bind(server, o, app);
  std::cout << url << std::endl;
  std::cerr << "armtune: serving " << spec.source << " at " << url << " (Ctrl-C stops)\n";
  if (o.open) OpenBrowser(url);

  // Ctrl-C: stop listening; requests under way finish (a compare stops).
  std::atomic<bool> done{false};
  std::thread watcher([&] {
    while (!done.load() && !interrupt->load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    server.stop();
  });
  server.listen_after_bind();
  done = true;
  watcher.join();
  app.JoinJob();  // Ctrl-C stops a search as the CLI's does; nothing is written unless saved
  std::cerr << "armtune: serve stopped\n";
}

}  // namespace

void SetupServe(CLI::App& app) {
  auto o = std::make_shared<ServeOptions>();
  CLI::App* cmd = app.add_subcommand("serve", "The tuner in a browser: a local web page over the problem (SPEC section 15)");
  AddProblemOptions(cmd, &o->problem);
  cmd->add_option("--port", o->port, "TCP port (0: any free one)")->check(CLI::Range(0, 65535))->capture_default_str();
  cmd->add_option("--bind", o->bind, "Address to listen on (other machines reach it only if this is not loopback)")
      ->capture_default_str();
  cmd->add_flag("--open", o->open, "Open the page in the desktop's browser (xdg-open)");
  cmd->callback([o] { Run(*o); });
}

}  // namespace armtune::cli

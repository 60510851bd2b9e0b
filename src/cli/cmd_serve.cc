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

#include <atomic>
#include <chrono>
#include <cmath>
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
#include "report/gains_json.h"
#include "report/report_folder.h"
#include "report/simulate_report.h"
#include "report/tune_report.h"
#include "runs/requests.h"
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
    if (!body.is_object() || !body["controller"].is_string() || !(body["x"].is_array() || body["gains"].is_object()))
      throw InputError("serve: expected {\"controller\": \"pid\" | \"pid-smc\", \"x\": [numbers]} (or \"gains\": {...})");
    const ControllerKind kind = Kind(body);
    const GainCodec& codec = codecs_.at(kind);
    if (body["gains"].is_object()) {  // exact gains (a tune's result), as a gains file holds them
      const ControllerGains gains = GainsFromJson(body["gains"], kind, "serve: gains", spec_.joints());
      return Respond(body, kind, gains);
    }
    if (body["x"].size() != static_cast<size_t>(codec.size()))
      throw InputError(fmt::format("serve: x has {} entries; the controller has {} gains", body["x"].size(), codec.size()));
    std::vector<double> x;
    for (const auto& v : body["x"]) {
      if (!v.is_number() || !std::isfinite(v.get<double>()) || std::abs(v.get<double>()) > 1e6)
        throw InputError("serve: every entry of x must be a finite number");
      x.push_back(v.get<double>());
    }
    return Respond(body, kind, codec.Decode(x.data()));
  }

  // --- tune: one at a time; its progress read by the event stream.
  std::string StartTune(const nlohmann::json& body) {
    const ControllerKind kind = Kind(body);
    TuneRequest rq;
    rq.kind = kind;
    rq.max_evals = body.contains("max_evals") && body["max_evals"].is_number_integer() ? body["max_evals"].get<long>() : -1;
    rq.seed = body.contains("seed") && body["seed"].is_number_integer() ? body["seed"].get<long long>() : -1;
    if (rq.max_evals == 0 || rq.max_evals < -1 || rq.max_evals > 1000000)
      throw InputError("serve: max_evals must be a whole number in [1, 1e6]");
    std::lock_guard lock(mutex_);
    if (tune_thread_.joinable()) {
      if (!tune_done_) return "a tune is running: one at a time per server (stop it first)";
      tune_thread_.join();
    }
    tune_done_ = false;
    tune_stop_ = false;
    evaluations_ = 0;
    best_ = std::numeric_limits<double>::infinity();
    tune_result_ = nlohmann::json();
    tune_run_.reset();
    tune_kind_ = kind;
    rq.stop = &tune_stop_;
    tune_thread_ = std::thread([this, rq] {
      nlohmann::json result;
      try {
        Progress progress(this);
        auto run = std::make_shared<TuneRun>(RunTune(spec_, rq, [&](const TuneOptions& o) {
          budget_ = PlannedBudget(o);
          return &progress;
        }));
        const TuneResult& r = run->result;
        result = {{"gains", GainsToJson(r.gains)},
                  {"x", codecs_.at(rq.kind).EncodeClamped(r.gains)},
                  {"evaluations", r.evaluations},
                  {"feasible", r.found_feasible},
                  {"interrupted", r.interrupted || tune_stop_.load()},
                  {"controller", ToString(rq.kind)}};
        std::lock_guard guard(mutex_);
        tune_run_ = run;
      } catch (const std::exception& e) {
        result = {{"error", e.what()}};
      }
      std::lock_guard guard(mutex_);
      tune_result_ = result;
      tune_done_ = true;
    });
    return {};
  }
  void StopTune() { tune_stop_ = true; }
  void JoinTune() {
    tune_stop_ = true;
    if (tune_thread_.joinable()) tune_thread_.join();
  }
  // One event of the tune's stream.
  nlohmann::json TuneStatus() {
    std::lock_guard lock(mutex_);
    nlohmann::json j = {{"evaluations", evaluations_.load()}, {"budget", budget_.load()}, {"done", tune_done_.load()},
                        {"running", tune_thread_.joinable() && !tune_done_}};
    const double best = best_.load();
    j["best"] = std::isfinite(best) ? nlohmann::json(best) : nlohmann::json(nullptr);
    if (tune_done_) j["result"] = tune_result_;
    return j;
  }
  // The finished tune's report folder, as `armtune tune` writes it, in the
  // problem's default output folder (the only place the page writes).
  std::string SaveTune() {
    std::shared_ptr<TuneRun> run;
    {
      std::lock_guard lock(mutex_);
      run = tune_run_;
    }
    if (!run) throw InputError("serve: no finished tune to save");
    TuneRun& tr = *run;
    const bool interrupted = tr.result.interrupted;
    const std::filesystem::path dir = DefaultOutDir(spec_, TuneFolder(tune_kind_, false));
    ReportFolder out(interrupted ? dir.string() + ".interrupted" : dir.string());
    WriteTuneReport(out, tr.ReportInput(spec_, LibraryVersions()), tr.Timing());
    out.Commit();
    return out.target().string();
  }

 private:
  class Progress final : public TuneProgress {
   public:
    explicit Progress(App* app) : app_(app) {}
    void OnEvaluation(const Evaluation& ev) override {
      ++app_->evaluations_;
      if (ev.feasible)
        for (double b = app_->best_.load(); ev.cost < b && !app_->best_.compare_exchange_weak(b, ev.cost);) {
        }
    }

   private:
    App* app_;
  };

  ControllerKind Kind(const nlohmann::json& body) const {
    ControllerKind kind{};
    if (!body.is_object() || !body["controller"].is_string() || !EnumFromString(body["controller"].get<std::string>(), &kind) ||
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
    if (body.contains("reference") && body["reference"] == true) out["reference"] = Reference(kind);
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
  // The tune (guarded by mutex_ but for the atomics).
  std::thread tune_thread_;
  std::atomic<bool> tune_done_{false}, tune_stop_{false};
  std::atomic<long> evaluations_{0}, budget_{0};
  std::atomic<double> best_{std::numeric_limits<double>::infinity()};
  nlohmann::json tune_result_;
  std::shared_ptr<TuneRun> tune_run_;
  ControllerKind tune_kind_ = ControllerKind::kPidSmc;
};

void OpenBrowser(const std::string& url) {
  // xdg-open with the URL as one argument: no shell reads it.
  pid_t pid = 0;
  char* argv[] = {const_cast<char*>("xdg-open"), const_cast<char*>(url.c_str()), nullptr};
  if (posix_spawnp(&pid, "xdg-open", nullptr, nullptr, argv, environ) != 0)
    std::cerr << "armtune: serve --open: could not run xdg-open; open the URL yourself\n";
}

void Run(const ServeOptions& o) {
  const ProblemSpec spec = LoadProblem(o.problem);
  App app(spec, NewToken());
  const fs::path web = WebFolder();
  const std::string page = Slurp(web / "index.html"), script = Slurp(web / "app.js"),
                    chart = Slurp(web / "chart.min.js");

  httplib::Server server;
  server.set_payload_max_length(kMaxBody);
  server.set_read_timeout(5, 0);
  server.set_write_timeout(5, 0);
  server.set_keep_alive_timeout(2);
  server.set_pre_routing_handler([&app](const httplib::Request& req, httplib::Response& res) {
    if (const std::string why = app.Refusal(req); !why.empty()) {
      res.status = 403;
      res.set_content("armtune serve: refused: " + why + "\n", "text/plain");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  auto common_headers = [](httplib::Response& res) {
    // One request per connection: a browser's POST on a kept-alive
    // connection the server has just timed out fails with no retry.
    res.set_header("Connection", "close");
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Content-Security-Policy", "default-src 'self'; style-src 'self' 'unsafe-inline'");
  };
  server.Get("/", [&](const httplib::Request&, httplib::Response& res) {
    common_headers(res);
    res.set_header("Set-Cookie", "armtune_token=" + app.token() + "; Path=/; HttpOnly; SameSite=Strict");
    res.set_content(page, "text/html; charset=utf-8");
  });
  server.Get("/app.js", [&](const httplib::Request&, httplib::Response& res) {
    common_headers(res);
    res.set_content(script, "text/javascript");
  });
  server.Get("/chart.min.js", [&](const httplib::Request&, httplib::Response& res) {
    common_headers(res);
    res.set_content(chart, "text/javascript");
  });
  server.Get("/api/problem", [&](const httplib::Request&, httplib::Response& res) {
    common_headers(res);
    res.set_content(app.Problem().dump(), "application/json");
  });
  // A JSON POST route: the body parsed, input errors 400 and output errors 500, each saying why.
  auto json_post = [&](const char* path, auto fn) {
    server.Post(path, [&, fn](const httplib::Request& req, httplib::Response& res) {
      common_headers(res);
      try {
        const nlohmann::json body = req.body.empty() ? nlohmann::json::object() : nlohmann::json::parse(req.body);
        fn(body, res);
      } catch (const nlohmann::json::exception&) {
        res.status = 400;
        res.set_content(R"({"error":"the body is not JSON"})", "application/json");
      } catch (const InputError& e) {
        res.status = 400;
        res.set_content(nlohmann::json{{"error", e.what()}}.dump(), "application/json");
      } catch (const OutputError& e) {
        res.status = 500;
        res.set_content(nlohmann::json{{"error", e.what()}}.dump(), "application/json");
      }
    });
  };
  json_post("/api/simulate", [&](const nlohmann::json& body, httplib::Response& res) {
    res.set_content(app.Simulate(body).dump(), "application/json");
  });
  json_post("/api/tune/start", [&](const nlohmann::json& body, httplib::Response& res) {
    if (const std::string busy = app.StartTune(body); !busy.empty()) {
      res.status = 409;
      res.set_content(nlohmann::json{{"error", busy}}.dump(), "application/json");
    } else {
      res.set_content(R"({"started":true})", "application/json");
    }
  });
  json_post("/api/tune/stop", [&](const nlohmann::json&, httplib::Response& res) {
    app.StopTune();
    res.set_content(R"({"stopping":true})", "application/json");
  });
  json_post("/api/tune/save", [&](const nlohmann::json&, httplib::Response& res) {
    res.set_content(nlohmann::json{{"folder", app.SaveTune()}}.dump(), "application/json");
  });
  // Server-sent events: the tune's evaluations and best feasible cost. Each
  // response is one event and ends (no stream held open, so no worker thread
  // is tied to a page); its `retry: 200` has the browser's EventSource ask
  // again 200 ms later, until the page closes it on the event that says done.
  server.Get("/api/tune/events", [&](const httplib::Request&, httplib::Response& res) {
    common_headers(res);
    res.set_content("retry: 200\ndata: " + app.TuneStatus().dump() + "\n\n", "text/event-stream");
  });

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
  const std::string url = fmt::format("http://{}/?token={}", o.bind == "::1" ? fmt::format("[::1]:{}", port) : hostport,
                                      app.token());
  std::cout << url << std::endl;
  std::cerr << "armtune: serving " << spec.source << " at " << url << " (Ctrl-C stops)\n";
  if (o.open) OpenBrowser(url);

  // Ctrl-C: stop listening; requests under way finish.
  const std::atomic<bool>* stop = CatchInterrupt();
  std::atomic<bool> done{false};
  std::thread watcher([&] {
    while (!done.load() && !stop->load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    server.stop();
  });
  server.listen_after_bind();
  done = true;
  watcher.join();
  app.JoinTune();  // Ctrl-C stops a tune as the CLI's does; nothing is written unless saved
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

// What `armtune simulate` prints and writes.
//
// Output folder (default results/<problem>/simulate/):
//   trajectory-<controller>.csv   grid samples: t, x1..xN, q1..qN, dq1..dqN (SPEC
//                                 state order), tau1..tauN, e1..eN, qd1..qdN
//   metrics.json                  every run: controller, gains, metrics, status
//   problem.resolved.toml         the problem as run, defaults filled in
//   response.gp, response.png     errors and torques of all runs overlaid
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/gains.h"
#include "problem/problem_file.h"
#include "report/report_folder.h"
#include "sim/simulator.h"
#include "sim/trajectory_recorder.h"

namespace armtune {

struct SimulateRun {
  std::string label;       // legend / column title, e.g. "pid-smc (paper gains)"
  ControllerKind kind;
  ControllerGains gains;
  SimConfig config;        // as run (mode, tolerances)
  std::string model;       // plant dynamics as run: lagrange, paper-printed or urdf
  std::string arm;         // the plant as run, Arm::Label()
  SimResult result;
  TrajectoryRecorder trajectory;
};

// The object of SPEC section 7 for one run.
nlohmann::json SimulateJson(const ProblemSpec& spec, const SimulateRun& run);

// A fixed-precision table of every metric, one column per run.
std::string MetricsTable(const std::vector<const SimulateRun*>& runs);

// Writes the files described above into `out`.
void WriteSimulateReport(ReportFolder& out, const ProblemSpec& spec, const std::vector<const SimulateRun*>& runs);

}  // namespace armtune

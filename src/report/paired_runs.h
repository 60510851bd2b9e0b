// PairedRuns: one closed-loop run of the problem's own gains and one of
// other gains (tuned, or a Pareto knee point) on the nominal plant, with
// their trajectories: what a report's response figure and nominal metrics
// show. The command makes the runs (runs/tune_runs.h); reports render them.
#pragma once

#include "sim/simulator.h"
#include "sim/trajectory_recorder.h"

namespace armtune {

struct PairedRuns {
  SimResult paper, other;
  TrajectoryRecorder paper_trajectory, other_trajectory;
};

}  // namespace armtune

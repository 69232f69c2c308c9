#pragma once
// What every run loop returns (run_dem_case, run_dpm_case, run_tfm_case, and so sim::run_case): the
// fields every model fills, with one meaning and one set of defaults, in RunSummary; each model's
// own numbers in the type derived from it (RunResult, DpmRunResult, TfmRunSummary).
#include <string>
#include <vector>

#include "io/results.hpp"

namespace bedmix::sim {

struct RunSummary {
  bool completed = false;  ///< reached time.end (false: stopped with a checkpoint, or only checked)
  double time = 0.0;       ///< simulated time reached, s
  long long steps = 0;     ///< time steps taken (DEM steps; two-fluid steps)
  double wall_seconds = 0.0;
  /// about the run and its outputs: the time step; gnuplot missing or failing (a CFD-DEM run keeps
  /// its plots' in DpmRunResult::plot_warnings)
  std::vector<std::string> warnings;
  std::vector<std::string> notes;       ///< what the run did not do and why (a mixing analysis left out, ...)
  std::vector<io::FittedCurve> curves;  ///< the in-line mixing curves with their fits (none for a plain DEM run)
};

}  // namespace bedmix::sim

#pragma once
// A DEM case run by the one run loop (sim/run_loop.hpp; its adapter is in dem_run.cpp): particle
// frames (LAMMPS dumps, VTK with a .pvd series), the log of energy, contacts and time-step health,
// the case as run, and checkpoints (at intervals and when asked to stop) from which a run
// continues bit for bit.
//
// Output folder:
//   case.toml               the case as run (file plus --set overrides)
//   log.csv                 one line per log interval (see docs/case-files.md, [output])
//   dump/particles_NNNNNN.lammpstrj   LAMMPS text dumps (ITEM: TIME included), read by `bedmix mix`
//   vtk/particles_NNNNNN.vtp and particles.pvd   for ParaView
//   checkpoint/state.bin    the latest checkpoint
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "config/case_file.hpp"
#include "core/progress.hpp"
#include "sim/run_result.hpp"

namespace bedmix::sim {


/// A DEM run's result (and the base of a CFD-DEM run's): RunSummary (sim/run_result.hpp) and its
/// particle numbers.
struct RunResult : RunSummary {
  std::size_t frames = 0;
  std::size_t particles = 0;
  double particle_steps_per_second = 0.0;
};

/// Runs a model = "dem" case to its end (or until asked to stop). Reads every key first and
/// rejects unknown ones.
RunResult run_dem_case(config::CaseFile& file, const RunOptions& options);

}  // namespace bedmix::sim

#pragma once
// The run of a two-fluid-model case (model = "tfm") with its results folder: the two-fluid model
// (tfm::TfmStepper) as an adapter of the one run loop (sim/run_loop.hpp), which writes every output
// as it happens and analyses the tracers' mixing in-line (the paper's four methods, every axis).
//
// Output folder:
//   case.toml            the case as run (file plus --set overrides)
//   log.txt              what was run, step counts, solids mass balance, wall time, notes
//   timeseries.csv       time_s,pressure_drop_Pa,bed_height_m,solids_volume_m3,outer_iterations,time_step_s,
//                        bed_solids_fraction (solids volume / (bottom area x bed height))
//   dump/tracers_NNNNNN.lammpstrj   tracer snapshots (2D x-z: y = 0), read by `bedmix mix`
//   vtk/fields_NNNNNN.vtr and fields.pvd   solids fraction, gas pressure, granular temperature,
//                                         gas and solids velocity (cell centred) for ParaView
//   mixing.csv, mixing_times.csv, summary.json, plots/   as `bedmix mix` writes them
//   pictures/            the tracers at the start, middle and end, an animation, the mixing curves
//                        (write_run_pictures in sim/run_output.hpp; made at the end unless pictures = false)
//   checkpoint/state.bin the latest checkpoint (tfm/checkpoint.hpp), every output.checkpoint_every
//                        and when asked to stop; --resume continues from it bit for bit
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "config/case_file.hpp"
#include "core/progress.hpp"
#include "io/results.hpp"
#include "sim/run_result.hpp"

namespace bedmix::sim {


/// A two-fluid run's result: RunSummary (sim/run_result.hpp) and the model's own numbers.
struct TfmRunResult : RunSummary {
  std::size_t retries = 0;
  std::size_t snapshots = 0;       ///< tracer snapshots (and field frames)
  std::size_t tracers = 0;
  double pressure = 0.0;           ///< operating pressure, Pa
  double mean_pressure_drop = 0.0; ///< over the second half of the samples, Pa
  double bed_weight_per_area = 0.0;///< (rho_s - rho_g) g V_s / A, Pa (what a fluidized bed carries)
  double solids_volume_change = 0.0;  ///< (V_end - V_0) / V_0
};

/// Runs a model = "tfm" case to time.end and writes its results folder. Reads every key first
/// and rejects unknown ones (input Error, before anything is written).
TfmRunResult run_tfm_case(config::CaseFile& file, const RunOptions& options);

}  // namespace bedmix::sim

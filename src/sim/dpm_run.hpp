#pragma once
// A CFD-DEM case (model = "dpm") run by the one run loop (sim/run_loop.hpp; its adapter, with the
// settling stage as its prelude, is in dpm_run.cpp) and its results folder. The case is read by
// sim::read_dpm_case (sim/dpm_case.hpp; every key in docs/case-files.md, "CFD-DEM cases").
// The bottom is a gas distributor (inlet of gas.superficial_velocity, or u_mf(Ergun, eps 0.4, the
// first particle's diameter and density) + gas.excess_velocity), the top an outlet, sides no-slip.
// Time 0 of the outputs is the moment the gas is switched on (after the settling stage).
//
// Output folder:
//   case.toml            the case as run (file plus --set overrides)
//   log.txt              what was run, the settling stage, mean pressure drop against the bed
//                        weight, wall time split (DEM, mapping, gas), mixing times
//   timeseries.csv       time_s,gas_step,pressure_drop_Pa,bed_height_m,mean_particle_height_m,
//                        outer_iterations,exchange_mismatch_N (one line per output.log_every)
//   dump/particles_NNNNNN.lammpstrj   particle frames (output.every), read by `bedmix mix`
//   vtk/particles_NNNNNN.vtp + particles.pvd, vtk/gas_NNNNNN.vtr + gas.pvd   for ParaView
//   mixing.csv, mixing_times.csv, summary.json, plots/   the in-line mixing analysis of the
//                        particle frames, as `bedmix mix` writes it
//   pictures/            bed.png: first, middle and last frame, x-z (3D: a slice of 3 d_p), coloured
//                        by the starting half; bed_animation.gif; links to the mixing curves
//                        (write_run_pictures in sim/run_output.hpp; end of a completed run with dumps)
//   checkpoint/state.bin the latest checkpoint (output.checkpoint_every, and when asked to stop),
//                        also while settling (a stopped settling stage resumes from it)
// `--resume` continues bit for bit (same number of threads); the mixing analysis is rebuilt from
// the dumps already written.
#include <string>
#include <vector>

#include "config/case_file.hpp"
#include "io/results.hpp"
#include "sim/dem_case.hpp"
#include "sim/dpm_case.hpp"
#include "sim/dem_run.hpp"

namespace bedmix::sim {

struct DpmRunResult : RunResult {
  double settle_time = 0.0;          ///< s of DEM alone before the gas (0 on resume)
  double mean_pressure_drop = 0.0;   ///< over the second half of timeseries.csv, Pa
  double bed_weight_per_area = 0.0;  ///< sum m_i (1 - rho_g/rho_p) g / A, Pa
  double dem_seconds = 0.0;          ///< wall time of this call in the DEM sub-steps (settling included)
  double mapping_seconds = 0.0;      ///< in the particle-grid kernels
  double gas_seconds = 0.0;          ///< in the gas solver
  double output_seconds = 0.0;       ///< frames, fields and the mixing analysis
};

DpmRunResult run_dpm_case(config::CaseFile& file, const RunOptions& options);

}  // namespace bedmix::sim

#pragma once
// A DEM case (model = "dem") read from a case file: every key, its unit and default are in
// docs/case-files.md. Reading asks for every key, so CaseFile::check_unused() afterwards names
// any key the file has that no reader wanted.
#include <cstdint>
#include <string>
#include <vector>

#include "config/case_file.hpp"
#include "dem/particle_store.hpp"
#include "dem/solver.hpp"

namespace bedmix::sim {

struct DemOutput {
  double every = 0.0;             ///< s of simulated time between particle frames
  std::vector<std::string> formats{"lammps", "vtk"};
  double log_every = 0.0;         ///< s between lines of log.csv
  double checkpoint_every = 0.0;  ///< s between checkpoints (and one on SIGINT/SIGTERM)
};

struct DemCase {
  dem::SolverSettings solver;
  dem::ParticleStore particles;
  double dt = 0.0;   ///< s (time.step)
  std::string time_step_where;  ///< where time.step stands, for the stability check's message
  double end = 0.0;  ///< s
  DemOutput output;
};

/// Reads the DEM keys of a case (the particles from their file or fill); throws input Errors
/// that name the key and its place in the file.
DemCase read_dem_case(config::CaseFile& file);

/// The pairs of particles that overlap (distance below the sum of the radii) and the worst one.
struct ParticleOverlap {
  std::size_t pairs = 0;    ///< pairs that overlap by more than 1e-6 of the smaller diameter
  double overlap = 0.0;     ///< the largest overlap r_i + r_j - |x_i - x_j|, m
  std::size_t first = 0, second = 0;  ///< its particles' slots (first < second)
};
/// Every overlapping pair in one linked-cell pass (dem::NeighbourList without skin; periodic axes
/// by the minimum image).
ParticleOverlap worst_overlap(const dem::ParticleStore& particles, const dem::Domain& domain);

/// The DEM step of the case against the contact time of its particles: an input Error at time.step
/// above t_c/5 (the largest stable step); otherwise the solver's verdict (suspect above t_c/20).
dem::TimeStepHealth check_time_step(const dem::Solver& solver, const DemCase& c);

/// Particles from a CSV with header id,x,y,z,vx,vy,vz,diameter,density and an optional type column.
dem::ParticleStore read_particle_csv(const std::filesystem::path& file);

}  // namespace bedmix::sim

// The DEM side of the LAMMPS comparison (run_lammps_comparison.sh):
//   bench_dem_bed prepare COUNT bed.csv lammps.data   pour and settle COUNT spheres, write both formats
//   bench_dem_bed run bed.csv STEPS                    time STEPS steps of the settled bed
#include <chrono>
#include <ctime>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <omp.h>
#include <string>

#include "bed.hpp"

int main(int argc, char** argv) {
  using namespace bedmix;
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "prepare" && argc == 5) {
      const auto bed = bench::settled_bed(static_cast<std::size_t>(std::atoll(argv[2])));
      bench::write_csv(argv[3], bed);
      std::FILE* f = std::fopen(argv[4], "w");
      std::fprintf(f, "settled bed written by bench_dem_bed\n\n%zu atoms\n1 atom types\n\n", bed.size());
      std::fprintf(f, "0 0.025 xlo xhi\n0 0.025 ylo yhi\n0 0.15 zlo zhi\n\nAtoms # sphere\n\n");
      for (std::size_t i = 0; i < bed.size(); ++i)
        std::fprintf(f, "%lld 1 %.17g 925 %.17g %.17g %.17g\n", static_cast<long long>(bed.id[i]) + 1, 2.0 * bed.radius[i],
                     bed.x[i].x, bed.x[i].y, bed.x[i].z);
      std::fclose(f);
      return 0;
    }
    if (mode == "run" && argc == 4) {
      dem::SolverSettings settings = bench::bed_settings();
      if (const char* name = std::getenv("BEDMIX_BENCH_INTEGRATOR"))  // e.g. symplectic_euler
        settings.integrator = lookup(dem::integrators, name, "integrator", "BEDMIX_BENCH_INTEGRATOR");
      dem::Solver solver(settings, bench::read_csv(argv[2]));
      const long long steps = std::atoll(argv[3]);
      solver.step(1e-5);  // first forces and lists outside the timing
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();  // CPU time of all threads
      for (long long n = 0; n < steps; ++n) solver.step(1e-5);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      const double rate = static_cast<double>(solver.particles().size()) * static_cast<double>(steps) / seconds;
      // "%CPU" as LAMMPS prints it (CPU time over wall time): on a shared machine a one-thread run
      // below 100 % was descheduled, and rate / (%CPU / 100) is the rate of a core of its own.
      // A hash of the bits of every position, velocity and angular velocity: equal hashes mean the
      // same trajectory bit for bit (between builds, or runs with the same number of threads).
      std::uint64_t hash = 1469598103934665603ull;  // FNV-1a over the bytes
      const auto& p = solver.particles();
      for (const auto* field : {&p.x, &p.v, &p.omega}) {
        const auto* bytes = reinterpret_cast<const unsigned char*>(field->data());
        for (std::size_t b = 0; b < field->size() * sizeof(Vec3); ++b) hash = (hash ^ bytes[b]) * 1099511628211ull;
      }
      std::printf("bedmix: %zu particles, %lld steps, %d threads, %.3f s, %.4g particle-steps/s, %.1f%% CPU, "
                  "%zu contacts, %lld list builds, %.0f bytes/particle, state hash %016llx\n",
                  solver.particles().size(), steps, omp_get_max_threads(), seconds, rate,
                  100.0 * cpu_seconds / seconds, solver.contact_count(),
                  solver.rebuild_count(), static_cast<double>(solver.bytes()) / static_cast<double>(solver.particles().size()),
                  static_cast<unsigned long long>(hash));
      return 0;
    }
    if (mode == "lammps-parameters") {
      // LAMMPS gran/hooke/history: F_n = k_n delta - m_eff gamma_n v_n, F_t = -k_t xi - m_eff gamma_t v_t,
      // so gamma = eta / m_eff with bedmix's eta (dem/contact_law.hpp) for equal 1 mm spheres.
      const auto s = bench::bed_settings();
      const double m = 925.0 * 3.14159265358979323846 / 6.0 * 1e-9;
      const auto pp = dem::ContactCoefficients::from(s.particle_contact);
      const auto pw = dem::ContactCoefficients::from(s.wall_contact);
      std::printf("-var kn %.17g -var kt %.17g -var gamman %.17g -var gammat %.17g -var xmu %.17g "
                  "-var knw %.17g -var ktw %.17g -var gammanw %.17g -var gammatw %.17g -var xmuw %.17g\n",
                  pp.normal_stiffness, pp.tangential_stiffness, pp.normal_damping(0.5 * m) / (0.5 * m),
                  pp.tangential_damping(0.5 * m) / (0.5 * m), pp.friction, pw.normal_stiffness, pw.tangential_stiffness,
                  pw.normal_damping(m) / m, pw.tangential_damping(m) / m, pw.friction);
      return 0;
    }
    std::fprintf(stderr, "usage: bench_dem_bed prepare COUNT bed.csv lammps.data | run bed.csv STEPS\n");
    return 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_dem_bed: %s\n", e.what());
    return e.exit_code();
  }
}

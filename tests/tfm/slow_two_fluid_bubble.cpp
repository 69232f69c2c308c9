// A single bubble in a two-fluid bed held at minimum fluidization (issue 18, "Checks of the bubble
// physics that are not the paper"): its rise velocity against the potential-flow bubble of a 2D bed,
// and its size against the void that was put in.
//
// Setup (docs/tfm.md section 7 has the reasons and the numbers):
// - the paper's particles (d = 1 mm, rho_s = 925 kg/m3), air at 2 bar, Beetstra drag, the paper's
//   kinetic theory (ma_ahmadi_gidaspow); no frictional stress (the paper's model, eqs 7-11), or a
//   Johnson-Jackson frictional pressure from a_min = the packed fraction (zero in the bed at rest,
//   resisting compaction beyond it; see Emulsion);
// - a 2D bed 72 mm wide, 84 mm deep at eps_s = 0.58 (the paper's packed fraction), fed at the
//   superficial velocity at which the Beetstra drag carries that bed's buoyant weight (0.2426 m/s;
//   not Ergun's u_mf, so the bed is at minimum fluidization in this model);
// - free-slip walls (the bed at rest loads no wall; the bubble should feel the walls as little as a
//   72 mm bed allows), Theta0 = 1e-8 m2/s2 (no kinetic solids pressure to start with), dt 1e-4 s;
// - a circular void of 12 mm centred 24 mm above the distributor: eps_s = 0 inside (each cell's
//   covered area from sub-points), the solids removed (not displaced), the gas reset to the
//   superficial velocity.
// The void is the connected set of cells with eps_s < 0.2; its rise velocity is the slope of its
// centroid's height from when it has risen half a diameter to when its top is 1.5 diameters below
// the bed surface.
// Theory: a bubble in a 2D bed is a cylinder through the bed's depth, so the 2D (cylindrical-cap)
// potential-flow result applies, u_b = 0.5 sqrt(g d_b) with d_b the diameter of a circle of the
// void's area (Davies & Taylor, Proc. R. Soc. A 200 (1950) 375; Pyle & Harrison, Chem. Eng. Sci. 22
// (1967) 531, not seen here; Nakamura et al., Chem. Eng. Process. 48 (2009) 178 measured 0.52 in a 2D
// bed), not the spherical-cap 0.711 sqrt(g d_b) of 3D beds (Kunii & Levenspiel 1991 eq 5.3), whose
// wall factor 1.2 exp(-1.49 d_b/D) (eq 5.4, after Wallis) is for a sphere in a tube; both are printed
// for reference.
// Run time (release, one thread, on the shared two-core machine at load ~8, 2026-12-22, two runs):
// 41-66 s for the two beds at rest, 25-50 s and 253-330 s for the 1.2 and 0.8 mm grids, 18 s for
// the paper model's bubble, 5.6-7.7 min in all; hence `slow`.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "closures/drag.hpp"
#include "closures/kinetic_theory.hpp"
#include "core/box.hpp"
#include "fluid/gas.hpp"
#include "tfm/two_fluid.hpp"

namespace bedmix::tfm {
namespace {

constexpr double g = constants::standard_gravity;
constexpr double pi = 3.14159265358979323846;

constexpr double bed_width = 0.072;           // D, m
constexpr double bed_depth = 0.084;           // static bed height at the packed fraction, m
constexpr double domain_height = 0.096;       // m
constexpr double packed_fraction = 0.58;      // the paper's static bed
constexpr double initial_diameter = 0.012;    // the void put in, m
constexpr double initial_centre = 0.024;      // its centre above the distributor, m
constexpr double void_threshold = 0.2;        // cells below this solids fraction belong to the void
constexpr double sample_interval = 0.005;     // s

// The superficial velocity at which the drag law's force on a uniform bed at `phi` carries its
// buoyant weight: beta(phi, w) w = phi (1 - phi) (rho_s - rho_g) g with the interstitial slip
// w = U / (1 - phi) (the solver's gas and solids momentum equations, eqs 2 and 8, at rest).
double minimum_fluidization_velocity(const TwoFluidSettings& s, double phi) {
  const double weight = phi * (1.0 - phi) * (s.solids.particle_density - s.gas_density) * g;
  auto residual = [&](double U) {
    const double w = U / (1.0 - phi);
    return closures::drag_coefficient(s.drag, phi, s.gas_density, w, s.gas_viscosity, s.solids.particle_diameter) * w -
           weight;
  };
  double lo = 1e-4, hi = 5.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (residual(mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The emulsion's stress at and above the packed fraction. `kinetic_only` is the paper's model (eqs
// 7-11, no frictional stress): nothing but the kinetic pressure (Theta ~ 1e-8 to 1e-3 m2/s2 here)
// and the packing limiter resists compaction beyond 0.58. `frictional_above_packed`: the
// Johnson-Jackson frictional pressure (and with it Schaeffer's viscosity) from a_min = the packed
// fraction, so that it is zero in the bed at rest (which therefore starts in the same state) and
// resists compaction beyond it, as the contacts of a real bed at minimum fluidization do; through
// Schaeffer's viscosity (capped at 100 Pa s) it also resists shear of the compacted emulsion, and
// that is what slows the bubble (docs/tfm.md: the pressure alone leaves it as fast as without).
enum class Emulsion { kinetic_only, frictional_above_packed };

TwoFluidSettings bubble_settings(Emulsion emulsion) {
  TwoFluidSettings s;
  s.gas_density = fluid::ideal_gas_density(2e5, 293.15);
  s.drag = closures::drag_law("beetstra_2007");
  // the paper case's particles: e_n 0.97 and friction 0.1 through the effective restitution (0.858)
  s.solids.restitution = closures::jenkins_zhang_effective_restitution(0.97, 0.1);
  if (emulsion == Emulsion::kinetic_only) {
    s.frictional_pressure = closures::frictional_pressure("none");
  } else {
    s.frictional_pressure = closures::frictional_pressure("johnson_jackson");
    s.frictional.min_solids_fraction = packed_fraction;
  }
  s.wall = WallSlip::free_slip;
  s.fraction_scheme = FractionScheme::superbee;  // the paper case's; upwind smears the void (docs/tfm.md)
  s.time_step = 1e-4;
  s.superficial_velocity = minimum_fluidization_velocity(s, packed_fraction);
  return s;
}

const char* name(Emulsion e) { return e == Emulsion::kinetic_only ? "kinetic stress only" : "friction above 0.58"; }

fluid::Grid bubble_grid(double cell) {
  return fluid::Grid::planar(Box{{0, 0, 0}, {bed_width, 1e-3, domain_height}}, static_cast<int>(std::lround(bed_width / cell)),
                             static_cast<int>(std::lround(domain_height / cell)));
}

struct Void {
  double x = 0.0, z = 0.0;  // centroid, m
  double area = 0.0;        // m2
  double top = 0.0;         // top of its highest cell, m
  double min_fraction = 1.0;
};

// The void: the largest 4-connected set of cells with eps_s < threshold that does not reach the top
// row (that one is the freeboard). Centroid and area from its cells.
bool find_void(const fluid::Grid& grid, const TwoFluidState& st, double threshold, Void& out) {
  const int nx = grid.cells[0], nz = grid.cells[2];
  const double hx = grid.h(0), hz = grid.h(2);
  auto es = [&](int c) { return st.solids_fraction[static_cast<std::size_t>(c)]; };
  std::vector<char> seen(static_cast<std::size_t>(nx * nz), 0);
  std::vector<int> stack;
  int best = 0;
  for (int start = 0; start < nx * nz; ++start) {
    if (seen[static_cast<std::size_t>(start)] || es(start) >= threshold) continue;
    seen[static_cast<std::size_t>(start)] = 1;
    stack.assign(1, start);
    int count = 0;
    bool open = false;
    Void v;
    while (!stack.empty()) {
      const int c = stack.back(), i = c % nx, k = c / nx;
      stack.pop_back();
      ++count;
      v.x += (i + 0.5) * hx;
      v.z += (k + 0.5) * hz;
      v.min_fraction = std::min(v.min_fraction, es(c));
      v.top = std::max(v.top, (k + 1) * hz);
      open = open || k == nz - 1;
      const int next[4][2] = {{i - 1, k}, {i + 1, k}, {i, k - 1}, {i, k + 1}};
      for (const auto& n : next) {
        if (n[0] < 0 || n[0] >= nx || n[1] < 0 || n[1] >= nz) continue;
        const int m = n[0] + nx * n[1];
        if (seen[static_cast<std::size_t>(m)] || es(m) >= threshold) continue;
        seen[static_cast<std::size_t>(m)] = 1;
        stack.push_back(m);
      }
    }
    if (open || count <= best) continue;
    best = count;
    v.x /= count;
    v.z /= count;
    v.area = count * hx * hz;
    out = v;
  }
  return best > 0;
}

// The gas the void's neighbourhood holds beyond the packed bed's: the sum of (phi_mf - eps_s)/phi_mf
// over the cells within 1.5 initial diameters of the centroid, times the cell area (m2).
double excess_gas_area(const fluid::Grid& grid, const TwoFluidState& st, const Void& v) {
  const int nx = grid.cells[0], nz = grid.cells[2];
  const double hx = grid.h(0), hz = grid.h(2), r = 1.5 * initial_diameter;
  double sum = 0.0;
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nx; ++i) {
      const double x = (i + 0.5) * hx - v.x, z = (k + 0.5) * hz - v.z;
      if (x * x + z * z <= r * r)
        sum += std::max(0.0, packed_fraction - st.solids_fraction[static_cast<std::size_t>(i + nx * k)]) / packed_fraction;
    }
  return sum * hx * hz;
}

// Removes the solids from the circle (each cell's covered area from 16 x 16 sub-points) and resets
// the vertical gas velocity to the superficial velocity over the new fractions, as initial_bed does.
void cut_void(const fluid::Grid& grid, const TwoFluidSettings& s, TwoFluidState& st) {
  const int nx = grid.cells[0], nz = grid.cells[2];
  const double hx = grid.h(0), hz = grid.h(2), r = 0.5 * initial_diameter, xc = 0.5 * bed_width;
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nx; ++i) {
      int inside = 0;
      for (int a = 0; a < 16; ++a)
        for (int b = 0; b < 16; ++b) {
          const double x = (i + (a + 0.5) / 16) * hx - xc, z = (k + (b + 0.5) / 16) * hz - initial_centre;
          inside += x * x + z * z < r * r;
        }
      st.solids_fraction[static_cast<std::size_t>(i + nx * k)] *= 1.0 - inside / 256.0;
    }
  auto es = [&](int i, int k) { return st.solids_fraction[static_cast<std::size_t>(i + nx * k)]; };
  for (int k = 0; k <= nz; ++k)
    for (int i = 0; i < nx; ++i) {
      const double e = k == 0 ? es(i, 0) : k == nz ? es(i, nz - 1) : 0.5 * (es(i, k - 1) + es(i, k));
      st.gas_velocity[2][static_cast<std::size_t>(i + nx * k)] = s.superficial_velocity / (1.0 - e);
    }
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Without a void the bed stays still: solids speeds below the top three cell rows (the surface row
// loosens in the first milliseconds: the face fractions average across the 0.58 / 0 step there).
TEST(TwoFluidBubble, BedAtMinimumFluidizationStaysStill) {
  for (Emulsion emulsion : {Emulsion::kinetic_only, Emulsion::frictional_above_packed}) {
    const TwoFluidSettings s = bubble_settings(emulsion);
    const double cell = 0.0012;
    const auto grid = bubble_grid(cell);
    const int nx = grid.cells[0], surface_row = static_cast<int>(std::lround(bed_depth / cell));
    TwoFluidSolver solver(grid, s);
    TwoFluidState st = solver.initial_bed(bed_depth, packed_fraction, 0.0, 1e-8);
    const auto t0 = std::chrono::steady_clock::now();
    double interior_speed = 0.0, any_speed = 0.0, interior_change = 0.0;
    while (st.time < 0.2) {  // the time the bubble below takes to cross the bed
      solver.step(st);
      for (int a : {0, 2}) {
        const int nfx = a == 0 ? nx + 1 : nx;
        const auto& v = st.solids_velocity[static_cast<std::size_t>(a)];
        for (std::size_t f = 0; f < v.size(); ++f) {
          any_speed = std::max(any_speed, std::abs(v[f]));
          if (static_cast<int>(f) / nfx < surface_row - 3) interior_speed = std::max(interior_speed, std::abs(v[f]));
        }
      }
      for (int c = 0; c < nx * (surface_row - 3); ++c)
        interior_change = std::max(interior_change, std::abs(st.solids_fraction[static_cast<std::size_t>(c)] - packed_fraction));
    }
    std::printf("bed at rest (%s), U = %.4f m/s (Beetstra drag carries eps_s %.2f): over 0.2 s max solids speed %.2e m/s "
                "below the top three rows (%.2e m/s anywhere), max |eps_s - %.2f| there %.2e; %.1f s\n",
                name(emulsion), s.superficial_velocity, packed_fraction, interior_speed, any_speed, packed_fraction,
                interior_change, seconds_since(t0));
    EXPECT_LT(interior_speed, 0.01) << name(emulsion);  // below 5 % of the rise velocity expected of the bubble (~0.2 m/s)
  }
}

struct Rise {
  double velocity = 0.0;          // least-squares slope of the centroid height over the window, m/s
  double first_half = 0.0, second_half = 0.0;
  double diameter = 0.0;          // mean area-equivalent diameter over the window, m
  double min_area = 0.0, max_area = 0.0, initial_area = 0.0;  // m2
  double diameter_03 = 0.0;       // the same with eps_s < 0.3
  double gas_start = 0.0, gas_end = 0.0;  // excess gas near the void at the window's ends, m2
  int samples = 0;
  double wall_seconds = 0.0;
};

double slope(const std::vector<double>& t, const std::vector<double>& z, std::size_t lo, std::size_t hi) {
  double st = 0, sz = 0, stt = 0, stz = 0;
  const double n = static_cast<double>(hi - lo);
  for (std::size_t i = lo; i < hi; ++i) {
    st += t[i];
    sz += z[i];
    stt += t[i] * t[i];
    stz += t[i] * z[i];
  }
  return (n * stz - st * sz) / (n * stt - st * st);
}

// The void's path on a grid of `cell`; the window where it rises steadily: from when its centroid
// has risen half an initial diameter (the start-up, in which the void's roof begins to fall and the
// gas flow through it sets in, is over) until its top is within 1.5 initial diameters of the bed
// surface (where the surface pulls the bubble up and it erupts).
Rise rise_on(Emulsion emulsion, double cell) {
  const TwoFluidSettings s = bubble_settings(emulsion);
  const auto grid = bubble_grid(cell);
  TwoFluidSolver solver(grid, s);
  TwoFluidState st = solver.initial_bed(bed_depth, packed_fraction, 0.0, 1e-8);
  cut_void(grid, s, st);
  Rise r;
  std::vector<double> t, z, d, d03, area, gas;
  const auto t0 = std::chrono::steady_clock::now();
  double next = 0.0;
  while (st.time < 0.4) {
    if (st.time >= next - 1e-12) {
      next += sample_interval;
      Void v, v03;
      if (!find_void(grid, st, void_threshold, v)) break;
      if (st.time == 0.0) r.initial_area = v.area;
      if (v.top > bed_depth - 1.5 * initial_diameter) break;
      if (v.z >= initial_centre + 0.5 * initial_diameter) {
        find_void(grid, st, 0.3, v03);
        t.push_back(st.time);
        z.push_back(v.z);
        area.push_back(v.area);
        d.push_back(std::sqrt(4.0 * v.area / pi));
        d03.push_back(std::sqrt(4.0 * v03.area / pi));
        gas.push_back(excess_gas_area(grid, st, v));
        std::printf("  %s, %.1f mm cells, t %.3f s: centroid (%.2f, %.2f) mm, d_b %.2f mm (eps_s < 0.3: %.2f mm), min eps_s %.3f, "
                    "excess gas %.3g m2\n",
                    name(emulsion), 1e3 * cell, st.time, 1e3 * v.x, 1e3 * v.z, 1e3 * d.back(), 1e3 * d03.back(), v.min_fraction, gas.back());
      }
    }
    solver.step(st);
  }
  r.wall_seconds = seconds_since(t0);
  r.samples = static_cast<int>(t.size());
  if (r.samples < 6) return r;
  const std::size_t n = t.size();
  r.velocity = slope(t, z, 0, n);
  r.first_half = slope(t, z, 0, n / 2);
  r.second_half = slope(t, z, n / 2, n);
  for (std::size_t i = 0; i < n; ++i) {
    r.diameter += d[i] / static_cast<double>(n);
    r.diameter_03 += d03[i] / static_cast<double>(n);
  }
  r.min_area = *std::min_element(area.begin(), area.end());
  r.max_area = *std::max_element(area.begin(), area.end());
  r.gas_start = gas.front();
  r.gas_end = gas.back();
  return r;
}

// Prints the comparison and checks the rise velocity (the 20 %) and the void's area.
void check_rise(Emulsion emulsion, double cell, const Rise& r) {
  const double u2d = 0.5 * std::sqrt(g * r.diameter), u3d = 0.711 * std::sqrt(g * r.diameter);
  const double ratio = r.diameter / bed_width, wall = ratio > 0.125 ? 1.2 * std::exp(-1.49 * ratio) : 1.0;
  std::printf("%s, %.1f mm cells (%.0f across the void): rise %.4f m/s over %d samples (first half %.4f, second %.4f); "
              "d_b %.2f mm (eps_s < 0.3: %.2f mm), d_b/D %.3f\n"
              "  2D theory 0.5 sqrt(g d_b) = %.4f m/s: measured %+.1f %%, u_b/sqrt(g d_b) = %.3f; "
              "3D 0.711 sqrt(g d_b) = %.4f m/s (x wall factor %.3f = %.4f)\n"
              "  void area %.3g-%.3g m2 against %.3g m2 at the start (%+.0f %% / %+.0f %%); excess gas near it %.3g -> %.3g m2; "
              "%.1f s\n",
              name(emulsion), 1e3 * cell, initial_diameter / cell, r.velocity, r.samples, r.first_half, r.second_half,
              1e3 * r.diameter, 1e3 * r.diameter_03, ratio, u2d, 100.0 * (r.velocity / u2d - 1.0),
              r.velocity / std::sqrt(g * r.diameter), u3d, wall, u3d * wall, r.min_area, r.max_area, r.initial_area,
              100.0 * (r.min_area / r.initial_area - 1.0), 100.0 * (r.max_area / r.initial_area - 1.0), r.gas_start, r.gas_end,
              r.wall_seconds);
  EXPECT_NEAR(r.velocity, u2d, 0.2 * u2d) << name(emulsion) << ", rise velocity on the " << cell << " m grid";
  // Two-phase theory conserves the bubble's volume to first order (the hydrostatic expansion over
  // the rise is 0.2 %); a threshold on a grid of 10-15 cells across the void moves its area by about
  // a ring of one cell, 25-40 %, so the band is +-30 % of the void put in.
  EXPECT_GT(r.min_area, 0.7 * r.initial_area) << name(emulsion) << ", void area on the " << cell << " m grid";
  EXPECT_LT(r.max_area, 1.3 * r.initial_area) << name(emulsion) << ", void area on the " << cell << " m grid";
}

// The emulsion with a frictional pressure above the packed fraction, on two grids.
TEST(TwoFluidBubble, SingleBubbleRisesAtTheTwoDimensionalVelocity) {
  std::vector<Rise> rises;
  for (double cell : {0.0012, 0.0008}) {  // 10 and 15 cells across the initial void
    const Rise r = rise_on(Emulsion::frictional_above_packed, cell);
    ASSERT_GE(r.samples, 6) << "too few samples of a steadily rising void on the " << cell << " m grid";
    check_rise(Emulsion::frictional_above_packed, cell, r);
    rises.push_back(r);
  }
  EXPECT_NEAR(rises[0].velocity, rises[1].velocity, 0.1 * rises[1].velocity);  // the grid does not decide the answer
}

// The paper's model (kinetic stress only) on the coarser grid (docs/tfm.md has the finer grid's,
// the same to 1 %): the check issue 18 asks for, of the bed that is to reproduce the paper.
TEST(TwoFluidBubble, PaperModelBubbleRisesAtTheTwoDimensionalVelocity) {
  const Rise r = rise_on(Emulsion::kinetic_only, 0.0012);
  ASSERT_GE(r.samples, 6) << "too few samples of a steadily rising void";
  check_rise(Emulsion::kinetic_only, 0.0012, r);
}

}  // namespace
}  // namespace bedmix::tfm

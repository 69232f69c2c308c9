#include "dpm/coupling.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>

#include "core/constants.hpp"
#include "core/error.hpp"

namespace bedmix::dpm {
namespace {

using fluid::Field;
using fluid::FaceField;
using fluid::Grid;
using fluid::Index3;
using fluid::operator-;

// Kernel D along one axis: the two samples around x of a lattice whose sample i lies at
// origin + (i + shift) h, clamped to the valid indices [lo, hi] (weights always sum to 1).
struct AxisStencil {
  int index[2] = {0, 0};
  double weight[2] = {1.0, 0.0};
};

AxisStencil axis_stencil(double x, double origin, double h, double shift, int lo, int hi) {
  AxisStencil s;
  if (hi <= lo) {
    s.index[0] = s.index[1] = lo;
    return s;
  }
  const double t = (x - origin) / h - shift;
  int i0 = static_cast<int>(std::floor(t));
  double w = t - i0;
  if (i0 < lo) {
    i0 = lo;
    w = 0.0;
  } else if (i0 >= hi) {
    i0 = hi - 1;
    w = 1.0;
  }
  s.index[0] = i0;
  s.index[1] = i0 + 1;
  s.weight[0] = 1.0 - w;
  s.weight[1] = w;
  return s;
}

// The stencil of x for the faces normal to `component` (>= 0) whose velocity is an unknown, given
// their index range (fluid::unknown_face_range), or for the cell centres (component < 0).
std::array<AxisStencil, 3> face_stencil(const Grid& g, const std::array<int, 2>& range, int component, const Vec3& x) {
  std::array<AxisStencil, 3> s;
  for (int a = 0; a < 3; ++a) {
    const auto sa = static_cast<std::size_t>(a);
    s[sa] = a == component ? axis_stencil(x[sa], g.origin[sa], g.h(a), 0.0, range[0], range[1])
                           : axis_stencil(x[sa], g.origin[sa], g.h(a), 0.5, 0, g.count(a) - 1);
  }
  return s;
}

// The stencil of x for the cell centres.
std::array<AxisStencil, 3> cell_stencil(const Grid& g, const Vec3& x) { return face_stencil(g, {0, 0}, -1, x); }

// Calls f(index, weight) for the (up to) 8 samples of a stencil with non-zero weight.
template <class F>
void for_each_sample(const std::array<AxisStencil, 3>& s, F&& f) {
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        const double w = s[0].weight[i] * s[1].weight[j] * s[2].weight[k];
        if (w == 0.0) continue;
        f(Index3{s[0].index[i], s[1].index[j], s[2].index[k]}, w);
      }
}

// The face stencils of x for the three velocity components, and their index ranges.
using FaceStencils = std::array<std::array<AxisStencil, 3>, 3>;
using FaceRanges = std::array<std::array<int, 2>, 3>;
FaceRanges face_ranges(const Grid& g, const fluid::Boundaries& bc) {
  FaceRanges r{};
  for (int a = 0; a < 3; ++a)
    if (g.is_active(a)) r[static_cast<std::size_t>(a)] = fluid::unknown_face_range(g, bc, a);
  return r;
}
FaceStencils face_stencils(const Grid& g, const FaceRanges& ranges, const Vec3& x) {
  FaceStencils s{};
  for (int a = 0; a < 3; ++a)
    if (g.is_active(a)) s[static_cast<std::size_t>(a)] = face_stencil(g, ranges[static_cast<std::size_t>(a)], a, x);
  return s;
}
// The gas velocity at a particle from its face stencils (as interpolate_velocity).
Vec3 gather_velocity(const Grid& g, const FaceStencils& s, const FaceField& velocity) {
  Vec3 u{};
  for (int a = 0; a < 3; ++a) {
    if (!g.is_active(a)) continue;
    const auto sa = static_cast<std::size_t>(a);
    double value = 0.0;
    for_each_sample(s[sa], [&](const Index3& f, double w) { value += w * velocity[a](f); });
    u[sa] = value;
  }
  return u;
}
// The pressure gradient at a particle: face differences with the weights of its face stencils.
Vec3 gather_pressure_gradient(const Grid& g, const FaceStencils& s, const Field& pressure) {
  Vec3 gradient{};
  for (int a = 0; a < 3; ++a) {
    if (!g.is_active(a)) continue;
    const auto sa = static_cast<std::size_t>(a);
    const Index3 e = fluid::unit_index(a);
    const double inv_h = 1.0 / g.h(a);
    double value = 0.0;
    for_each_sample(s[sa], [&](const Index3& f, double w) { value += w * (pressure(f) - pressure(f - e)) * inv_h; });
    gradient[sa] = value;
  }
  return gradient;
}

double sphere_volume(double radius) { return 4.0 / 3.0 * constants::pi * radius * radius * radius; }

using Stencil = ParticleStencils::Stencil;
using Steps = std::array<std::ptrdiff_t, 3>;

Stencil packed(const std::array<AxisStencil, 3>& s) {
  Stencil out;
  for (std::size_t a = 0; a < 3; ++a) {
    out.lower[a] = s[a].index[0];
    out.upper_weight[a] = s[a].weight[1];
  }
  return out;
}

// The memory offsets of a lattice's upper samples in `layout` (0 along an axis with one sample).
Steps sample_steps(const fluid::Layout& layout, const std::array<bool, 3>& two) {
  Steps steps{};
  for (std::size_t a = 0; a < 3; ++a) steps[a] = two[a] ? layout.stride[a] : 0;
  return steps;
}

// Calls f(offset, weight) for the 8 samples of a stencil, offset from the lower sample by `steps`,
// in the order and with the weights of for_each_sample. Without its skipping of zero weights (no
// branches): a zero weight adds +0 to a finite sum, and a single-sample axis has step 0, so no
// sample outside the lattice is touched.
template <class F>
inline void for_each_corner(const Stencil& s, const Steps& steps, F&& f) {
  const double wx[2] = {1.0 - s.upper_weight[0], s.upper_weight[0]};
  const double wy[2] = {1.0 - s.upper_weight[1], s.upper_weight[1]};
  const double wz[2] = {1.0 - s.upper_weight[2], s.upper_weight[2]};
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j) {
      const double wxy0 = wx[0] * wy[j], wxy1 = wx[1] * wy[j];
      const std::ptrdiff_t d = j * steps[1] + k * steps[2];
      f(d, wxy0 * wz[k]);
      f(d + steps[0], wxy1 * wz[k]);
    }
}

// The stencil's weighted sum of a field whose layout `steps` came from.
inline double gather(const Stencil& s, const Steps& steps, const Field& field) {
  const double* base = field.values().data() + field.layout().index(s.lower);
  double value = 0.0;
  for_each_corner(s, steps, [&](std::ptrdiff_t d, double w) { value += w * base[d]; });
  return value;
}

// Blocks of particles the threaded scatters split the particles into: one per thread, none below
// about a thousand particles (the threads would cost more than they save).
int scatter_blocks(std::size_t n) {
  return std::max(1, std::min(omp_get_max_threads(), static_cast<int>(n / 1000)));
}

// Adds every particle's contributions onto `targets`: add(p, data) adds particle p's into arrays
// data[t] laid out as targets[t]. One block: straight into the targets, in particle order. More:
// each block of consecutive particles into its own zeroed buffers (a thread per block), then the
// buffers added to the targets in block order -- the same sums from run to run for a fixed thread
// count, no atomics.
template <class F>
void scatter_in_blocks(std::size_t n, std::span<Field* const> targets, std::vector<double>& buffer, F&& add) {
  constexpr std::size_t max_targets = 6;
  const std::size_t count = std::min(targets.size(), max_targets);
  const int blocks = scatter_blocks(n);
  if (blocks == 1) {
    std::array<double*, max_targets> data{};
    for (std::size_t t = 0; t < count; ++t) data[t] = targets[t]->values().data();
    for (std::size_t p = 0; p < n; ++p) add(p, data);
    return;
  }
  std::array<std::size_t, max_targets + 1> start{};
  for (std::size_t t = 0; t < count; ++t) start[t + 1] = start[t] + targets[t]->values().size();
  const std::size_t per_block = start[count];
  buffer.assign(per_block * static_cast<std::size_t>(blocks), 0.0);
  const auto block_count = static_cast<std::size_t>(blocks);
  const auto total = static_cast<std::ptrdiff_t>(per_block);
  // One parallel region (its barrier between the block sums and their addition): on a loaded
  // machine every region start and barrier waits for a descheduled thread.
#pragma omp parallel num_threads(blocks)
  {
    const int team = omp_get_num_threads();
    for (int b = omp_get_thread_num(); b < blocks; b += team) {
      const auto sb = static_cast<std::size_t>(b);
      std::array<double*, max_targets> data{};
      for (std::size_t t = 0; t < count; ++t) data[t] = buffer.data() + sb * per_block + start[t];
      const std::size_t first = n * sb / block_count, last = n * (sb + 1) / block_count;
      for (std::size_t p = first; p < last; ++p) add(p, data);
    }
#pragma omp barrier
#pragma omp for schedule(static)
    for (std::ptrdiff_t q = 0; q < total; ++q) {
      const auto i = static_cast<std::size_t>(q);
      std::size_t t = 0;
      while (i >= start[t + 1]) ++t;
      double& target = targets[t]->values()[i - start[t]];
      for (std::size_t b = 0; b < block_count; ++b) target += buffer[b * per_block + i];
    }
  }
}

// Kernel D's particle volumes on the cell centres (the stencils' cell lattice), added onto `solids`.
void scatter_solids_volume(const dem::ParticleStore& particles, const ParticleStencils& stencils, Field& solids) {
  const int c = ParticleStencils::cell_lattice;
  const Steps steps = sample_steps(solids.layout(), stencils.two_samples(c));
  const fluid::Layout layout = solids.layout();
  Field* const target[1] = {&solids};
  scatter_in_blocks(stencils.size(), target, stencils.scatter_buffer(), [&](std::size_t p, const auto& data) {
    const Stencil& s = stencils.at(c, p);
    const double volume = sphere_volume(particles.radius[p]);
    double* base = data[0] + layout.index(s.lower);
    for_each_corner(s, steps, [&](std::ptrdiff_t d, double w) { base[d] += w * volume; });
  });
}

Field solids_volume_field(const Grid& grid, const dem::ParticleStore& particles) {
  Field solids = fluid::make_cell_field(grid, 0.0);
  scatter_solids_volume(particles, ParticleStencils(grid, fluid::Boundaries::closed_box(), particles), solids);
  return solids;
}

// The two-grid mapping (map_solids_volume): kernel D on the coarse cells of r gas cells per active
// axis, then the coarse solids fraction interpolated to the gas cell centres by one linear pass
// per axis (clamped, or wrapped at periodic faces), so that each coarse value's weights over the r
// times more gas cells of an axis sum to r, and the result scaled back to gas-cell volumes.
void two_grid_solids_volume(const Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles,
                            int r, Field& solids) {
  std::array<int, 3> coarse{};
  for (int a = 0; a < 3; ++a) {
    const auto sa = static_cast<std::size_t>(a);
    const int ratio = grid.is_active(a) ? r : 1;
    if (grid.count(a) % ratio != 0)
      throw Error("the two-grid mapping needs a cell count divisible by the coarsening " + std::to_string(r) +
                      " on every axis (axis " + std::to_string(a) + " has " + std::to_string(grid.count(a)) + ")",
                  "[dpm] coarsening", "change [grid] cells or the coarsening");
    coarse[sa] = grid.count(a) / ratio;
  }
  // Coarse lattice values, then refined axis by axis: dims[] holds the current extent per axis.
  std::array<int, 3> dims = coarse;
  const auto flat = [](const std::array<int, 3>& d, int i, int j, int k) {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(d[1]) + static_cast<std::size_t>(j)) *
               static_cast<std::size_t>(d[0]) +
           static_cast<std::size_t>(i);
  };
  std::vector<double> values(static_cast<std::size_t>(coarse[0]) * static_cast<std::size_t>(coarse[1]) *
                                 static_cast<std::size_t>(coarse[2]),
                             0.0);
  for (std::size_t p = 0; p < particles.size(); ++p) {
    std::array<AxisStencil, 3> s;
    for (int a = 0; a < 3; ++a) {
      const auto sa = static_cast<std::size_t>(a);
      const double h = grid.h(a) * (grid.is_active(a) ? r : 1);
      s[sa] = axis_stencil(particles.x[p][sa], grid.origin[sa], h, 0.5, 0, coarse[sa] - 1);
    }
    const double volume = sphere_volume(particles.radius[p]);
    for_each_sample(s, [&](const Index3& c, double w) { values[flat(coarse, c[0], c[1], c[2])] += w * volume; });
  }
  for (int a = 0; a < 3; ++a) {
    const auto sa = static_cast<std::size_t>(a);
    if (!grid.is_active(a) || r == 1) continue;
    const int nc = coarse[sa];
    const bool periodic = bc.periodic(a) && nc > 1;
    std::array<int, 3> refined = dims;
    refined[sa] = grid.count(a);
    std::vector<double> next(static_cast<std::size_t>(refined[0]) * static_cast<std::size_t>(refined[1]) *
                                 static_cast<std::size_t>(refined[2]),
                             0.0);
    struct Pair {
      int j0, j1;
      double w0, w1;
    };
    std::vector<Pair> pairs(static_cast<std::size_t>(refined[sa]));
    for (int fine = 0; fine < refined[sa]; ++fine) {
      // The gas cell's centre in coarse cells from the first coarse centre, and its two coarse cells.
      const double t = (fine + 0.5) / r - 0.5;
      int j0 = static_cast<int>(std::floor(t));
      double w = t - j0;
      int j1 = j0 + 1;
      if (periodic) {
        j0 = (j0 % nc + nc) % nc;
        j1 = (j1 % nc + nc) % nc;
      } else if (j0 < 0) {
        j0 = j1 = 0;
        w = 0.0;
      } else if (j1 > nc - 1) {
        j0 = j1 = nc - 1;
        w = 0.0;
      }
      // Divided by r: the r gas cells per coarse cell share its value (the sum is kept).
      pairs[static_cast<std::size_t>(fine)] = {j0, j1, (1.0 - w) / r, w / r};
    }
    for (int k = 0; k < refined[2]; ++k)
      for (int j = 0; j < refined[1]; ++j)
        for (int i = 0; i < refined[0]; ++i) {
          std::array<int, 3> lo{i, j, k};
          std::array<int, 3> hi = lo;
          const Pair& q = pairs[static_cast<std::size_t>(lo[sa])];
          lo[sa] = q.j0;
          hi[sa] = q.j1;
          next[flat(refined, i, j, k)] =
              q.w0 * values[flat(dims, lo[0], lo[1], lo[2])] + q.w1 * values[flat(dims, hi[0], hi[1], hi[2])];
        }
    values = std::move(next);
    dims = refined;
  }
  fluid::for_each_cell(grid, [&](const Index3& c) { solids(c) += values[flat(dims, c[0], c[1], c[2])]; });
}

// One explicit step of the 1D heat equation along `axis` with alpha = D dt / h^2 <= 1/2: the flux
// between neighbouring cells is alpha (f_j - f_i), none through a wall, inlet or outlet, and
// periodic faces wrap; every flux leaves one cell and enters another, so the sum is kept exactly
// (to round-off).
void diffuse_axis(const Grid& grid, const fluid::Boundaries& bc, Field& f, int axis, double alpha) {
  const Field old = f;
  const int n = grid.count(axis);
  const bool periodic = bc.periodic(axis);
  const auto sa = static_cast<std::size_t>(axis);
  fluid::for_each_cell(grid, [&](const Index3& c) {
    double change = 0.0;
    for (int side : {-1, 1}) {
      Index3 other = c;
      other[sa] += side;
      if (other[sa] < 0 || other[sa] >= n) {
        if (!periodic || n < 2) continue;
        other[sa] = (other[sa] + n) % n;
      }
      change += old(other) - old(c);
    }
    f(c) = old(c) + alpha * change;
  });
}

// The diffused mapping (map_solids_volume): per axis, n steps of alpha = sigma^2 / (2 n h^2) <= 1/2
// add the variance 2 n alpha h^2 = sigma^2: the tent-kernel field convolved with a Gaussian of
// standard deviation sigma (diffusion-based coarse graining, Sun & Xiao 2015, Int. J. Multiphase
// Flow 77:142, bandwidth b = sqrt(2) sigma).
void diffuse(const Grid& grid, const fluid::Boundaries& bc, double diffusion_length, Field& solids) {
  for (int a = 0; a < 3; ++a) {
    if (!grid.is_active(a) || grid.count(a) < 2) continue;
    const double ratio = diffusion_length * diffusion_length / (grid.h(a) * grid.h(a));
    const int steps = std::max(1, static_cast<int>(std::ceil(ratio)));
    const double alpha = ratio / (2.0 * steps);
    for (int k = 0; k < steps; ++k) diffuse_axis(grid, bc, solids, a, alpha);
  }
}

}  // namespace

void ParticleStencils::compute(const Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles) {
  size_ = particles.size();
  const FaceRanges ranges = face_ranges(grid, bc);
  for (int l = 0; l < 4; ++l) {
    const auto sl = static_cast<std::size_t>(l);
    active_[sl] = l == cell_lattice || grid.is_active(l);
    if (!active_[sl]) {
      stencils_[sl].clear();
      continue;
    }
    // The single-sample axes: as axis_stencil's hi <= lo.
    for (int a = 0; a < 3; ++a) {
      const bool along = a == l;
      const int lo = along ? ranges[sl][0] : 0;
      const int hi = along ? ranges[sl][1] : grid.count(a) - 1;
      two_[sl][static_cast<std::size_t>(a)] = hi > lo;
    }
    stencils_[sl].resize(size_);
  }
  const auto count = static_cast<std::ptrdiff_t>(size_);
#pragma omp parallel for schedule(static) if (scatter_blocks(size_) > 1)
  for (std::ptrdiff_t q = 0; q < count; ++q) {
    const auto p = static_cast<std::size_t>(q);
    const Vec3& x = particles.x[p];
    const std::array<AxisStencil, 3> cell = cell_stencil(grid, x);
    stencils_[cell_lattice][p] = packed(cell);
    // A face lattice differs from the cell lattice only along its own axis (face_stencil): the
    // other two axes are copied, the same numbers as computing them again.
    for (int a = 0; a < 3; ++a) {
      if (!grid.is_active(a)) continue;
      const auto sa = static_cast<std::size_t>(a);
      std::array<AxisStencil, 3> face = cell;
      face[sa] = axis_stencil(x[sa], grid.origin[sa], grid.h(a), 0.0, ranges[sa][0], ranges[sa][1]);
      stencils_[sa][p] = packed(face);
    }
  }
}

void map_solids_volume(const Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles,
                       const ParticleStencils& stencils, const CouplingSettings& settings, Field& solids) {
  if (solids.values().size() != fluid::cell_layout(grid).size()) solids = fluid::make_cell_field(grid, 0.0);
  else solids.fill(0.0);
  if (settings.coarsening > 1) {
    two_grid_solids_volume(grid, bc, particles, settings.coarsening, solids);
    return;
  }
  scatter_solids_volume(particles, stencils, solids);
  if (settings.diffusion_length > 0.0) diffuse(grid, bc, settings.diffusion_length, solids);
}

fluid::Field map_solids_volume(const Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles,
                               double diffusion_length) {
  CouplingSettings settings;
  settings.diffusion_length = diffusion_length;
  Field solids;
  map_solids_volume(grid, bc, particles, ParticleStencils(grid, bc, particles), settings, solids);
  return solids;
}

void CouplingSettings::validate() const {
  // A contract: sim::read_dpm_case refuses each of these at its key of [dpm].
  const std::string where = "dpm::CouplingSettings";
  if (!(porosity_floor > 0.0 && porosity_floor < 1.0))
    throw internal_error("porosity_floor = " + std::to_string(porosity_floor) + " is outside (0, 1)", where);
  if (!(diffusion_length >= 0.0) || !std::isfinite(diffusion_length))
    throw internal_error("diffusion_length must be zero (tent kernel) or positive", where);
  if (coarsening < 1)
    throw internal_error("coarsening = " + std::to_string(coarsening) + " must be at least 1", where);
  if (coarsening > 1 && diffusion_length > 0.0)
    throw internal_error("the two-grid mapping and the diffused mapping cannot be combined", where);
}

double mapped_solids_volume(const Grid& grid, const dem::ParticleStore& particles) {
  const Field solids = solids_volume_field(grid, particles);
  double total = 0.0;
  fluid::for_each_cell(grid, [&](const Index3& c) { total += solids(c); });
  return total;
}

void map_porosity(const Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles,
                  const ParticleStencils& stencils, const CouplingSettings& settings, Field& eps) {
  map_solids_volume(grid, bc, particles, stencils, settings, eps);
  const double inv_volume = 1.0 / grid.cell_volume();
  const double floor = settings.porosity_floor;
  fluid::for_each_cell(grid, [&](const Index3& c) { eps(c) = std::max(1.0 - eps(c) * inv_volume, floor); });
  fluid::fill_scalar_ghosts(grid, bc, eps.view());
}

Field map_porosity(const Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles,
                   double porosity_floor, double diffusion_length) {
  CouplingSettings settings;
  settings.porosity_floor = porosity_floor;
  settings.diffusion_length = diffusion_length;
  Field eps;
  map_porosity(grid, bc, particles, ParticleStencils(grid, bc, particles), settings, eps);
  return eps;
}

double interpolate_porosity(const Grid& grid, const Field& porosity, const Vec3& x) {
  double value = 0.0;
  for_each_sample(cell_stencil(grid, x), [&](const Index3& c, double w) { value += w * porosity(c); });
  return value;
}

Vec3 interpolate_velocity(const Grid& grid, const fluid::Boundaries& bc, const FaceField& velocity, const Vec3& x) {
  return gather_velocity(grid, face_stencils(grid, face_ranges(grid, bc), x), velocity);
}

Vec3 interpolate_pressure_gradient(const Grid& grid, const fluid::Boundaries& bc, const Field& pressure,
                                   const Vec3& x) {
  return gather_pressure_gradient(grid, face_stencils(grid, face_ranges(grid, bc), x), pressure);
}

void map_drag(const Grid& grid, const dem::ParticleStore& particles, const ParticleStencils& stencils,
              const Field& porosity, const FaceField& gas_velocity, const Vec3& gravity,
              const std::vector<Vec3>& other_force, double dt, const CouplingSettings& settings,
              const fluid::GasProperties& gas, DragFields& out) {
  const closures::DragLaw law = closures::drag_law(settings.drag);
  for (int a = 0; a < 3; ++a) {
    const std::size_t size = fluid::face_layout(grid, a).size();
    for (FaceField* f : {&out.drag, &out.drag_times_solids_velocity}) {
      if ((*f)[a].values().size() != size) (*f)[a] = fluid::Field(fluid::face_layout(grid, a), 0.0);
      else (*f)[a].fill(0.0);
    }
  }
  const std::size_t n = particles.size();
  ParticleCoupling& pc = out.particles;
  pc.coefficient.resize(n);
  pc.predicted_velocity.resize(n);
  pc.porosity.resize(n);
  const double inv_volume = 1.0 / grid.cell_volume();
  const int c = ParticleStencils::cell_lattice;
  const Steps cell_steps = sample_steps(porosity.layout(), stencils.two_samples(c));
  std::array<Steps, 3> face_steps{};
  for (int a = 0; a < 3; ++a)
    if (stencils.active(a))
      face_steps[static_cast<std::size_t>(a)] = sample_steps(gas_velocity[a].layout(), stencils.two_samples(a));
  std::array<Field*, 6> targets{};
  std::array<int, 6> target_axis{};
  std::size_t t = 0;
  for (int a = 0; a < 3; ++a) {
    if (!stencils.active(a)) continue;
    targets[t] = &out.drag[a];
    target_axis[t++] = a;
    targets[t] = &out.drag_times_solids_velocity[a];
    target_axis[t++] = a;
  }
  // Per particle its coefficient and predicted velocity (independent of the others), then its
  // share of the face sums, in the same pass (one parallel region).
  scatter_in_blocks(n, std::span<Field* const>(targets.data(), t), stencils.scatter_buffer(),
                    [&](std::size_t p, const auto& data) {
                      const double eps = gather(stencils.at(c, p), cell_steps, porosity);
                      // The particle's own volume is in its cells, so eps_s > 0; the bound guards round-off only.
                      const double solids = std::max(1.0 - eps, 1e-12);
                      Vec3 u{};
                      for (int a = 0; a < 3; ++a)
                        if (stencils.active(a))
                          u[static_cast<std::size_t>(a)] =
                              gather(stencils.at(a, p), face_steps[static_cast<std::size_t>(a)], gas_velocity[a]);
                      Vec3 v = particles.v[p];
                      if (grid.dimension == 2) v.y = 0.0;
                      const double diameter = 2.0 * particles.radius[p];
                      const double beta = closures::drag_coefficient(law, solids, gas.density, norm(u - v),
                                                                     gas.viscosity, diameter);
                      // Eq 5's drag V_i beta / eps_s (u - v_i), made implicit in v_i over the gas step.
                      const double k = sphere_volume(particles.radius[p]) * beta / solids;
                      const double m = particles.mass[p];
                      Vec3 predicted = particles.v[p] + dt * gravity;
                      if (!other_force.empty()) predicted += (dt / m) * other_force[p];
                      const double coefficient = k / (1.0 + dt * k / m);
                      pc.coefficient[p] = coefficient;
                      pc.predicted_velocity[p] = predicted;
                      pc.porosity[p] = eps;
                      const double k_cell = coefficient * inv_volume;
                      for (std::size_t e = 0; e < t; e += 2) {
                        const int a = target_axis[e];
                        const auto sa = static_cast<std::size_t>(a);
                        const double kv_cell = k_cell * predicted[sa];
                        const Stencil& st = stencils.at(a, p);
                        const std::ptrdiff_t offset = targets[e]->layout().index(st.lower);
                        double* drag = data[e] + offset;
                        double* drag_v = data[e + 1] + offset;
                        for_each_corner(st, face_steps[sa], [&](std::ptrdiff_t d, double w) {
                          drag[d] += w * k_cell;
                          drag_v[d] += w * kv_cell;
                        });
                      }
                    });
}

DragFields map_drag(const Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles,
                    const Field& porosity, const FaceField& gas_velocity, const Vec3& gravity,
                    const std::vector<Vec3>& other_force, double dt, const CouplingSettings& settings,
                    const fluid::GasProperties& gas) {
  DragFields out;
  map_drag(grid, particles, ParticleStencils(grid, bc, particles), porosity, gas_velocity, gravity, other_force, dt,
           settings, gas, out);
  return out;
}

void particle_forces(const Grid& grid, const dem::ParticleStore& particles, const ParticleStencils& stencils,
                     const fluid::GasState& gas, const ParticleCoupling& coupling, std::vector<Vec3>& drag_force,
                     std::vector<Vec3>& pressure_force) {
  const std::size_t n = particles.size();
  drag_force.resize(n);
  pressure_force.resize(n);
  std::array<Steps, 3> velocity_steps{}, pressure_steps{};
  std::array<double, 3> inv_h{};
  for (int a = 0; a < 3; ++a) {
    if (!stencils.active(a)) continue;
    const auto sa = static_cast<std::size_t>(a);
    velocity_steps[sa] = sample_steps(gas.velocity[a].layout(), stencils.two_samples(a));
    pressure_steps[sa] = sample_steps(gas.pressure.layout(), stencils.two_samples(a));
    inv_h[sa] = 1.0 / grid.h(a);
  }
  const double* pressure = gas.pressure.values().data();
  const fluid::Layout& pressure_layout = gas.pressure.layout();
  const auto count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) if (scatter_blocks(n) > 1)
  for (std::ptrdiff_t q = 0; q < count; ++q) {
    const auto p = static_cast<std::size_t>(q);
    Vec3 u{}, gradient{};
    for (int a = 0; a < 3; ++a) {
      if (!stencils.active(a)) continue;
      const auto sa = static_cast<std::size_t>(a);
      const Stencil& st = stencils.at(a, p);
      u[sa] = gather(st, velocity_steps[sa], gas.velocity[a]);
      // Face differences of the pressure with the weights of the face stencil.
      const double* base = pressure + pressure_layout.index(st.lower);
      const std::ptrdiff_t e = pressure_layout.stride[sa];
      double value = 0.0;
      for_each_corner(st, pressure_steps[sa],
                      [&](std::ptrdiff_t d, double w) { value += w * (base[d] - base[d - e]) * inv_h[sa]; });
      gradient[sa] = value;
    }
    Vec3 slip = u - coupling.predicted_velocity[p];
    if (grid.dimension == 2) slip.y = 0.0;
    drag_force[p] = coupling.coefficient[p] * slip;
    pressure_force[p] = -sphere_volume(particles.radius[p]) * gradient;
  }
}

void particle_forces(const Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles,
                     const fluid::GasState& gas, const ParticleCoupling& coupling, std::vector<Vec3>& drag_force,
                     std::vector<Vec3>& pressure_force) {
  particle_forces(grid, particles, ParticleStencils(grid, bc, particles), gas, coupling, drag_force, pressure_force);
}

Vec3 gas_drag_sink(const Grid& grid, const fluid::Boundaries& bc, const FaceField& drag,
                   const FaceField& drag_times_solids_velocity, const FaceField& gas_velocity) {
  Vec3 total{};
  const double volume = grid.cell_volume();
  for (int a = 0; a < 3; ++a) {
    if (!grid.is_active(a)) continue;
    const auto range = fluid::unknown_face_range(grid, bc, a);
    double sum = 0.0;
    fluid::for_each_face(grid, a, range[0], range[1], [&](const Index3& f) {
      sum += volume * (drag[a](f) * gas_velocity[a](f) - drag_times_solids_velocity[a](f));
    });
    total[static_cast<std::size_t>(a)] = sum;
  }
  return total;
}

}  // namespace bedmix::dpm

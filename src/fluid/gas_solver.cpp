#include "fluid/gas_solver.hpp"
// Eigen would spread every sparse product of these small systems over OpenMP threads; the solver
// parallelises its own loops instead (GasSolverSettings::threads).
#define EIGEN_DONT_PARALLELIZE

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <istream>
#include <ostream>
#include <span>
#include <string_view>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <omp.h>

#include "core/binary_io.hpp"
#include "core/error.hpp"
#include "fluid/grid_rows.hpp"
#include "fluid/momentum_predictor.hpp"
#include "fluid/pressure_correction.hpp"

namespace bedmix::fluid {
namespace {

using Clock = std::chrono::steady_clock;
using detail::Rows;
using detail::cell_rows;

constexpr std::string_view axis_letter(int a) { return a == 0 ? "x" : a == 1 ? "y" : "z"; }

std::string cell_text(const Index3& p) { return fmt::format("({}, {}, {})", p[0], p[1], p[2]); }

}  // namespace

void GasSolverSettings::validate() const {
  const auto bad = [](const std::string& what, const std::string& hint) {
    throw Error(what, "gas solver settings", hint);
  };
  if (!(density > 0.0) || !std::isfinite(density)) bad("gas density must be > 0", "check [gas] pressure and temperature");
  if (!(viscosity > 0.0) || !std::isfinite(viscosity)) bad("gas viscosity must be > 0", "check [gas] viscosity");
  if (!is_finite(gravity)) bad("gravity must be finite", "check [gravity]");
  if (max_outer_iterations < 1) bad("at least one outer iteration is needed", "set max_outer_iterations >= 1");
  if (!(outer_tolerance > 0.0)) bad("outer tolerance must be > 0", "use e.g. 1e-6");
  if (!(pressure_tolerance > 0.0 && pressure_tolerance < 1.0)) bad("pressure tolerance must be in (0, 1)", "use e.g. 1e-10");
  if (max_pressure_iterations < 1) bad("pressure solver needs at least one iteration", "use e.g. 1000");
  if (threads < 1 || threads > 1024) bad(fmt::format("gas solver threads = {} outside [1, 1024]", threads), "use 1 (the default) or the number of idle cores");
  if (!pressure_solver_available(pressure_solver))
    bad(fmt::format("pressure solver {} needs hypre, which this build of bedmix does not have",
                    name_of(pressure_solvers, pressure_solver)),
        "choose another numerics.pressure_solver (e.g. auto), or install libhypre-dev and libopenmpi-dev "
        "(bash scripts/setup.sh) and build again");
}

bool pressure_solver_available(PressureSolver solver) {
  return (solver != PressureSolver::pfmg && solver != PressureSolver::smg) || linear::StructMultigrid::available();
}

GasState make_gas_state(const Grid& grid, double pressure) {
  return {make_face_field(grid, 0.0), make_cell_field(grid, pressure)};
}

struct GasSolver::Workspace {
  Workspace(const Grid& grid, const Boundaries& bc, const GasSolverSettings& s)
      : pressure(grid, bc, s.pressure_solver, s.pressure_tolerance, s.max_pressure_iterations) {}
  Field eps_old, eps_new;    // ghost-filled porosities
  FaceField flux;            // eps_f u per face (m/s)
  FaceField eps_face_new, eps_face_old;  // face porosities (mean of the two cells)
  Field divergence;          // div u at cell centres
  FaceField u_star;          // momentum predictor
  FaceField old_velocity;    // u^n
  FaceField a_p;             // momentum diagonal per face (kg/s)
  FaceField diagonal_base, source_base;  // the parts of a_P and b fixed within a step
  FaceField d_matrix;        // eps_f A / a_P of the pressure matrix
  Field p_corr;              // pressure correction
  std::vector<std::array<int, 2>> unknown;  // per axis
  Eigen::VectorXd rhs, solution;  // of the pressure-correction system, in row numbering
  detail::PressureCorrection pressure;

  // The phases of GasSolver::step, in order.
  void begin_step(const Grid& g, const Boundaries& bc, const GasSolverSettings& s, GasState& state,
                  const PhaseCoupling& coupling, double dt, double time);
  std::array<detail::MomentumInputs, 3> momentum_inputs(const Grid& g, const Boundaries& bc, const GasSolverSettings& s,
                                                       const GasState& state);
  // Fluxes and divergence of the current iterate, then u* and a_P of every unknown face
  // (fluid/momentum_predictor.hpp); throws at a non-finite u*.
  void predict_momentum(const Grid& g, const Boundaries& bc, const GasSolverSettings& s, const GasState& state,
                        const PhaseCoupling& coupling, int outer, double t_new);
  // The continuity residual of u* as the right-hand side, and p' into `solution` (the matrix
  // assembled and factorised when `assemble`, at the first outer iteration of a step).
  linear::SolveReport solve_pressure_correction(const Grid& g, const Boundaries& bc, const GasSolverSettings& s,
                                                bool assemble, double dt);
  [[noreturn]] void throw_pressure_failure(const Grid& g, const GasSolverSettings& s, const linear::SolveReport& solved,
                                           double t_new) const;
  // p += p', u = u* - d (p'_P - p'_W); returns max |u - u_before| and the velocity scale.
  struct Correction {
    double change, scale;
  };
  Correction correct(const Grid& g, const Boundaries& bc, const GasSolverSettings& s, GasState& state,
                     double inflow_scale);
  // max |continuity residual of u| / (smallest face area * velocity scale)
  double mass_residual(const Grid& g, const FaceField& u, double dt, double velocity_scale);
};

GasSolver::GasSolver(const Grid& grid, const Boundaries& boundaries, const GasSolverSettings& settings)
    : grid_(grid), boundaries_(boundaries), settings_(settings) {
  settings_.validate();
  boundaries_.validate(grid_);
  work_ = std::make_unique<Workspace>(grid_, boundaries_, settings_);
  Workspace& w = *work_;
  settings_.pressure_solver = w.pressure.solver();
  w.eps_old = make_cell_field(grid_, 1.0);
  w.eps_new = make_cell_field(grid_, 1.0);
  w.flux = make_face_field(grid_);
  w.eps_face_new = make_face_field(grid_, 1.0);
  w.eps_face_old = make_face_field(grid_, 1.0);
  w.divergence = make_cell_field(grid_);
  w.u_star = make_face_field(grid_);
  w.a_p = make_face_field(grid_, 1.0);
  w.diagonal_base = make_face_field(grid_, 1.0);
  w.source_base = make_face_field(grid_);
  w.d_matrix = make_face_field(grid_);
  w.p_corr = make_cell_field(grid_);
  w.unknown.resize(3);
  for (int a = 0; a < 3; ++a) w.unknown[static_cast<std::size_t>(a)] = unknown_face_range(grid_, boundaries_, a);
  const auto n = static_cast<Eigen::Index>(grid_.cell_count());
  w.rhs.setZero(n);
  w.solution.setZero(n);
}

namespace {
constexpr char gas_checkpoint_magic[8] = {'B', 'M', 'G', 'A', 'S', '0', '0', '1'};
}  // namespace

void GasSolver::set_boundary_values(const Boundaries& boundaries) {
  for (std::size_t f = 0; f < boundaries.faces.size(); ++f)
    if (boundaries.faces[f].kind != boundaries_.faces[f].kind)
      throw Error("a face of the gas domain cannot change its kind during a run", "gas boundaries",
                  "change only the boundary values (velocity, pressure)");
  boundaries_ = boundaries;
}

void GasSolver::save_state(std::ostream& out) const {
  out.write(gas_checkpoint_magic, sizeof gas_checkpoint_magic);
  work_->pressure.save_state(out);
}

void GasSolver::load_state(std::istream& in) {
  char magic[8] = {};
  in.read(magic, sizeof magic);
  if (!in || std::string_view(magic, sizeof magic) != std::string_view(gas_checkpoint_magic, sizeof magic))
    throw Error("not a bedmix gas-solver checkpoint", "checkpoint", "give the folder of a run that wrote checkpoints");
  work_->pressure.load_state(in, grid_.cell_count());
}

GasSolver::~GasSolver() = default;
GasSolver::GasSolver(GasSolver&&) noexcept = default;
GasSolver& GasSolver::operator=(GasSolver&&) noexcept = default;

namespace {

void copy_porosity(const Grid& grid, const Boundaries& bc, const Field* source, Field& target, double fallback_value,
                   const Field* fallback, std::string_view which, double time) {
  for_each_cell(grid, [&](const Index3& p) {
    const double v = source ? (*source)(p) : (fallback ? (*fallback)(p) : fallback_value);
    if (!(v > 0.0 && v <= 1.0))
      throw Error(fmt::format("gas fraction {} = {} outside (0, 1]", which, v),
                  fmt::format("t = {:.9g} s, cell {}", time, cell_text(p)),
                  "the porosity mapping must give 0 < eps_f <= 1 (clip it at a minimum porosity)", ErrorKind::diverged);
    target(p) = v;
  });
  fill_scalar_ghosts(grid, bc, target.view());
}

}  // namespace

namespace {

// The residual of the discrete continuity equation (1) per interior cell of the rows
// [row_begin, row_end), m3/s, into residual[row_of(cell)]:
// V (eps_new - eps_old)/dt + sum over faces of eps_f u.n A, with eps_f the face porosities.
void continuity_rows(const Grid& g, const Field& eps_new, const Field& eps_old, const FaceField& eps_face,
                     const FaceField& u, double dt, int row_begin, int row_end, double sign, double* residual) {
  const Rows rows = cell_rows(g);
  const double volume = g.cell_volume();
  const double* en = eps_new.values().data();
  const double* eo = eps_old.values().data();
  const Layout& lc = eps_new.layout();
  for (int row = row_begin; row < row_end; ++row) {
    const Index3 c0 = rows.start(row);
    const std::ptrdiff_t pc = lc.index(c0);
    const std::ptrdiff_t out = c0[0] + static_cast<std::ptrdiff_t>(g.cells[0]) * (c0[1] + static_cast<std::ptrdiff_t>(g.cells[1]) * c0[2]);
    // the faces below (index 0) and above (index + stride) each cell of the row, per axis
    const auto at = [&](const Field& f) { return f.values().data() + f.layout().index(c0); };
    const double* __restrict ux = at(u[0]);
    const double* __restrict uy = at(u[1]);
    const double* __restrict uz = at(u[2]);
    const double* __restrict ex = at(eps_face[0]);
    const double* __restrict ey = at(eps_face[1]);
    const double* __restrict ez = at(eps_face[2]);
    const std::ptrdiff_t sy = u[1].layout().stride[1], sz = u[2].layout().stride[2];
    const double* __restrict new_eps = en + pc;
    const double* __restrict old_eps = eo + pc;
    double* __restrict res = residual + out;
    const double ax = g.face_area(0), ay = g.face_area(1), az = g.face_area(2);
    if (g.is_active(1)) {
      for (std::ptrdiff_t i = 0; i < rows.length; ++i) {
        double r = volume * (new_eps[i] - old_eps[i]) / dt;
        r += ax * (ex[i + 1] * ux[i + 1] - ex[i] * ux[i]);
        r += ay * (ey[i + sy] * uy[i + sy] - ey[i] * uy[i]);
        r += az * (ez[i + sz] * uz[i + sz] - ez[i] * uz[i]);
        res[i] = sign * r;
      }
    } else {
      for (std::ptrdiff_t i = 0; i < rows.length; ++i) {
        double r = volume * (new_eps[i] - old_eps[i]) / dt;
        r += ax * (ex[i + 1] * ux[i + 1] - ex[i] * ux[i]);
        r += az * (ez[i + sz] * uz[i + sz] - ez[i] * uz[i]);
        res[i] = sign * r;
      }
    }
  }
}

}  // namespace

Field GasSolver::continuity_residual(const GasState& state, const PhaseCoupling& coupling, double dt) const {
  Field eps_old = make_cell_field(grid_, 1.0);
  Field eps_new = make_cell_field(grid_, 1.0);
  copy_porosity(grid_, boundaries_, coupling.porosity_old, eps_old, 1.0, coupling.porosity_new, "old", 0.0);
  copy_porosity(grid_, boundaries_, coupling.porosity_new, eps_new, 1.0, coupling.porosity_old, "new", 0.0);
  Field residual = make_cell_field(grid_);
  const double volume = grid_.cell_volume();
  for_each_cell(grid_, [&](const Index3& c) {
    double r = volume * (eps_new(c) - eps_old(c)) / dt;
    for (int a = 0; a < 3; ++a) {
      if (!grid_.is_active(a)) continue;
      const Index3 e = unit_index(a);
      const auto face_eps = [&](const Index3& f) { return 0.5 * (eps_new(f - e) + eps_new(f)); };
      const Field& u = state.velocity[a];
      r += grid_.face_area(a) * (face_eps(c + e) * u(c + e) - face_eps(c) * u(c));
    }
    residual(c) = r;
  });
  return residual;
}

// The parts of a step that do not change within it: the porosities at t^n and t^(n+1) and their
// face values, u^n, and the fixed parts of the momentum diagonal and source.
void GasSolver::Workspace::begin_step(const Grid& g, const Boundaries& bc, const GasSolverSettings& s, GasState& state,
                                      const PhaseCoupling& coupling, double dt, double time) {
  Workspace& w = *this;
  const double rho = s.density;
  const double volume = g.cell_volume();
  const double t_new = time + dt;
  copy_porosity(g, bc, coupling.porosity_old, w.eps_old, 1.0, coupling.porosity_new, "at t^n", time);
  copy_porosity(g, bc, coupling.porosity_new, w.eps_new, 1.0, coupling.porosity_old, "at t^(n+1)", t_new);

  for (int a = 0; a < 3; ++a) {
    if (!g.is_active(a)) continue;
    const Index3 e = unit_index(a);
    const Layout& lay = w.flux[a].layout();
    Index3 lo = lay.lo, hi = lay.hi;
    lo[static_cast<std::size_t>(a)] += 1;
    hi[static_cast<std::size_t>(a)] -= 1;
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j)
        for (int i = lo[0]; i < hi[0]; ++i) {
          const Index3 f{i, j, k};
          w.eps_face_new[a](f) = 0.5 * (eps_new(f - e) + eps_new(f));
          w.eps_face_old[a](f) = 0.5 * (eps_old(f - e) + eps_old(f));
        }
  }

  FaceField& u = state.velocity;
  if (w.old_velocity[0].values().empty()) w.old_velocity = u;
  for (int a = 0; a < 3; ++a) w.old_velocity[a].values() = u[a].values();  // u^n (no reallocation)
  // The parts of the momentum diagonal and source that do not change within a step:
  // a_P = (rho eps^(n+1)/dt + beta) V + ..., b = (rho eps^n u^n/dt + eps^(n+1) rho g + beta v) V + ...
  for (int a = 0; a < 3; ++a) {
    if (!g.is_active(a)) continue;
    const auto sa = static_cast<std::size_t>(a);
    const double* drag = coupling.drag ? (*coupling.drag)[a].values().data() : nullptr;
    const double* drag_v =
        coupling.drag_times_solids_velocity ? (*coupling.drag_times_solids_velocity)[a].values().data() : nullptr;
    const double* eps_face_n = w.eps_face_new[a].values().data();
    const double* eps_face_o = w.eps_face_old[a].values().data();
    const double* u_old = old_velocity[a].values().data();
    double* diagonal_base_a = w.diagonal_base[a].values().data();
    double* source_base_a = w.source_base[a].values().data();
    const double inv_dt = 1.0 / dt;
    const double gravity_a = s.gravity[sa];
    const Layout& la = u[a].layout();
    const auto [first, last] = w.unknown[sa];
    for_each_face(g, a, first, last, [&](const Index3& f) {
      const std::ptrdiff_t p = la.index(f);
      const double beta = drag ? drag[p] : 0.0;
      diagonal_base_a[p] = (rho * eps_face_n[p] * inv_dt + beta) * volume;
      double b = (rho * eps_face_o[p] * u_old[p] * inv_dt + eps_face_n[p] * rho * gravity_a) * volume;
      if (drag_v) b += drag_v[p] * volume;
      source_base_a[p] = b;
    });
  }
  fill_velocity_ghosts(g, bc, eps_new.view(), u);
  fill_pressure_ghosts(g, bc, state.pressure.view());

}

// The momentum predictor's inputs per velocity component (fluid/momentum_predictor.hpp): the
// current iterate, the fluxes and divergence the predictor reads, and where it writes u* and a_P.
std::array<detail::MomentumInputs, 3> GasSolver::Workspace::momentum_inputs(const Grid& g, const Boundaries& bc,
                                                                          const GasSolverSettings& s,
                                                                          const GasState& state) {
  const FaceField& u = state.velocity;
  detail::MomentumInputs mi;
  mi.dimension = g.dimension;
  mi.cells = g.cells;
  mi.scheme = s.convection;
  mi.convection = s.include_convection;
  mi.cell_layout = eps_new.layout();
  mi.porosity = eps_new.values().data();
  mi.divergence = divergence.values().data();
  mi.pressure = state.pressure.values().data();
  mi.density = s.density;
  mi.viscosity = s.viscosity;
  for (int a = 0; a < 3; ++a) {
    const auto sa = static_cast<std::size_t>(a);
    mi.periodic[sa] = bc.periodic(a);
    mi.face_layout[sa] = u[a].layout();
    mi.velocity[sa] = u[a].values().data();
    mi.flux[sa] = flux[a].values().data();
    mi.spacing[sa] = g.h(a);
    mi.area[sa] = g.face_area(a);
  }
  std::array<detail::MomentumInputs, 3> component{mi, mi, mi};
  for (int a = 0; a < 3; ++a) {
    if (!g.is_active(a)) continue;
    const auto sa = static_cast<std::size_t>(a);
    detail::MomentumInputs& m = component[sa];
    m.axis = a;
    m.faces = unknown[sa];
    m.face_porosity = eps_face_new[a].values().data();
    m.diagonal_base = diagonal_base[a].values().data();
    m.source_base = source_base[a].values().data();
    m.predicted = u_star[a].values().data();
    m.diagonal = a_p[a].values().data();
  }
  return component;
}

void GasSolver::Workspace::predict_momentum(const Grid& g, const Boundaries& bc, const GasSolverSettings& s,
                                            const GasState& state, const PhaseCoupling& coupling, int outer,
                                            double t_new) {
  Workspace& w = *this;
  const FaceField& u = state.velocity;
  // Volume fluxes eps_f u and the divergence (for the -2/3 mu div u I part of the stress) of the
  // current iterate, then the momentum predictor of every unknown face (Jacobi update from the
  // latest iterate, fluid/momentum_predictor.hpp). Rows split over the threads; every element
  // is computed by the same arithmetic whatever the thread count.
  const std::array<detail::MomentumInputs, 3> component = momentum_inputs(g, bc, s, state);
  std::array<Rows, 3> flux_rows{Rows({0, 0, 0}, {-1, -1, -1}), Rows({0, 0, 0}, {-1, -1, -1}), Rows({0, 0, 0}, {-1, -1, -1})};
  std::array<int, 3> predictor_rows{};
  for (int a = 0; a < 3; ++a) {
    if (!g.is_active(a)) continue;
    const auto sa = static_cast<std::size_t>(a);
    predictor_rows[sa] = detail::momentum_rows(component[sa]);
    const Layout& lay = w.flux[a].layout();
    Index3 lo = lay.lo, hi{lay.hi[0] - 1, lay.hi[1] - 1, lay.hi[2] - 1};
    lo[sa] += 1;
    hi[sa] -= 1;
    flux_rows[sa] = Rows(lo, hi);
  }
  const Layout& cells_layout = w.divergence.layout();
  Index3 div_lo = cells_layout.lo, div_hi{cells_layout.hi[0] - 1, cells_layout.hi[1] - 1, cells_layout.hi[2] - 1};
  for (int a = 0; a < 3; ++a)
    if (g.is_active(a)) {
      div_lo[static_cast<std::size_t>(a)] += 1;
      div_hi[static_cast<std::size_t>(a)] -= 1;
    }
  const Rows div_rows(div_lo, div_hi);
  std::array<int, 3> predictor_ok{1, 1, 1};
#pragma omp parallel num_threads(s.threads) if (s.threads > 1)
  {
    for (int a = 0; a < 3; ++a) {
      if (!g.is_active(a)) continue;
      const auto sa = static_cast<std::size_t>(a);
      const Rows& rows = flux_rows[sa];
      const Layout& lay = w.flux[a].layout();
      const double* eps_face = w.eps_face_new[a].values().data();
      const double* ua = u[a].values().data();
      double* flux_a = w.flux[a].values().data();
#pragma omp for schedule(static) nowait
      for (int row = 0; row < rows.count; ++row) {
        const std::ptrdiff_t p = lay.index(rows.start(row));
#pragma omp simd
        for (int i = 0; i < rows.length; ++i) flux_a[p + i] = eps_face[p + i] * ua[p + i];
      }
#pragma omp single nowait
      std::copy(u[a].values().begin(), u[a].values().end(), w.u_star[a].values().begin());
    }
    {
      const bool y_active = g.is_active(1);
      const double hx = g.h(0), hy = g.h(1), hz = g.h(2);
      double* divergence_data = w.divergence.values().data();
#pragma omp for schedule(static)
      for (int row = 0; row < div_rows.count; ++row) {
        const Index3 c0 = div_rows.start(row);
        const std::ptrdiff_t pc = cells_layout.index(c0);
        const double* ux = u[0].values().data() + u[0].layout().index(c0);
        const double* uy = u[1].values().data() + u[1].layout().index(c0);
        const double* uz = u[2].values().data() + u[2].layout().index(c0);
        const std::ptrdiff_t sy = u[1].layout().stride[1], sz = u[2].layout().stride[2];
#pragma omp simd
        for (int i = 0; i < div_rows.length; ++i) {
          double d = 0.0;
          d += (ux[i + 1] - ux[i]) / hx;
          if (y_active) d += (uy[i + sy] - uy[i]) / hy;
          d += (uz[i + sz] - uz[i]) / hz;
          divergence_data[pc + i] = d;
        }
      }  // implicit barrier: fluxes, divergence and the copies u* = u are complete
    }
    for (int a = 0; a < 3; ++a) {
      if (!g.is_active(a)) continue;
      const auto sa = static_cast<std::size_t>(a);
      const int n_rows = predictor_rows[sa];
      const int team = omp_get_num_threads(), me = omp_get_thread_num();
      // static blocks of rows, as schedule(static) would give
      const int begin = static_cast<int>(static_cast<long>(n_rows) * me / team);
      const int end = static_cast<int>(static_cast<long>(n_rows) * (me + 1) / team);
      if (!detail::predict_momentum(component[sa], begin, end)) {
#pragma omp atomic write
        predictor_ok[sa] = 0;
      }
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (predictor_ok[static_cast<std::size_t>(a)] != 0) continue;
    const auto [first, last] = w.unknown[static_cast<std::size_t>(a)];
    for_each_face(g, a, first, last, [&](const Index3& f) {
      if (std::isfinite(w.u_star[a](f))) return;
      throw Error(fmt::format("gas velocity u_{} is not finite in the momentum predictor", axis_letter(a)),
                  fmt::format("t = {:.9g} s, outer iteration {}, face {} normal to {} (beta = {:.3g})", t_new,
                              outer + 1, cell_text(f), axis_letter(a), coupling.drag ? (*coupling.drag)[a](f) : 0.0),
                  "reduce the time step; check the drag and porosity fields", ErrorKind::diverged);
    });
  }

}

linear::SolveReport GasSolver::Workspace::solve_pressure_correction(const Grid& g, const Boundaries& bc,
                                                                   const GasSolverSettings& s, bool assemble,
                                                                   double dt) {
  Workspace& w = *this;
  // The matrix, once per step: sum_f eps_f A d_f (p'_P - p'_nb), d = eps_f A / a_P.
  if (assemble) w.pressure.assemble(g, bc, w.unknown, eps_new, w.eps_face_new, w.a_p, w.d_matrix);

  // Continuity residual of the predictor: the right-hand side -R.
  fill_velocity_ghosts(g, bc, eps_new.view(), w.u_star);  // boundary values and the periodic duplicate
  {
    const Rows rows = cell_rows(g);
    double* rhs_data = w.rhs.data();
#pragma omp parallel num_threads(s.threads) if (s.threads > 1)
    {
      const int team = omp_get_num_threads(), me = omp_get_thread_num();
      const int begin = static_cast<int>(static_cast<long>(rows.count) * me / team);
      const int end = static_cast<int>(static_cast<long>(rows.count) * (me + 1) / team);
      continuity_rows(g, eps_new, eps_old, w.eps_face_new, w.u_star, dt, begin, end, -1.0, rhs_data);  // -R
    }
  }

  return w.pressure.solve(w.rhs, w.solution);
}

void GasSolver::Workspace::throw_pressure_failure(const Grid& g, const GasSolverSettings& s,
                                                  const linear::SolveReport& solved, double t_new) const {
  const Workspace& w = *this;
  const int iterations = solved.iterations;
  const double error = solved.relative_residual;
  Eigen::Index worst = 0;
  w.rhs.cwiseAbs().maxCoeff(&worst);
  const Index3 cell{static_cast<int>(worst % g.cells[0]), static_cast<int>((worst / g.cells[0]) % g.cells[1]),
                    static_cast<int>(worst / (static_cast<Eigen::Index>(g.cells[0]) * g.cells[1]))};
  throw Error(fmt::format("pressure correction did not converge ({} iterations, relative residual {:.3g} > {:.3g})",
                          iterations, error, s.pressure_tolerance),
              fmt::format("t = {:.9g} s, largest continuity error in cell {}", t_new, cell_text(cell)),
              "reduce the time step or check the porosity and drag fields for extreme values",
              ErrorKind::diverged);
}

GasSolver::Workspace::Correction GasSolver::Workspace::correct(const Grid& g, const Boundaries& bc,
                                                               const GasSolverSettings& s, GasState& state,
                                                               double inflow_scale) {
  Workspace& w = *this;
  FaceField& u = state.velocity;
  // Correct pressure and velocity (rows split over the threads; the maxima do not depend on
  // the thread count).
  double change = 0.0;
  double scale = inflow_scale;
  {
    const Rows rows = cell_rows(g);
    const Layout& lc = w.p_corr.layout();
    const double* solution_data = w.solution.data();
    double* p_corr_data = w.p_corr.values().data();
    double* pressure_data = state.pressure.values().data();
    std::array<Rows, 3> face_rows{Rows({0, 0, 0}, {-1, -1, -1}), Rows({0, 0, 0}, {-1, -1, -1}), Rows({0, 0, 0}, {-1, -1, -1})};
    for (int a = 0; a < 3; ++a) {
      if (!g.is_active(a)) continue;
      const auto sa = static_cast<std::size_t>(a);
      Index3 lo{0, 0, 0}, hi{g.cells[0] - 1, g.cells[1] - 1, g.cells[2] - 1};
      lo[sa] = w.unknown[sa][0];
      hi[sa] = w.unknown[sa][1];
      face_rows[sa] = Rows(lo, hi);
    }
#pragma omp parallel num_threads(s.threads) if (s.threads > 1) reduction(max : change, scale)
    {
#pragma omp for schedule(static)
      for (int row = 0; row < rows.count; ++row) {
        const Index3 c0 = rows.start(row);
        const std::ptrdiff_t pc = lc.index(c0);
        const std::ptrdiff_t r0 = static_cast<std::ptrdiff_t>(g.cells[0]) * row;  // row_of(c0)
#pragma omp simd
        for (int i = 0; i < rows.length; ++i) {
          p_corr_data[pc + i] = solution_data[r0 + i];
          pressure_data[pc + i] += solution_data[r0 + i];
        }
      }
#pragma omp single
      {
        fill_pressure_ghosts(g, bc, w.p_corr.view(), true);
        fill_pressure_ghosts(g, bc, state.pressure.view());
      }
      for (int a = 0; a < 3; ++a) {
        if (!g.is_active(a)) continue;
        const auto sa = static_cast<std::size_t>(a);
        const Rows& fr = face_rows[sa];
        const Layout& la = u[a].layout();
        double* ua = u[a].values().data();
        const double* star = w.u_star[a].values().data();
        const double* d = w.d_matrix[a].values().data();
        const std::ptrdiff_t cs = lc.stride[sa];
#pragma omp for schedule(static) nowait
        for (int row = 0; row < fr.count; ++row) {
          const Index3 f0 = fr.start(row);
          const std::ptrdiff_t p = la.index(f0);
          const std::ptrdiff_t c = lc.index(f0);
#pragma omp simd reduction(max : change, scale)
          for (int i = 0; i < fr.length; ++i) {
            const double corrected = star[p + i] - d[p + i] * (p_corr_data[c + i] - p_corr_data[c + i - cs]);
            change = std::max(change, std::abs(corrected - ua[p + i]));
            scale = std::max(scale, std::abs(corrected));
            ua[p + i] = corrected;
          }
        }
      }
    }
  }
  fill_velocity_ghosts(g, bc, eps_new.view(), u);
  return {change, scale};
}

double GasSolver::Workspace::mass_residual(const Grid& g, const FaceField& u, double dt, double velocity_scale) {
  Workspace& w = *this;
  // Mass residual of the corrected field.
  continuity_rows(g, eps_new, eps_old, w.eps_face_new, u, dt, 0, cell_rows(g).count, 1.0, w.rhs.data());
  const double mass = w.rhs.size() > 0 ? w.rhs.cwiseAbs().maxCoeff() : 0.0;
  double min_area = 1e300;
  for (int a = 0; a < 3; ++a)
    if (g.is_active(a)) min_area = std::min(min_area, g.face_area(a));
  return velocity_scale > 0.0 ? mass / (min_area * velocity_scale) : mass;
}

namespace {

// Non-finite values anywhere stop the run with the place and the quantity.
void check_finite(const Grid& g, const GasState& state, double t_new) {
  const FaceField& u = state.velocity;
  for (int a = 0; a < 3; ++a) {
    if (!g.is_active(a)) continue;
    for_each_face(g, a, 0, g.count(a), [&](const Index3& f) {
      if (!std::isfinite(u[a](f)))
        throw Error(fmt::format("gas velocity u_{} is not finite", axis_letter(a)),
                    fmt::format("t = {:.9g} s, face {} normal to {}", t_new, cell_text(f), axis_letter(a)),
                    "reduce the time step; check the drag and porosity fields", ErrorKind::diverged);
    });
  }
  for_each_cell(g, [&](const Index3& c) {
    if (!std::isfinite(state.pressure(c)))
      throw Error("gas pressure is not finite", fmt::format("t = {:.9g} s, cell {}", t_new, cell_text(c)),
                  "reduce the time step; check the drag and porosity fields", ErrorKind::diverged);
  });
}

}  // namespace

StepReport GasSolver::step(GasState& state, const PhaseCoupling& coupling, double dt, double time) {
  const auto start = Clock::now();
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw Error(fmt::format("time step {} is not positive", dt), fmt::format("t = {:.9g} s", time), "use dt > 0");
  Workspace& w = *work_;
  const Grid& g = grid_;
  const Boundaries& bc = boundaries_;
  const GasSolverSettings& s = settings_;
  const double t_new = time + dt;
  w.begin_step(g, bc, s, state, coupling, dt, time);

  // Velocity scale for the convergence test and the mass residual.
  double inflow_scale = 0.0;
  for (const auto& face : bc.faces) inflow_scale = std::max(inflow_scale, norm(face.velocity));

  StepReport report;
  report.time = t_new;
  double last_change = 0.0;

  for (int outer = 0; outer < s.max_outer_iterations; ++outer) {
    // 1. momentum predictor u* with the pressure of the last iterate
    w.predict_momentum(g, bc, s, state, coupling, outer, t_new);
    // 2. pressure correction p' from the continuity residual of u*
    const auto solve_start = Clock::now();
    const linear::SolveReport solved = w.solve_pressure_correction(g, bc, s, outer == 0, dt);
    report.linear_solver_seconds += std::chrono::duration<double>(Clock::now() - solve_start).count();
    report.pressure_iterations += solved.iterations;
    report.pressure_error = std::max(report.pressure_error, solved.relative_residual);
    if (!solved.success || !std::isfinite(solved.relative_residual)) w.throw_pressure_failure(g, s, solved, t_new);
    // 3. p += p', u = u* - d grad p'
    const Workspace::Correction corrected = w.correct(g, bc, s, state, inflow_scale);
    report.outer_iterations = outer + 1;
    report.velocity_scale = corrected.scale;
    last_change = corrected.scale > 0.0 ? corrected.change / corrected.scale : 0.0;
    report.velocity_change = last_change;
    if (s.max_outer_iterations == 1) {
      report.converged = true;
      break;
    }
    if (outer > 0 && last_change <= s.outer_tolerance) {
      report.converged = true;
      break;
    }
  }

  check_finite(g, state, t_new);
  if (!report.converged && s.fail_if_not_converged)
    throw Error(fmt::format("gas outer iterations did not converge in {} (velocity change {:.3g} > tolerance {:.3g})",
                            report.outer_iterations, last_change, s.outer_tolerance),
                fmt::format("t = {:.9g} s, gas momentum", t_new),
                "reduce the time step or raise max_outer_iterations", ErrorKind::diverged);
  report.mass_residual = w.mass_residual(g, state.velocity, dt, report.velocity_scale);
  report.step_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace bedmix::fluid

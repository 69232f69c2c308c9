#include "fluid/gas_solver.hpp"
// Eigen would spread every sparse product of these small systems over OpenMP threads; the solver
// parallelises its own loops instead (GasSolverSettings::threads).
#define EIGEN_DONT_PARALLELIZE

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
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
#include "fluid/banded_cholesky.hpp"
#include "fluid/momentum_predictor.hpp"

namespace bedmix::fluid {
namespace {

using Clock = std::chrono::steady_clock;
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;
using ColumnMatrix = Eigen::SparseMatrix<double>;

constexpr std::string_view axis_letter(int a) { return a == 0 ? "x" : a == 1 ? "y" : "z"; }

std::string cell_text(const Index3& p) { return fmt::format("({}, {}, {})", p[0], p[1], p[2]); }

using Factor = Eigen::SimplicialLDLT<ColumnMatrix, Eigen::Lower, Eigen::AMDOrdering<int>>;

// A preconditioner for Eigen's ConjugateGradient that applies a Cholesky factor computed for an
// earlier (nearby) matrix: the pressure matrix changes little from one step to the next.
class LaggedFactor {
 public:
  LaggedFactor() = default;
  template <class M>
  explicit LaggedFactor(const M&) {}
  template <class M>
  LaggedFactor& analyzePattern(const M&) { return *this; }
  template <class M>
  LaggedFactor& factorize(const M&) { return *this; }
  template <class M>
  LaggedFactor& compute(const M&) { return *this; }
  template <class R>
  Eigen::VectorXd solve(const Eigen::MatrixBase<R>& r) const {
    if (ldlt_) return ldlt_->solve(r);
    Eigen::VectorXd x = r;
    const std::span<double> v{x.data(), static_cast<std::size_t>(x.size())};
    if (band_->has_single_precision_copy())
      band_->solve_single(v, v);
    else
      band_->solve(v, v);
    return x;
  }
  Eigen::ComputationInfo info() const { return Eigen::Success; }
  void use(const Factor* factor) { ldlt_ = factor; band_ = nullptr; }
  void use(const BandedCholesky* factor) { band_ = factor; ldlt_ = nullptr; }

 private:
  const Factor* ldlt_ = nullptr;
  const BandedCholesky* band_ = nullptr;
};

bool is_banded(PressureSolver s) { return s == PressureSolver::banded || s == PressureSolver::lagged_banded; }
bool is_lagged(PressureSolver s) { return s == PressureSolver::lagged_ldlt || s == PressureSolver::lagged_banded; }

// The band factor of the lower triangle of a (band-numbered) sparse matrix.
void factorize_band(const ColumnMatrix& m, BandedCholesky& band) {
  band.clear();
  for (Eigen::Index j = 0; j < m.outerSize(); ++j)
    for (ColumnMatrix::InnerIterator it(m, j); it; ++it)
      if (it.row() >= j) band.add_lower(static_cast<std::size_t>(it.row()), static_cast<std::size_t>(j), it.value());
  band.factorize();
}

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
}

GasState make_gas_state(const Grid& grid, double pressure) {
  return {make_face_field(grid, 0.0), make_cell_field(grid, pressure)};
}

struct GasSolver::Workspace {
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
  std::vector<Eigen::Triplet<double>> triplets;
  ColumnMatrix matrix;
  Eigen::VectorXd rhs, solution;
  // Natural ordering: on a structured grid it makes a better incomplete factor than AMD.
  Eigen::ConjugateGradient<ColumnMatrix, Eigen::Lower | Eigen::Upper,
                           Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::NaturalOrdering<int>>>
      cg;
  Factor ldlt;
  bool ldlt_analysed = false;
  Eigen::ConjugateGradient<ColumnMatrix, Eigen::Lower | Eigen::Upper, LaggedFactor> lagged_cg;
  bool factor_is_current = false;  // the factor is of this step's matrix
  bool have_factor = false;
  bool refactor_next = false;
  ColumnMatrix factored;  // the matrix the lagged factor is of (for checkpoints)
  Eigen::BiCGSTAB<ColumnMatrix, Eigen::IncompleteLUT<double>> bicgstab;
  // banded: the matrix assembled straight into band storage (cells renumbered, band_position per
  // row) and, for the residual check, its diagonal and off-diagonal entries in row numbering.
  BandedCholesky band;
  std::vector<std::size_t> band_position;
  bool band_identity = false;  // band_position[r] == r for every r
  Eigen::VectorXd band_rhs, diagonal;
  struct Coupling {
    Eigen::Index r, q;
    double c;
  };
  std::vector<Coupling> off_diagonal;
  std::vector<std::size_t> matrix_slots;  // lagged_banded: where each list entry goes in matrix
  bool pinned = false;  // no outlet: the pressure level is fixed in cell 0

  void fill_band_numbered_matrix();
};

// lagged_banded: the CG matrix, in the band numbering of its preconditioner, from the lists of
// diagonal and coupling entries. The pattern is the same every step: the first step sets it up
// from triplets and records where each list entry goes; later steps write the values in place
// (the same sums in the same order as the triplets would give).
void GasSolver::Workspace::fill_band_numbered_matrix() {
  Workspace& w = *this;
  const auto n = w.diagonal.size();
  const auto position = [&](Eigen::Index r) { return static_cast<Eigen::Index>(w.band_position[static_cast<std::size_t>(r)]); };
  const std::size_t slots = static_cast<std::size_t>(n) + 2 * w.off_diagonal.size();
  if (w.matrix_slots.size() != slots) {
    w.triplets.clear();
    for (Eigen::Index r = 0; r < n; ++r) w.triplets.emplace_back(position(r), position(r), 0.0);
    for (const auto& e : w.off_diagonal) {
      w.triplets.emplace_back(position(e.r), position(e.q), 0.0);
      w.triplets.emplace_back(position(e.q), position(e.r), 0.0);
    }
    w.matrix.setFromTriplets(w.triplets.begin(), w.triplets.end());
    w.matrix.makeCompressed();
    const double* values = w.matrix.valuePtr();
    const auto slot = [&](Eigen::Index i, Eigen::Index j) { return static_cast<std::size_t>(&w.matrix.coeffRef(i, j) - values); };
    w.matrix_slots.clear();
    for (Eigen::Index r = 0; r < n; ++r) w.matrix_slots.push_back(slot(position(r), position(r)));
    for (const auto& e : w.off_diagonal) {
      w.matrix_slots.push_back(slot(position(e.r), position(e.q)));
      w.matrix_slots.push_back(slot(position(e.q), position(e.r)));
    }
  }
  double* values = w.matrix.valuePtr();
  std::fill(values, values + w.matrix.nonZeros(), 0.0);
  const std::size_t* to = w.matrix_slots.data();
  for (Eigen::Index r = 0; r < n; ++r) values[*to++] += w.diagonal[r];
  for (const auto& e : w.off_diagonal) {
    values[*to++] -= e.c;
    values[*to++] -= e.c;
  }
}

namespace {

// The band numbering of the cells: the slowest axis is the longest active non-periodic one, the
// others (periodic or not) run faster, so every neighbour, periodic ones included, is within
// bandwidth = the product of the other axes' counts. Empty if every active axis is periodic.
std::vector<std::size_t> band_numbering(const Grid& grid, const Boundaries& bc, std::size_t& bandwidth) {
  int slow = -1;
  for (int a = 0; a < 3; ++a)
    if (grid.is_active(a) && !bc.periodic(a) && (slow < 0 || grid.count(a) > grid.count(slow))) slow = a;
  if (slow < 0) return {};
  std::array<int, 3> order{};
  int n_fast = 0;
  for (int a = 0; a < 3; ++a)
    if (a != slow) order[static_cast<std::size_t>(n_fast++)] = a;
  order[2] = slow;
  const auto count = [&](int a) { return static_cast<std::size_t>(grid.count(a)); };
  bandwidth = count(order[0]) * count(order[1]);
  std::vector<std::size_t> position(grid.cell_count());
  for_each_cell(grid, [&](const Index3& c) {
    const auto at = [&](int k) { return static_cast<std::size_t>(c[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])]); };
    const std::size_t row = static_cast<std::size_t>(c[0]) + count(0) * (static_cast<std::size_t>(c[1]) + count(1) * static_cast<std::size_t>(c[2]));
    position[row] = at(0) + count(order[0]) * (at(1) + count(order[1]) * at(2));
  });
  return position;
}

}  // namespace

GasSolver::GasSolver(const Grid& grid, const Boundaries& boundaries, const GasSolverSettings& settings)
    : grid_(grid), boundaries_(boundaries), settings_(settings), work_(std::make_unique<Workspace>()) {
  settings_.validate();
  boundaries_.validate(grid_);
  if (settings_.pressure_solver == PressureSolver::automatic) {
    // Measured (bench/results/fluid.md): the band factor, fresh every step, wins on 20 x 120 and on
    // 10 x 10 x 60 (bandwidth 100). Its cost grows as cells x bandwidth^2, so wider bands use the
    // sparse factor (2D) or CG on an earlier sparse factor (3D), and large grids (where any direct
    // factor's fill is too large) incomplete-Cholesky CG.
    std::size_t bandwidth = 0;
    const bool band_possible = !band_numbering(grid_, boundaries_, bandwidth).empty();
    settings_.pressure_solver = grid_.cell_count() > 20000               ? PressureSolver::conjugate_gradient_ichol
                                : band_possible && bandwidth <= 128      ? PressureSolver::banded
                                : grid_.dimension == 2                   ? PressureSolver::sparse_ldlt
                                                                         : PressureSolver::lagged_ldlt;
  }
  Workspace& w = *work_;
  if (is_banded(settings_.pressure_solver)) {
    std::size_t bandwidth = 0;
    w.band_position = band_numbering(grid_, boundaries_, bandwidth);
    if (w.band_position.empty())  // periodic along every axis
      settings_.pressure_solver = settings_.pressure_solver == PressureSolver::banded ? PressureSolver::sparse_ldlt
                                                                                     : PressureSolver::lagged_ldlt;
    else
      w.band = BandedCholesky(grid_.cell_count(), bandwidth);
    // As CG's preconditioner the factor's single-precision copy: CG iterations unchanged, half the
    // memory traffic of each preconditioner solve (bench/results/fluid.md)
    if (settings_.pressure_solver == PressureSolver::lagged_banded) w.band.keep_single_precision_copy(true);
    w.band_identity = !w.band_position.empty();
    for (std::size_t r = 0; r < w.band_position.size(); ++r) w.band_identity = w.band_identity && w.band_position[r] == r;
  }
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
  w.matrix.resize(n, n);
  w.rhs.setZero(n);
  w.solution.setZero(n);
  w.band_rhs.setZero(n);
  w.pinned = !boundaries_.has_outlet(grid_);
  w.cg.setTolerance(settings_.pressure_tolerance);
  w.cg.setMaxIterations(settings_.max_pressure_iterations);
  w.bicgstab.setTolerance(settings_.pressure_tolerance);
  w.bicgstab.setMaxIterations(settings_.max_pressure_iterations);
  w.lagged_cg.setTolerance(settings_.pressure_tolerance);
  w.lagged_cg.setMaxIterations(20);
}

namespace {
constexpr char gas_checkpoint_magic[8] = {'B', 'M', 'G', 'A', 'S', '0', '0', '1'};

const std::string checkpoint_where = "checkpoint (gas solver)";
using binary::put;
template <class T>
void get(std::istream& in, T& value) {
  binary::get(in, value, checkpoint_where);
}
}  // namespace

void GasSolver::set_boundary_values(const Boundaries& boundaries) {
  for (std::size_t f = 0; f < boundaries.faces.size(); ++f)
    if (boundaries.faces[f].kind != boundaries_.faces[f].kind)
      throw Error("a face of the gas domain cannot change its kind during a run", "gas boundaries",
                  "change only the boundary values (velocity, pressure)");
  boundaries_ = boundaries;
}

void GasSolver::save_state(std::ostream& out) const {
  const Workspace& w = *work_;
  out.write(gas_checkpoint_magic, sizeof gas_checkpoint_magic);
  const bool lagged = is_lagged(settings_.pressure_solver) && w.have_factor;
  // 0: no lagged factor, 1: lagged_ldlt's, 2: lagged_banded's (its matrix in band numbering)
  const int kind = !lagged ? 0 : settings_.pressure_solver == PressureSolver::lagged_ldlt ? 1 : 2;
  put(out, static_cast<std::uint8_t>(kind));
  put(out, static_cast<std::uint8_t>(w.refactor_next));
  if (!lagged) return;
  std::vector<Eigen::Index> rows, cols;
  std::vector<double> values;
  for (Eigen::Index k = 0; k < w.factored.outerSize(); ++k)
    for (ColumnMatrix::InnerIterator it(w.factored, k); it; ++it) {
      rows.push_back(it.row());
      cols.push_back(it.col());
      values.push_back(it.value());
    }
  put(out, static_cast<std::uint64_t>(values.size()));
  out.write(reinterpret_cast<const char*>(rows.data()), static_cast<std::streamsize>(rows.size() * sizeof(Eigen::Index)));
  out.write(reinterpret_cast<const char*>(cols.data()), static_cast<std::streamsize>(cols.size() * sizeof(Eigen::Index)));
  out.write(reinterpret_cast<const char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(double)));
}

void GasSolver::load_state(std::istream& in) {
  Workspace& w = *work_;
  char magic[8] = {};
  in.read(magic, sizeof magic);
  if (!in || std::string_view(magic, sizeof magic) != std::string_view(gas_checkpoint_magic, sizeof magic))
    throw Error("not a bedmix gas-solver checkpoint", "checkpoint", "give the folder of a run that wrote checkpoints");
  std::uint8_t lagged = 0, refactor = 0;
  get(in, lagged);
  get(in, refactor);
  w.refactor_next = refactor != 0;
  w.have_factor = false;
  w.factor_is_current = false;
  if (lagged == 0) return;
  const int own_kind = settings_.pressure_solver == PressureSolver::lagged_ldlt     ? 1
                       : settings_.pressure_solver == PressureSolver::lagged_banded ? 2
                                                                                     : 0;
  std::uint64_t size = 0;
  get(in, size);
  const auto n = static_cast<Eigen::Index>(grid_.cell_count());
  if (size > static_cast<std::uint64_t>(n) * 16u)
    throw Error("the checkpoint's pressure matrix does not fit this grid", "checkpoint", "resume with the case it was written by");
  std::vector<Eigen::Index> rows(size), cols(size);
  std::vector<double> values(size);
  in.read(reinterpret_cast<char*>(rows.data()), static_cast<std::streamsize>(size * sizeof(Eigen::Index)));
  in.read(reinterpret_cast<char*>(cols.data()), static_cast<std::streamsize>(size * sizeof(Eigen::Index)));
  in.read(reinterpret_cast<char*>(values.data()), static_cast<std::streamsize>(size * sizeof(double)));
  if (!in) binary::damaged(checkpoint_where, "it ends inside the pressure factor");
  // A factor of another solver (e.g. a checkpoint of lagged_ldlt, the 3D default before banded):
  // this solver factorises afresh; the run continues within the solver tolerance, not bit for bit.
  if (lagged != own_kind) return;
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(size);
  for (std::size_t k = 0; k < size; ++k) {
    if (rows[k] < 0 || rows[k] >= n || cols[k] < 0 || cols[k] >= n)
      throw Error("the checkpoint's pressure matrix does not fit this grid", "checkpoint", "resume with the case it was written by");
    triplets.emplace_back(rows[k], cols[k], values[k]);
  }
  w.factored.resize(n, n);
  w.factored.setFromTriplets(triplets.begin(), triplets.end());
  // The same pattern and values give the same factor: the run continues bit for bit.
  if (own_kind == 2) {
    factorize_band(w.factored, w.band);
    w.have_factor = w.band.factorized();
    return;
  }
  w.ldlt.analyzePattern(w.factored);
  w.ldlt_analysed = true;
  w.ldlt.factorize(w.factored);
  w.have_factor = w.ldlt.info() == Eigen::Success;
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

Eigen::Index row_of(const Grid& grid, const Index3& c) {
  return c[0] + static_cast<Eigen::Index>(grid.cells[0]) * (c[1] + static_cast<Eigen::Index>(grid.cells[1]) * c[2]);
}

// The interior cell across a periodic axis, or the cell itself.
Index3 wrap(const Grid& grid, const Boundaries& bc, Index3 c) {
  for (int a = 0; a < 3; ++a) {
    const auto s = static_cast<std::size_t>(a);
    if (!bc.periodic(a)) continue;
    const int n = grid.cells[s];
    if (c[s] < 0) c[s] += n;
    if (c[s] >= n) c[s] -= n;
  }
  return c;
}

}  // namespace

namespace {

// The rows (x fastest, contiguous in every field) of the index box [first, last] (inclusive),
// numbered 0 .. count - 1 with y faster than z: the unit of work of the solver's loops.
struct Rows {
  Index3 first{0, 0, 0};
  int length = 0, per_plane = 0, count = 0;
  Rows(const Index3& lo, const Index3& hi)
      : first(lo),
        length(std::max(0, hi[0] - lo[0] + 1)),
        per_plane(std::max(0, hi[1] - lo[1] + 1)),
        count(length > 0 ? per_plane * std::max(0, hi[2] - lo[2] + 1) : 0) {}
  Index3 start(int row) const { return {first[0], first[1] + row % per_plane, first[2] + row / per_plane}; }
};

// Interior cells: [0, n - 1] along every axis.
Rows cell_rows(const Grid& g) { return Rows({0, 0, 0}, {g.cells[0] - 1, g.cells[1] - 1, g.cells[2] - 1}); }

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

StepReport GasSolver::step(GasState& state, const PhaseCoupling& coupling, double dt, double time) {
  const auto start = Clock::now();
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw Error(fmt::format("time step {} is not positive", dt), fmt::format("t = {:.9g} s", time), "use dt > 0");
  Workspace& w = *work_;
  const Grid& g = grid_;
  const Boundaries& bc = boundaries_;
  const GasSolverSettings& s = settings_;
  const double rho = s.density;
  const double mu = s.viscosity;
  const double volume = g.cell_volume();
  const double t_new = time + dt;

  copy_porosity(g, bc, coupling.porosity_old, w.eps_old, 1.0, coupling.porosity_new, "at t^n", time);
  copy_porosity(g, bc, coupling.porosity_new, w.eps_new, 1.0, coupling.porosity_old, "at t^(n+1)", t_new);
  const Field& eps_new = w.eps_new;
  const Field& eps_old = w.eps_old;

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
  const FaceField& old_velocity = w.old_velocity;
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
    double* diagonal_base = w.diagonal_base[a].values().data();
    double* source_base = w.source_base[a].values().data();
    const double inv_dt = 1.0 / dt;
    const double gravity_a = s.gravity[sa];
    const Layout& la = u[a].layout();
    const auto [first, last] = w.unknown[sa];
    for_each_face(g, a, first, last, [&](const Index3& f) {
      const std::ptrdiff_t p = la.index(f);
      const double beta = drag ? drag[p] : 0.0;
      diagonal_base[p] = (rho * eps_face_n[p] * inv_dt + beta) * volume;
      double b = (rho * eps_face_o[p] * u_old[p] * inv_dt + eps_face_n[p] * rho * gravity_a) * volume;
      if (drag_v) b += drag_v[p] * volume;
      source_base[p] = b;
    });
  }
  fill_velocity_ghosts(g, bc, eps_new.view(), u);
  fill_pressure_ghosts(g, bc, state.pressure.view());

  // Velocity scale for the convergence test and the mass residual.
  double inflow_scale = 0.0;
  for (const auto& face : bc.faces) inflow_scale = std::max(inflow_scale, norm(face.velocity));

  StepReport report;
  report.time = t_new;
  double last_change = 0.0;

  for (int outer = 0; outer < s.max_outer_iterations; ++outer) {
    // Volume fluxes eps_f u and the divergence (for the -2/3 mu div u I part of the stress) of the
    // current iterate, then the momentum predictor of every unknown face (Jacobi update from the
    // latest iterate, fluid/momentum_predictor.hpp). Rows split over the threads; every element
    // is computed by the same arithmetic whatever the thread count.
    detail::MomentumInputs mi;
    mi.dimension = g.dimension;
    mi.cells = g.cells;
    mi.scheme = s.convection;
    mi.convection = s.include_convection;
    mi.cell_layout = eps_new.layout();
    mi.porosity = eps_new.values().data();
    mi.divergence = w.divergence.values().data();
    mi.pressure = state.pressure.values().data();
    mi.density = rho;
    mi.viscosity = mu;
    for (int a = 0; a < 3; ++a) {
      const auto sa = static_cast<std::size_t>(a);
      mi.periodic[sa] = bc.periodic(a);
      mi.face_layout[sa] = u[a].layout();
      mi.velocity[sa] = u[a].values().data();
      mi.flux[sa] = w.flux[a].values().data();
      mi.spacing[sa] = g.h(a);
      mi.area[sa] = g.face_area(a);
    }
    std::array<detail::MomentumInputs, 3> component{mi, mi, mi};
    std::array<Rows, 3> flux_rows{Rows({0, 0, 0}, {-1, -1, -1}), Rows({0, 0, 0}, {-1, -1, -1}), Rows({0, 0, 0}, {-1, -1, -1})};
    std::array<int, 3> predictor_rows{};
    for (int a = 0; a < 3; ++a) {
      if (!g.is_active(a)) continue;
      const auto sa = static_cast<std::size_t>(a);
      detail::MomentumInputs& m = component[sa];
      m.axis = a;
      m.faces = w.unknown[sa];
      m.face_porosity = w.eps_face_new[a].values().data();
      m.diagonal_base = w.diagonal_base[a].values().data();
      m.source_base = w.source_base[a].values().data();
      m.predicted = w.u_star[a].values().data();
      m.diagonal = w.a_p[a].values().data();
      predictor_rows[sa] = detail::momentum_rows(m);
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
        double* flux = w.flux[a].values().data();
#pragma omp for schedule(static) nowait
        for (int row = 0; row < rows.count; ++row) {
          const std::ptrdiff_t p = lay.index(rows.start(row));
#pragma omp simd
          for (int i = 0; i < rows.length; ++i) flux[p + i] = eps_face[p + i] * ua[p + i];
        }
#pragma omp single nowait
        std::copy(u[a].values().begin(), u[a].values().end(), w.u_star[a].values().begin());
      }
      {
        const bool y_active = g.is_active(1);
        const double hx = g.h(0), hy = g.h(1), hz = g.h(2);
        double* divergence = w.divergence.values().data();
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
            divergence[pc + i] = d;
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

    // Pressure-correction matrix, once per step: sum_f eps_f A d_f (p'_P - p'_nb), d = eps_f A / a_P.
    const auto solve_start = Clock::now();
    const bool banded = s.pressure_solver == PressureSolver::banded;
    // banded and lagged_banded: the entries as lists (diagonal, couplings) in row numbering, the
    // others as triplets
    const bool lists = is_banded(s.pressure_solver);
    if (outer == 0) {
      const auto n_rows = static_cast<Eigen::Index>(g.cell_count());
      if (lists) {
        w.diagonal.setZero(n_rows);
        w.off_diagonal.clear();
      } else {
        w.triplets.clear();
      }
      const auto add_diagonal = [&](Eigen::Index r, double c) {
        if (lists)
          w.diagonal[r] += c;
        else
          w.triplets.emplace_back(r, r, c);
      };
      const auto add_coupling = [&](Eigen::Index r, Eigen::Index q, double c) {
        if (!lists) {
          w.triplets.emplace_back(r, r, c);
          w.triplets.emplace_back(q, q, c);
          w.triplets.emplace_back(r, q, -c);
          w.triplets.emplace_back(q, r, -c);
        } else if (r != q) {  // r == q: a periodic axis of one cell, no coupling
          w.diagonal[r] += c;
          w.diagonal[q] += c;
          w.off_diagonal.push_back({r, q, c});
        }
      };
      for (int a = 0; a < 3; ++a) {
        if (!g.is_active(a)) continue;
        const auto sa = static_cast<std::size_t>(a);
        const Index3 ea = unit_index(a);
        const double area = g.face_area(a);
        const auto [first, last] = w.unknown[sa];
        if (lists && !bc.periodic(a)) {
          // The same entries in the same order as the general loop below, row by row over plain
          // arrays: the faces of one row along x couple cells r - stride and r (row numbering).
          Index3 lo{0, 0, 0}, hi{g.cells[0] - 1, g.cells[1] - 1, g.cells[2] - 1};
          lo[sa] = first;
          hi[sa] = last;
          const Rows rows(lo, hi);
          const Layout& la = w.a_p[a].layout();
          const double* a_p = w.a_p[a].values().data();
          const double* eps_face = w.eps_face_new[a].values().data();
          double* d_out = w.d_matrix[a].values().data();
          double* diagonal = w.diagonal.data();
          const Eigen::Index stride = a == 0 ? 1 : a == 1 ? g.cells[0] : static_cast<Eigen::Index>(g.cells[0]) * g.cells[1];
          const int n_a = g.cells[sa];
          for (int row = 0; row < rows.count; ++row) {
            const Index3 f0 = rows.start(row);
            const std::ptrdiff_t p0 = la.index(f0);
            const Eigen::Index q0 = row_of(g, f0);
            for (int i = 0; i < rows.length; ++i) {
              const double e = eps_face[p0 + i];
              const double d = e * area / a_p[p0 + i];
              d_out[p0 + i] = d;
              const double c = e * area * d;
              const int along = a == 0 ? f0[0] + i : f0[sa];
              const Eigen::Index q = q0 + i;
              if (along == 0) {  // an outlet face: p' = 0 on the boundary plane
                diagonal[q] += 2.0 * c;
              } else if (along == n_a) {
                diagonal[q - stride] += 2.0 * c;
              } else {
                diagonal[q - stride] += c;
                diagonal[q] += c;
                w.off_diagonal.push_back({q - stride, q, c});
              }
            }
          }
          continue;
        }
        for_each_face(g, a, first, last, [&](const Index3& f) {
          const double eps_face = 0.5 * (eps_new(f - ea) + eps_new(f));
          const double d = eps_face * area / w.a_p[a](f);
          w.d_matrix[a](f) = d;
          const double c = eps_face * area * d;
          const bool lower_outside = f[sa] == 0 && !bc.periodic(a);
          const bool upper_outside = f[sa] == g.cells[sa] && !bc.periodic(a);
          if (lower_outside || upper_outside) {  // an outlet face: p' = 0 on the boundary plane
            const Index3 inner = lower_outside ? f : f - ea;
            const Eigen::Index r = row_of(g, inner);
            add_diagonal(r, 2.0 * c);
            return;
          }
          add_coupling(row_of(g, wrap(g, bc, f - ea)), row_of(g, f), c);
        });
      }
      if (lists && w.pinned) w.diagonal[0] += w.diagonal[0] > 0.0 ? w.diagonal[0] : 1.0;
      if (lists && !banded) w.fill_band_numbered_matrix();
      if (banded) {
        w.band.clear();
        for (Eigen::Index r = 0; r < n_rows; ++r) {
          const std::size_t p = w.band_position[static_cast<std::size_t>(r)];
          w.band.add_lower(p, p, w.diagonal[r]);
        }
        for (const auto& e : w.off_diagonal) {
          const std::size_t pr = w.band_position[static_cast<std::size_t>(e.r)];
          const std::size_t pq = w.band_position[static_cast<std::size_t>(e.q)];
          w.band.add_lower(std::max(pr, pq), std::min(pr, pq), -e.c);
        }
        w.band.factorize();
      }
    }
    if (outer == 0 && !banded) {
      if (!lists) {
        if (w.pinned) {
          double diagonal = 0.0;
          for (const auto& t : w.triplets)
            if (t.row() == 0 && t.col() == 0) diagonal += t.value();
          w.triplets.emplace_back(0, 0, diagonal > 0.0 ? diagonal : 1.0);
        }
        w.matrix.setFromTriplets(w.triplets.begin(), w.triplets.end());
      }
      switch (s.pressure_solver) {
        case PressureSolver::automatic:
        case PressureSolver::conjugate_gradient_ichol: w.cg.compute(w.matrix); break;
        case PressureSolver::bicgstab_ilut: w.bicgstab.compute(w.matrix); break;
        case PressureSolver::sparse_ldlt:
          if (!w.ldlt_analysed) {  // the pattern is the same every step
            w.ldlt.analyzePattern(w.matrix);
            w.ldlt_analysed = true;
          }
          w.ldlt.factorize(w.matrix);
          break;
        case PressureSolver::lagged_ldlt:
          if (!w.ldlt_analysed) {
            w.ldlt.analyzePattern(w.matrix);
            w.ldlt_analysed = true;
          }
          w.factor_is_current = !w.have_factor || w.refactor_next;
          if (w.factor_is_current) {
            w.ldlt.factorize(w.matrix);
            w.factored = w.matrix;
            w.have_factor = w.ldlt.info() == Eigen::Success;
            w.refactor_next = false;
          }
          w.lagged_cg.compute(w.matrix);
          w.lagged_cg.preconditioner().use(&w.ldlt);
          break;
        case PressureSolver::lagged_banded:
          w.factor_is_current = !w.have_factor || w.refactor_next;
          if (w.factor_is_current) {
            factorize_band(w.matrix, w.band);
            w.factored = w.matrix;
            w.have_factor = w.band.factorized();
            w.refactor_next = false;
          }
          w.lagged_cg.compute(w.matrix);
          w.lagged_cg.preconditioner().use(&w.band);
          break;
        case PressureSolver::banded: break;  // assembled and factorised above
      }
    }

    // Continuity residual of the predictor: the right-hand side -R.
    fill_velocity_ghosts(g, bc, eps_new.view(), w.u_star);  // boundary values and the periodic duplicate
    {
      const Rows rows = cell_rows(g);
      double* rhs = w.rhs.data();
#pragma omp parallel num_threads(s.threads) if (s.threads > 1)
      {
        const int team = omp_get_num_threads(), me = omp_get_thread_num();
        const int begin = static_cast<int>(static_cast<long>(rows.count) * me / team);
        const int end = static_cast<int>(static_cast<long>(rows.count) * (me + 1) / team);
        continuity_rows(g, eps_new, eps_old, w.eps_face_new, w.u_star, dt, begin, end, -1.0, rhs);  // -R
      }
    }

    int iterations = 0;
    double error = 0.0;
    Eigen::ComputationInfo info = Eigen::Success;
    if (w.rhs.squaredNorm() > 0.0) {
      switch (s.pressure_solver) {
        case PressureSolver::automatic:
        case PressureSolver::conjugate_gradient_ichol:
          w.solution = w.cg.solve(w.rhs);
          iterations = static_cast<int>(w.cg.iterations());
          error = w.cg.error();
          info = w.cg.info();
          break;
        case PressureSolver::bicgstab_ilut:
          w.solution = w.bicgstab.solve(w.rhs);
          iterations = static_cast<int>(w.bicgstab.iterations());
          error = w.bicgstab.error();
          info = w.bicgstab.info();
          break;
        case PressureSolver::sparse_ldlt:
          info = w.ldlt.info();
          if (info == Eigen::Success) {
            w.solution = w.ldlt.solve(w.rhs);
            iterations = 1;
            error = (w.matrix * w.solution - w.rhs).norm() / w.rhs.norm();
          }
          break;
        case PressureSolver::banded:
          if (!w.band.factorized()) {
            info = Eigen::NumericalIssue;
            break;
          }
          if (w.band_identity) {  // the band numbering is the natural one (z the slow axis)
            w.band.solve({w.rhs.data(), static_cast<std::size_t>(w.rhs.size())},
                         {w.solution.data(), static_cast<std::size_t>(w.solution.size())});
          } else {
            for (Eigen::Index r = 0; r < w.rhs.size(); ++r) w.band_rhs[static_cast<Eigen::Index>(w.band_position[static_cast<std::size_t>(r)])] = w.rhs[r];
            w.band.solve({w.band_rhs.data(), static_cast<std::size_t>(w.band_rhs.size())},
                         {w.band_rhs.data(), static_cast<std::size_t>(w.band_rhs.size())});
            for (Eigen::Index r = 0; r < w.rhs.size(); ++r) w.solution[r] = w.band_rhs[static_cast<Eigen::Index>(w.band_position[static_cast<std::size_t>(r)])];
          }
          {
            Eigen::VectorXd& residual = w.band_rhs;  // A x - b with the stored entries
            residual = w.diagonal.cwiseProduct(w.solution) - w.rhs;
            for (const auto& e : w.off_diagonal) {
              residual[e.r] -= e.c * w.solution[e.q];
              residual[e.q] -= e.c * w.solution[e.r];
            }
            iterations = 1;
            error = residual.norm() / w.rhs.norm();
          }
          break;
        case PressureSolver::lagged_banded: {
          Eigen::VectorXd& b = w.band_rhs;  // the right-hand side in band numbering
          for (Eigen::Index r = 0; r < w.rhs.size(); ++r) b[static_cast<Eigen::Index>(w.band_position[static_cast<std::size_t>(r)])] = w.rhs[r];
          Eigen::VectorXd x;
          if (!w.factor_is_current) {
            x = w.lagged_cg.solve(b);
            iterations = static_cast<int>(w.lagged_cg.iterations());
            error = w.lagged_cg.error();
            info = w.lagged_cg.info();
            if (info == Eigen::Success && iterations > 4) w.refactor_next = true;
            if (info != Eigen::Success) {  // the old factor is too far off: refactorise now
              factorize_band(w.matrix, w.band);
              w.factored = w.matrix;
              w.factor_is_current = true;
              w.refactor_next = false;
            }
          }
          if (w.factor_is_current) {
            if (!w.band.factorized()) {
              info = Eigen::NumericalIssue;
              break;
            }
            x = b;
            w.band.solve({x.data(), static_cast<std::size_t>(x.size())}, {x.data(), static_cast<std::size_t>(x.size())});
            iterations += 1;
            error = (w.matrix * x - b).norm() / b.norm();
            info = Eigen::Success;
          }
          for (Eigen::Index r = 0; r < w.rhs.size(); ++r) w.solution[r] = x[static_cast<Eigen::Index>(w.band_position[static_cast<std::size_t>(r)])];
          break;
        }
        case PressureSolver::lagged_ldlt:
          if (!w.factor_is_current) {
            w.solution = w.lagged_cg.solve(w.rhs);
            iterations = static_cast<int>(w.lagged_cg.iterations());
            error = w.lagged_cg.error();
            info = w.lagged_cg.info();
            if (info == Eigen::Success && iterations > 4) w.refactor_next = true;
            if (info == Eigen::Success) break;
            w.ldlt.factorize(w.matrix);  // the old factor is too far off: refactorise now
            w.factored = w.matrix;
            w.factor_is_current = true;
            w.refactor_next = false;
          }
          info = w.ldlt.info();
          if (info == Eigen::Success) {
            w.solution = w.ldlt.solve(w.rhs);
            iterations += 1;
            error = (w.matrix * w.solution - w.rhs).norm() / w.rhs.norm();
          }
          break;
      }
    } else {
      w.solution.setZero();
    }
    report.linear_solver_seconds += std::chrono::duration<double>(Clock::now() - solve_start).count();
    report.pressure_iterations += iterations;
    report.pressure_error = std::max(report.pressure_error, error);
    if (info != Eigen::Success || !std::isfinite(error)) {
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

    // Correct pressure and velocity (rows split over the threads; the maxima do not depend on
    // the thread count).
    double change = 0.0;
    double scale = inflow_scale;
    {
      const Rows rows = cell_rows(g);
      const Layout& lc = w.p_corr.layout();
      const double* solution = w.solution.data();
      double* p_corr = w.p_corr.values().data();
      double* pressure = state.pressure.values().data();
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
            p_corr[pc + i] = solution[r0 + i];
            pressure[pc + i] += solution[r0 + i];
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
              const double corrected = star[p + i] - d[p + i] * (p_corr[c + i] - p_corr[c + i - cs]);
              change = std::max(change, std::abs(corrected - ua[p + i]));
              scale = std::max(scale, std::abs(corrected));
              ua[p + i] = corrected;
            }
          }
        }
      }
    }
    fill_velocity_ghosts(g, bc, eps_new.view(), u);
    report.outer_iterations = outer + 1;
    report.velocity_scale = scale;
    last_change = scale > 0.0 ? change / scale : 0.0;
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

  // Non-finite values anywhere stop the run with the place and the quantity.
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
  if (!report.converged && s.fail_if_not_converged)
    throw Error(fmt::format("gas outer iterations did not converge in {} (velocity change {:.3g} > tolerance {:.3g})",
                            report.outer_iterations, last_change, s.outer_tolerance),
                fmt::format("t = {:.9g} s, gas momentum", t_new),
                "reduce the time step or raise max_outer_iterations", ErrorKind::diverged);

  // Mass residual of the corrected field.
  continuity_rows(g, eps_new, eps_old, w.eps_face_new, u, dt, 0, cell_rows(g).count, 1.0, w.rhs.data());
  const double mass = w.rhs.size() > 0 ? w.rhs.cwiseAbs().maxCoeff() : 0.0;
  double min_area = 1e300;
  for (int a = 0; a < 3; ++a)
    if (g.is_active(a)) min_area = std::min(min_area, g.face_area(a));
  report.mass_residual = report.velocity_scale > 0.0 ? mass / (min_area * report.velocity_scale) : mass;
  report.step_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace bedmix::fluid

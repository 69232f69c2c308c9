#include "fluid/linear/struct_multigrid.hpp"

#include <cstddef>
#include <utility>

#include "core/error.hpp"

#ifdef BEDMIX_HAVE_HYPRE
#include <HYPRE_struct_ls.h>
#include <mpi.h>

#include <cstdlib>
#include <mutex>
#endif

namespace bedmix::fluid::linear {

bool StructMultigrid::supports(const std::array<int, 3>& cells, const std::array<bool, 3>& periodic) {
  for (std::size_t a = 0; a < 3; ++a)
    if (periodic[a] && cells[a] > 1 && (cells[a] & (cells[a] - 1)) != 0) return false;
  return true;
}

#ifdef BEDMIX_HAVE_HYPRE

namespace {

// hypre is built against MPI: MPI must be running before the first hypre call. Started here on
// first use, once per process, unless the program started it itself; finalised at exit by whoever
// started it (an MPI program that called MPI_Init keeps that job).
void start_mpi_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    int running = 0;
    MPI_Initialized(&running);
    if (!running) {
      int provided = 0;
      // Funneled: only the thread that runs the gas solver calls hypre (its loops' OpenMP teams do not).
      if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        throw Error("MPI could not be started for hypre's multigrid pressure solver", "fluid pressure solver",
                    "choose another numerics.pressure_solver (e.g. auto)", ErrorKind::runtime);
      std::atexit([] {
        int finalized = 0;
        MPI_Finalized(&finalized);
        if (finalized) return;
        HYPRE_Finalize();
        MPI_Finalize();
      });
    }
    HYPRE_Init();
  });
}

void check(HYPRE_Int code, const char* call) {
  if (code == 0) return;
  HYPRE_ClearAllErrors();
  throw Error(std::string("hypre's ") + call + " failed (error code " + std::to_string(code) + ")",
              "fluid pressure solver (hypre)", "choose another numerics.pressure_solver (e.g. ldlt)", ErrorKind::runtime);
}

}  // namespace

struct StructMultigrid::Hypre {
  MPI_Comm comm = MPI_COMM_SELF;
  int ndim = 3;
  std::array<int, 3> axis_of{0, 1, 2};  // hypre dimension d is our axis axis_of[d] (2D: x, z)
  std::array<int, 3> cells{1, 1, 1};
  std::array<bool, 3> periodic{false, false, false};
  Cycle cycle = Cycle::pfmg;
  double tolerance = 1e-10;
  int max_iterations = 1000;
  HYPRE_Int lower_corner[3] = {0, 0, 0}, upper_corner[3] = {0, 0, 0};
  HYPRE_StructGrid grid = nullptr;
  HYPRE_StructStencil stencil = nullptr;
  HYPRE_StructMatrix matrix = nullptr;
  HYPRE_StructVector b = nullptr, x = nullptr;
  HYPRE_StructSolver pcg = nullptr, preconditioner = nullptr;
  std::vector<double> values;  // matrix entries, stencil entry fastest, then cells in row order
  std::vector<HYPRE_Int> entries;

  int stencil_size() const { return 2 * ndim + 1; }

  void destroy_solvers() {
    if (pcg) HYPRE_StructPCGDestroy(pcg);
    if (preconditioner) (cycle == Cycle::pfmg ? HYPRE_StructPFMGDestroy : HYPRE_StructSMGDestroy)(preconditioner);
    pcg = preconditioner = nullptr;
  }

  ~Hypre() {
    destroy_solvers();
    if (x) HYPRE_StructVectorDestroy(x);
    if (b) HYPRE_StructVectorDestroy(b);
    if (matrix) HYPRE_StructMatrixDestroy(matrix);
    if (stencil) HYPRE_StructStencilDestroy(stencil);
    if (grid) HYPRE_StructGridDestroy(grid);
  }

  // The multigrid as CG's preconditioner: one V-cycle from a zero guess, no convergence test of
  // its own, symmetric smoothing. PFMG: its defaults, weighted Jacobi and Galerkin coarse
  // operators, one sweep before and one after the coarse-grid correction. Red/black Gauss-Seidel
  // (relax type 2, which takes hypre's non-Galerkin coarse operators) with two sweeps each was
  // 0.70x as dear on the benchmark's beds (2026-12-22), but stalled on a 8 x 16 x 21 system with
  // couplings varying 100x (500 CG iterations to 7.7e-7; the defaults: 24 to 1e-10).
  // SMG: its plane smoother, one sweep before and one after.
  void make_solvers() {
    destroy_solvers();
    check(HYPRE_StructPCGCreate(comm, &pcg), "PCGCreate");
    HYPRE_StructPCGSetTol(pcg, tolerance);
    HYPRE_StructPCGSetMaxIter(pcg, max_iterations);
    HYPRE_StructPCGSetTwoNorm(pcg, 1);  // |r|_2 / |b|_2 <= tolerance, as Eigen's CG
    HYPRE_StructPCGSetRelChange(pcg, 0);
    HYPRE_StructPCGSetPrintLevel(pcg, 0);
    HYPRE_StructPCGSetLogging(pcg, 1);  // keeps the final relative residual
    if (cycle == Cycle::pfmg) {
      check(HYPRE_StructPFMGCreate(comm, &preconditioner), "PFMGCreate");
      HYPRE_StructPFMGSetMaxIter(preconditioner, 1);
      HYPRE_StructPFMGSetTol(preconditioner, 0.0);
      HYPRE_StructPFMGSetZeroGuess(preconditioner);
      HYPRE_StructPFMGSetRelaxType(preconditioner, 1);
      HYPRE_StructPFMGSetRAPType(preconditioner, 0);
      HYPRE_StructPFMGSetNumPreRelax(preconditioner, 1);
      HYPRE_StructPFMGSetNumPostRelax(preconditioner, 1);
      HYPRE_StructPCGSetPrecond(pcg, HYPRE_StructPFMGSolve, HYPRE_StructPFMGSetup, preconditioner);
    } else {
      check(HYPRE_StructSMGCreate(comm, &preconditioner), "SMGCreate");
      HYPRE_StructSMGSetMemoryUse(preconditioner, 0);
      HYPRE_StructSMGSetMaxIter(preconditioner, 1);
      HYPRE_StructSMGSetTol(preconditioner, 0.0);
      HYPRE_StructSMGSetZeroGuess(preconditioner);
      HYPRE_StructSMGSetNumPreRelax(preconditioner, 1);
      HYPRE_StructSMGSetNumPostRelax(preconditioner, 1);
      HYPRE_StructPCGSetPrecond(pcg, HYPRE_StructSMGSolve, HYPRE_StructSMGSetup, preconditioner);
    }
  }
};

bool StructMultigrid::available() { return true; }

StructMultigrid::StructMultigrid(int dimension, std::array<int, 3> cells, std::array<bool, 3> periodic, Cycle cycle,
                                 double tolerance, int max_iterations)
    : hypre_(std::make_unique<Hypre>()) {
  start_mpi_once();
  Hypre& h = *hypre_;
  h.ndim = dimension;
  if (dimension == 2) h.axis_of = {0, 2, 1};
  h.cells = cells;
  h.cycle = cycle;
  h.tolerance = tolerance;
  h.max_iterations = max_iterations;
  HYPRE_Int period[3] = {0, 0, 0};
  for (int d = 0; d < h.ndim; ++d) {
    const auto a = static_cast<std::size_t>(h.axis_of[static_cast<std::size_t>(d)]);
    h.upper_corner[d] = cells[a] - 1;
    // A periodic axis of one cell couples a cell to itself, which cancels: treated as closed.
    h.periodic[a] = periodic[a] && cells[a] > 1;
    period[d] = h.periodic[a] ? cells[a] : 0;
  }
  check(HYPRE_StructGridCreate(h.comm, h.ndim, &h.grid), "StructGridCreate");
  HYPRE_StructGridSetExtents(h.grid, h.lower_corner, h.upper_corner);
  HYPRE_StructGridSetPeriodic(h.grid, period);
  check(HYPRE_StructGridAssemble(h.grid), "StructGridAssemble");
  // Entries: 0 the cell, then per hypre dimension d the neighbours below (1 + 2d) and above (2 + 2d).
  check(HYPRE_StructStencilCreate(h.ndim, h.stencil_size(), &h.stencil), "StructStencilCreate");
  for (int e = 0; e < h.stencil_size(); ++e) {
    HYPRE_Int offset[3] = {0, 0, 0};
    if (e > 0) offset[(e - 1) / 2] = (e - 1) % 2 == 0 ? -1 : 1;
    HYPRE_StructStencilSetElement(h.stencil, e, offset);
    h.entries.push_back(e);
  }
  check(HYPRE_StructMatrixCreate(h.comm, h.grid, h.stencil, &h.matrix), "StructMatrixCreate");
  check(HYPRE_StructMatrixInitialize(h.matrix), "StructMatrixInitialize");
  check(HYPRE_StructVectorCreate(h.comm, h.grid, &h.b), "StructVectorCreate");
  check(HYPRE_StructVectorCreate(h.comm, h.grid, &h.x), "StructVectorCreate");
  check(HYPRE_StructVectorInitialize(h.b), "StructVectorInitialize");
  check(HYPRE_StructVectorInitialize(h.x), "StructVectorInitialize");
}

StructMultigrid::~StructMultigrid() = default;
StructMultigrid::StructMultigrid(StructMultigrid&&) noexcept = default;
StructMultigrid& StructMultigrid::operator=(StructMultigrid&&) noexcept = default;

void StructMultigrid::set_matrix(const Vector& diagonal, const std::array<std::vector<double>, 3>& lower) {
  Hypre& h = *hypre_;
  const std::size_t nx = static_cast<std::size_t>(h.cells[0]), ny = static_cast<std::size_t>(h.cells[1]),
                    nz = static_cast<std::size_t>(h.cells[2]);
  const std::size_t n = nx * ny * nz, width = static_cast<std::size_t>(h.stencil_size());
  h.values.assign(n * width, 0.0);
  const std::array<std::size_t, 3> stride{1, nx, nx * ny};
  for (std::size_t k = 0; k < nz; ++k)
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) {
        const std::array<std::size_t, 3> at{i, j, k};
        const std::size_t r = i + nx * (j + ny * k);
        double* row = h.values.data() + r * width;
        row[0] = diagonal[static_cast<Eigen::Index>(r)];
        for (int d = 0; d < h.ndim; ++d) {
          const auto a = static_cast<std::size_t>(h.axis_of[static_cast<std::size_t>(d)]);
          const auto count = static_cast<std::size_t>(h.cells[a]);
          const auto sd = static_cast<std::size_t>(d);
          // Below: this cell's own coupling (0 on a closed lower boundary, the wrapped one on a
          // periodic axis); above: the coupling of the cell above, wrapped on a periodic axis.
          row[1 + 2 * sd] = -lower[a][r];
          if (at[a] + 1 < count)
            row[2 + 2 * sd] = -lower[a][r + stride[a]];
          else if (h.periodic[a])
            row[2 + 2 * sd] = -lower[a][r - (count - 1) * stride[a]];
        }
      }
  check(HYPRE_StructMatrixSetBoxValues(h.matrix, h.lower_corner, h.upper_corner, h.stencil_size(), h.entries.data(),
                                       h.values.data()),
        "StructMatrixSetBoxValues");
  check(HYPRE_StructMatrixAssemble(h.matrix), "StructMatrixAssemble");
  // A fresh hierarchy for each matrix (hypre's solvers are set up once per matrix).
  h.make_solvers();
  h.values.assign(n, 0.0);
  HYPRE_StructVectorSetBoxValues(h.b, h.lower_corner, h.upper_corner, h.values.data());
  HYPRE_StructVectorSetBoxValues(h.x, h.lower_corner, h.upper_corner, h.values.data());
  check(HYPRE_StructVectorAssemble(h.b), "StructVectorAssemble");
  check(HYPRE_StructVectorAssemble(h.x), "StructVectorAssemble");
  check(HYPRE_StructPCGSetup(h.pcg, h.matrix, h.b, h.x), "StructPCGSetup");
}

SolveReport StructMultigrid::solve(const Vector& b, Vector& x) {
  Hypre& h = *hypre_;
  const std::size_t n = static_cast<std::size_t>(b.size());
  h.values.assign(b.data(), b.data() + n);
  HYPRE_StructVectorSetBoxValues(h.b, h.lower_corner, h.upper_corner, h.values.data());
  h.values.assign(n, 0.0);
  HYPRE_StructVectorSetBoxValues(h.x, h.lower_corner, h.upper_corner, h.values.data());
  // Not converging within max_iterations sets hypre's error flag: reported as success = false.
  HYPRE_StructPCGSolve(h.pcg, h.matrix, h.b, h.x);
  HYPRE_ClearAllErrors();
  HYPRE_Int iterations = 0;
  HYPRE_Real residual = 0.0;
  HYPRE_StructPCGGetNumIterations(h.pcg, &iterations);
  HYPRE_StructPCGGetFinalRelativeResidualNorm(h.pcg, &residual);
  x.resize(b.size());
  HYPRE_StructVectorGetBoxValues(h.x, h.lower_corner, h.upper_corner, x.data());
  return {static_cast<int>(iterations), residual, residual <= h.tolerance};
}

#else  // no hypre in this build

struct StructMultigrid::Hypre {};

bool StructMultigrid::available() { return false; }

StructMultigrid::StructMultigrid(int, std::array<int, 3>, std::array<bool, 3>, Cycle, double, int) {
  throw Error("the multigrid pressure solvers (pfmg, smg) need hypre, which this build of bedmix does not have",
              "fluid pressure solver",
              "choose another numerics.pressure_solver (e.g. auto), or install libhypre-dev and libopenmpi-dev "
              "(bash scripts/setup.sh) and build again");
}
StructMultigrid::~StructMultigrid() = default;
StructMultigrid::StructMultigrid(StructMultigrid&&) noexcept = default;
StructMultigrid& StructMultigrid::operator=(StructMultigrid&&) noexcept = default;
void StructMultigrid::set_matrix(const Vector&, const std::array<std::vector<double>, 3>&) {}
SolveReport StructMultigrid::solve(const Vector&, Vector&) { return {0, 0.0, false}; }

#endif

}  // namespace bedmix::fluid::linear

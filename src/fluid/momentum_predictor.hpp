#pragma once
// The gas solver's momentum predictor (fluid/gas_solver.cpp, step 1 of an outer iteration): one
// Jacobi update of every unknown face velocity of one component from the latest iterate,
//   u*_P = (sum_nb a_nb u_nb + b - eps_f A (p_E - p_P)) / a_P,
// with first-order upwind convection and the eps mu grad u part of the stress in a_P, the TVD
// correction and the rest of the stress deferred into b (docs/fluid.md, Discretisation).
//
// The kernel runs row by row (x fastest, contiguous in every field) over plain arrays: the
// boundary tests are per row for the y and z walls and masks on the first and last element for
// the x walls, the upwind and limiter choices are selects, so that the compiler vectorises the
// row loop. Internal to src/fluid; GasSolver::step fills the inputs.
#include <array>
#include <cstddef>

#include "fluid/gas_solver.hpp"
#include "fluid/grid.hpp"

namespace bedmix::fluid::detail {

struct MomentumInputs {
  int dimension = 3;
  int axis = 0;                     ///< the velocity component a being predicted
  std::array<int, 2> faces{0, 0};   ///< first and last unknown face along a
  Index3 cells{1, 1, 1};
  std::array<bool, 3> periodic{};
  ConvectionScheme scheme = ConvectionScheme::van_leer;
  bool convection = true;
  Layout cell_layout;
  std::array<Layout, 3> face_layout;  ///< of each component
  std::array<const double*, 3> velocity{};  ///< latest iterate u^k per component (ghosts filled)
  std::array<const double*, 3> flux{};      ///< eps_f u^k per component
  const double* porosity = nullptr;    ///< eps^(n+1) at cells (ghosts filled)
  const double* divergence = nullptr;  ///< div u^k at cells
  const double* pressure = nullptr;    ///< p^k at cells (ghosts filled)
  const double* face_porosity = nullptr;  ///< eps^(n+1) on the faces of component a
  const double* diagonal_base = nullptr;  ///< (rho eps^(n+1)/dt + beta) V per face of a
  const double* source_base = nullptr;    ///< (rho eps^n u^n/dt + eps^(n+1) rho g + beta v) V
  double* predicted = nullptr;  ///< u* (written on the unknown faces only)
  double* diagonal = nullptr;   ///< a_P (written on the unknown faces only)
  std::array<double, 3> spacing{1.0, 1.0, 1.0};
  std::array<double, 3> area{1.0, 1.0, 1.0};
  double density = 1.0, viscosity = 1.0;
};

/// Rows (faces with the same y and z indices) of component `in.axis` that hold unknown faces.
int momentum_rows(const MomentumInputs& in);

/// Predicts the unknown faces of rows [row_begin, row_end) of component `in.axis`. Returns false
/// if a predicted value is not finite (the caller finds and names the face).
bool predict_momentum(const MomentumInputs& in, int row_begin, int row_end);

}  // namespace bedmix::fluid::detail

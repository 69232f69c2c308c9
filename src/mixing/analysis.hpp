#pragma once
// The streaming mixing analysis: frames go in one at a time (the first is the reference frame
// that fixes colours and neighbour partners), curves of mixing index against time come out.
// Only the reference frame and the current one are held, so 100 frames of 10^6 particles
// stream in well under 1 GiB.
#include <array>
#include <memory>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/axis.hpp"
#include "core/named.hpp"
#include "mixing/snapshot.hpp"

namespace bedmix::mixing {

enum class Method {
  average_height,      ///< eqs 16-17
  lacey,               ///< eqs 18-21
  nearest_neighbours,  ///< eq 22
  neighbour_distance,  ///< eqs 23-24
  doucet,              ///< principal-component mixing index, Doucet et al. (2008)
  dispersion,          ///< D = <dx^2>/(2t) per axis, m2/s (not a 0..1 index)
};
inline constexpr std::array<Named<Method>, 6> method_names{{
    {"average_height", Method::average_height},
    {"lacey", Method::lacey},
    {"nearest_neighbours", Method::nearest_neighbours},
    {"neighbour_distance", Method::neighbour_distance},
    {"doucet", Method::doucet},
    {"dispersion", Method::dispersion},
}};
/// Short forms accepted on the command line: ah, lacey, nn, nd.
inline constexpr std::array<Named<Method>, 4> method_short_names{{
    {"ah", Method::average_height},
    {"lacey", Method::lacey},
    {"nn", Method::nearest_neighbours},
    {"nd", Method::neighbour_distance},
}};
/// A method by its name or short form; an unknown name is an input Error at `where` with the
/// nearest valid name.
Method method_by_name(std::string_view name, std::string_view where);

enum class Colouring {
  median,  ///< per axis: the lower half of the reference frame along that axis is white (the paper)
  type,    ///< two particle types from the data; lacey and nearest_neighbours then give axis "all"
};
inline constexpr std::array<Named<Colouring>, 2> colouring_names{{{"median", Colouring::median}, {"type", Colouring::type}}};

enum class LaceyVariant {
  paper,      ///< eqs 18-21: unweighted variance over occupied cells, S_R^2 = phi(1-phi)/n
  corrected,  ///< particle-number-weighted variance, random-mixture S_R^2 = phi(1-phi)(Nc-1)/(N-1)
};
inline constexpr std::array<Named<LaceyVariant>, 2> lacey_variant_names{{{"paper", LaceyVariant::paper},
                                                                         {"corrected", LaceyVariant::corrected}}};

enum class D0 {
  paper,      ///< 4 d_p/pi^2 per axis, d_p for the full distance (as printed in the paper)
  isotropic,  ///< mean projection of touching spheres: d_p/2 in 3D, 2 d_p/pi in 2D; d_p for full
  measured,   ///< the reference frame's own mean partner distance, so that M(0) = 0
};
inline constexpr std::array<Named<D0>, 3> d0_names{{{"paper", D0::paper}, {"isotropic", D0::isotropic},
                                                     {"measured", D0::measured}}};

struct AnalysisOptions {
  std::vector<Method> methods{Method::average_height, Method::lacey, Method::nearest_neighbours,
                              Method::neighbour_distance};
  std::vector<Axis> axes;  ///< empty: every axis the data has
  Colouring colouring = Colouring::median;

  // Lacey grid: cell counts per axis spanning the box, or a cell edge length (m). If neither is
  // given, cells of about 10 particles each are chosen from the reference frame and reported.
  std::optional<std::array<int, 3>> lacey_cells;
  std::optional<double> lacey_cell_size;
  int min_per_cell = 1;
  LaceyVariant lacey_variant = LaceyVariant::paper;

  int neighbours = 12;
  bool normalise_by_colour_fraction = false;  ///< divide eq 22 by 2 phi(1-phi) instead of 1/2

  D0 d0 = D0::measured;
  int random_pairs_per_particle = 10;
  std::size_t exact_random_pairs_below = 4000;  ///< full-distance random-pair mean exact for N < this
  std::uint64_t seed = 20090101;

  /// false: every frame must hold exactly the reference frame's ids (else an input Error).
  /// true: a particle missing from a frame is dropped from then on (from the colouring, the
  /// partner pairs and every average), ids new since the reference frame are ignored, and notes()
  /// says how many were dropped or ignored at which frame.
  bool common_ids = false;
};

/// One curve: a method on one axis ("x", "y", "z") or on all at once ("all").
struct Curve {
  Method method;
  std::string axis;
  std::string variant;  ///< e.g. "paper" or "corrected" for lacey, the d0 choice for neighbour_distance
  std::vector<double> time;   ///< s
  std::vector<double> index;  ///< the mixing index (m2/s for dispersion)
};

class Analysis {
 public:
  explicit Analysis(AnalysisOptions options);
  ~Analysis();
  Analysis(Analysis&&) noexcept;
  Analysis& operator=(Analysis&&) noexcept;

  /// Adds the next frame (times must increase). The first frame is the reference. Throws an input
  /// Error for data the methods cannot use: no particles, non-finite coordinates, duplicate ids,
  /// a particle set different from the reference frame's, one colour only.
  void add(const Snapshot& frame);

  const std::vector<Curve>& curves() const;
  const AnalysisOptions& options() const;
  /// Lines describing choices made from the data (the Lacey grid chosen, the d0 measured, ...).
  const std::vector<std::string>& notes() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace bedmix::mixing

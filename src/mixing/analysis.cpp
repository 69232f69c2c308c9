#include "mixing/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <utility>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "mixing/indices.hpp"
#include "mixing/neighbours.hpp"

namespace bedmix::mixing {
namespace {

std::string format_number(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

// Frames are counted from 1 in messages, as the readers count them.
std::string frame_where(std::size_t index, double time) {
  return "frame " + std::to_string(index + 1) + " (t = " + format_number(time) + " s)";
}

std::string method_name(Method m) { return std::string(name_of(method_names, m)); }

bool uses(const AnalysisOptions& o, Method m) { return std::find(o.methods.begin(), o.methods.end(), m) != o.methods.end(); }

void validate_options(const AnalysisOptions& o) {
  const auto bad = [](const std::string& what, const std::string& hint) {
    throw Error("mixing options: " + what, "analysis options", hint);
  };
  if (o.methods.empty()) bad("no method chosen", "choose at least one of average_height, lacey, nearest_neighbours, ...");
  for (std::size_t i = 0; i < o.methods.size(); ++i) {
    for (std::size_t j = i + 1; j < o.methods.size(); ++j) {
      if (o.methods[i] == o.methods[j]) bad("method " + method_name(o.methods[i]) + " given twice", "name each method once");
    }
  }
  for (std::size_t i = 0; i < o.axes.size(); ++i) {
    for (std::size_t j = i + 1; j < o.axes.size(); ++j) {
      if (o.axes[i] == o.axes[j]) bad("axis " + std::string(name(o.axes[i])) + " given twice", "name each axis once");
    }
  }
  if (o.lacey_cells) {
    for (int c : *o.lacey_cells) {
      if (c < 1) bad("Lacey cell count " + std::to_string(c) + " < 1", "give at least one cell per axis");
    }
  }
  if (o.lacey_cells && o.lacey_cell_size) bad("both Lacey cell counts and a cell size given", "give one of the two");
  if (o.lacey_cell_size && !(std::isfinite(*o.lacey_cell_size) && *o.lacey_cell_size > 0)) {
    bad("Lacey cell size " + format_number(*o.lacey_cell_size) + " m is not positive", "give a cell edge length in m > 0");
  }
  if (o.min_per_cell < 1) bad("min_per_cell " + std::to_string(o.min_per_cell) + " < 1", "give 1 or more");
  if (o.neighbours < 1 || o.neighbours > 255) {
    bad("neighbours = " + std::to_string(o.neighbours) + " outside 1..255", "the paper uses 12");
  }
  if (o.random_pairs_per_particle < 1) bad("random_pairs_per_particle < 1", "give 1 or more (default 10)");
}

}  // namespace

Method method_by_name(std::string_view name, std::string_view where) {
  for (const auto& n : method_short_names) if (n.name == name) return n.value;
  for (const auto& n : method_names) if (n.name == name) return n.value;
  std::vector<std::string_view> valid;
  for (const auto& n : method_short_names) valid.push_back(n.name);
  for (const auto& n : method_names) valid.push_back(n.name);
  throw Error("unknown mixing method '" + std::string(name) + "'", std::string(where), suggestion(name, valid));
}

namespace {

struct Pending {
  std::size_t curve;
  double value;
};

}  // namespace

struct Analysis::State {
  AnalysisOptions options;
  std::vector<Curve> curves;
  std::vector<std::string> notes;

  std::size_t frames = 0;
  double reference_time = 0, last_time = 0;
  std::array<bool, 3> has_axis{};
  std::vector<std::size_t> data_dims;  ///< the axes the data has (k-NN, full distance, Doucet)
  std::vector<Axis> axes;              ///< the axes analysed

  // Reference frame, in its own particle order ("reference index").
  std::vector<std::int64_t> ids;
  std::vector<std::int64_t> sorted_ids;
  std::vector<std::uint32_t> sorted_to_reference;
  std::vector<Vec3> reference_positions;
  std::vector<std::vector<std::uint8_t>> black;  ///< per colouring (per axis for median, one for type)
  std::vector<std::string> colouring_axis;       ///< the curve axis of each colouring
  std::vector<std::uint32_t> partner;
  std::vector<std::uint8_t> alive;
  std::size_t alive_count = 0;

  std::array<int, 3> lacey_cells{1, 1, 1};
  std::array<double, 3> d0_axis{};
  double d0_full = 0;
  double doucet_reference = 0;
  std::size_t last_ignored = 0;

  std::size_t curve_index(Method m, const std::string& axis) const {
    for (std::size_t i = 0; i < curves.size(); ++i) {
      if (curves[i].method == m && curves[i].axis == axis) return i;
    }
    BEDMIX_ASSERT(false);
    return 0;
  }

  void set_reference(const Snapshot& frame, const std::string& where);
  void choose_lacey_grid(const Snapshot& frame);
  void compute(const Snapshot& frame, const std::vector<Vec3>& current, const std::vector<std::uint32_t>& active,
               const std::vector<std::uint8_t>& active_alive, bool is_reference, const std::string& where,
               std::vector<Pending>& out);
};

Analysis::Analysis(AnalysisOptions options) : state_(std::make_unique<State>()) {
  validate_options(options);
  state_->options = std::move(options);
}
Analysis::~Analysis() = default;
Analysis::Analysis(Analysis&&) noexcept = default;
Analysis& Analysis::operator=(Analysis&&) noexcept = default;

const std::vector<Curve>& Analysis::curves() const { return state_->curves; }
const AnalysisOptions& Analysis::options() const { return state_->options; }
const std::vector<std::string>& Analysis::notes() const { return state_->notes; }

namespace {

/// Checks what every frame must satisfy on its own.
void validate_frame(const Snapshot& frame, const std::string& where) {
  const std::size_t n = frame.ids.size();
  if (n == 0) throw Error("the frame holds no particles", where, "remove empty frames from the input");
  if (frame.positions.size() != n) {
    throw Error("the frame has " + std::to_string(n) + " ids but " + std::to_string(frame.positions.size()) + " positions",
                where, "give one position per particle");
  }
  if (!frame.diameters.empty() && frame.diameters.size() != n) {
    throw Error("the frame has " + std::to_string(frame.diameters.size()) + " diameters for " + std::to_string(n) +
                    " particles", where, "give one diameter per particle or none");
  }
  if (!frame.types.empty() && frame.types.size() != n) {
    throw Error("the frame has " + std::to_string(frame.types.size()) + " types for " + std::to_string(n) + " particles",
                where, "give one type per particle or none");
  }
  if (!std::isfinite(frame.time)) throw Error("the frame time is not finite", where, "check the time stamps of the input");
  if (frame.dimension() < 1) throw Error("the frame has no active axis", where, "mark the axes the data has (has_axis)");
  for (Axis a : frame.axes()) {
    const std::size_t d = index(a);
    if (!(std::isfinite(frame.box.lower[d]) && std::isfinite(frame.box.upper[d]) && frame.box.upper[d] > frame.box.lower[d])) {
      throw Error("the box is empty or not finite along " + std::string(name(a)) + " (" + format_number(frame.box.lower[d]) +
                      " to " + format_number(frame.box.upper[d]) + " m)",
                  where, "give the domain bounds of the data");
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!is_finite(frame.positions[i])) {
      throw Error("particle id " + std::to_string(frame.ids[i]) + " (row " + std::to_string(i) +
                      ") has a non-finite coordinate",
                  where, "remove or repair the frame; a diverged simulation writes NaN");
    }
  }
}

/// ids sorted, with the frame row of each; throws on duplicates.
std::pair<std::vector<std::int64_t>, std::vector<std::uint32_t>> sort_ids(const std::vector<std::int64_t>& ids,
                                                                          const std::string& where) {
  std::vector<std::uint32_t> order(ids.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return ids[a] < ids[b]; });
  std::vector<std::int64_t> sorted(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) sorted[i] = ids[order[i]];
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    if (sorted[i] == sorted[i - 1]) {
      throw Error("particle id " + std::to_string(sorted[i]) + " appears more than once", where,
                  "ids must be unique within a frame; check the dump (a merged or concatenated file?)");
    }
  }
  return {std::move(sorted), std::move(order)};
}

PointSet pack(const std::vector<Vec3>& positions, const std::vector<std::uint32_t>& active,
              const std::vector<std::size_t>& dims) {
  PointSet p;
  p.dimension = static_cast<int>(dims.size());
  p.coordinates.resize(active.size() * dims.size());
  const auto n = static_cast<std::ptrdiff_t>(active.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    for (std::size_t d = 0; d < dims.size(); ++d) p.coordinates[i * dims.size() + d] = positions[active[i]][dims[d]];
  }
  return p;
}

std::uint64_t cell_number(const Vec3& p, const Box& box, const std::array<int, 3>& cells) {
  std::uint64_t id = 0;
  for (std::size_t d = 0; d < 3; ++d) {
    long c = 0;
    if (cells[d] > 1) {
      const double f = (p[d] - box.lower[d]) / (box.upper[d] - box.lower[d]);
      c = std::clamp(static_cast<long>(std::floor(f * cells[d])), 0L, static_cast<long>(cells[d] - 1));
    }
    id = id * static_cast<std::uint64_t>(cells[d]) + static_cast<std::uint64_t>(c);
  }
  return id;
}

}  // namespace

void Analysis::State::choose_lacey_grid(const Snapshot& frame) {
  const AnalysisOptions& o = options;
  std::array<int, 3> cells{1, 1, 1};
  std::string how;
  if (o.lacey_cells) {
    for (std::size_t d : data_dims) cells[d] = (*o.lacey_cells)[d];
    how = "as given";
  } else if (o.lacey_cell_size) {
    for (std::size_t d : data_dims) {
      const double count = std::round(frame.box.length(static_cast<Axis>(d)) / *o.lacey_cell_size);
      cells[d] = static_cast<int>(std::clamp(count, 1.0, 1048576.0));
    }
    how = "from the cell size " + format_number(*o.lacey_cell_size) + " m";
  } else {
    // About 10 particles per occupied cell, cubic-ish cells: start from the box volume and
    // rescale the edge by the measured occupancy until the mean is within 10% of the target.
    constexpr double target = 10.0;
    const double n = static_cast<double>(frame.size());
    const double dim = static_cast<double>(data_dims.size());
    double volume = 1;
    for (std::size_t d : data_dims) volume *= frame.box.length(static_cast<Axis>(d));
    double edge = std::pow(volume * target / n, 1.0 / dim);
    double best_error = 1e300;
    std::vector<std::uint64_t> id(frame.size());
    for (int iteration = 0; iteration < 30; ++iteration) {
      std::array<int, 3> trial{1, 1, 1};
      for (std::size_t d : data_dims) {
        const double cells_d = frame.box.length(static_cast<Axis>(d)) / edge;
        trial[d] = static_cast<int>(std::clamp(std::lround(cells_d), 1L, 1L << 20));
      }
      for (std::size_t i = 0; i < frame.size(); ++i) id[i] = cell_number(frame.positions[i], frame.box, trial);
      std::sort(id.begin(), id.end());
      const auto occupied = static_cast<double>(std::unique(id.begin(), id.end()) - id.begin());
      const double mean = n / occupied;
      const double error = std::abs(std::log(mean / target));
      if (error < best_error) {
        best_error = error;
        cells = trial;
      }
      if (error < std::log(1.1)) break;
      edge *= std::pow(target / mean, 1.0 / dim);
    }
    how = "chosen for about 10 particles per occupied cell (no grid given)";
  }
  const double total = static_cast<double>(cells[0]) * cells[1] * cells[2];
  if (total > 0x1.0p55) {
    throw Error("the Lacey grid would have " + format_number(total) + " cells, more than can be numbered", "the reference frame",
                "give lacey_cells or a larger lacey_cell_size; a box much larger than the bed also causes this");
  }
  lacey_cells = cells;
  std::vector<std::uint64_t> id(frame.size());
  for (std::size_t i = 0; i < frame.size(); ++i) id[i] = cell_number(frame.positions[i], frame.box, cells);
  std::sort(id.begin(), id.end());
  const auto occupied = static_cast<std::size_t>(std::unique(id.begin(), id.end()) - id.begin());
  notes.push_back("lacey: grid " + std::to_string(cells[0]) + " x " + std::to_string(cells[1]) + " x " +
                  std::to_string(cells[2]) + " cells spanning the box, " + how + "; reference frame: " +
                  std::to_string(occupied) + " occupied cells, " +
                  format_number(static_cast<double>(frame.size()) / static_cast<double>(occupied)) +
                  " particles per occupied cell; variant " + std::string(name_of(lacey_variant_names, options.lacey_variant)));
}

void Analysis::State::set_reference(const Snapshot& frame, const std::string& where) {
  const AnalysisOptions& o = options;
  has_axis = frame.has_axis;
  for (Axis a : frame.axes()) data_dims.push_back(index(a));
  axes = o.axes.empty() ? frame.axes() : o.axes;
  for (Axis a : axes) {
    if (!frame.has_axis[index(a)]) {
      throw Error("axis " + std::string(name(a)) + " was asked for but the data has no " + std::string(name(a)) +
                      " coordinate", where, "analyse only the axes of the data");
    }
  }
  const std::size_t n = frame.size();
  if (n > std::numeric_limits<std::uint32_t>::max() - 1) {
    throw Error("more than 2^32 - 2 particles", where, "split the data", ErrorKind::runtime);
  }
  auto [sorted, order] = sort_ids(frame.ids, where);

  // Colourings.
  if (o.colouring == Colouring::median) {
    for (Axis a : axes) {
      const std::size_t d = index(a);
      std::vector<std::uint32_t> rank(n);
      std::iota(rank.begin(), rank.end(), 0u);
      // Lower half white: the exact half by (coordinate, id), so ties cannot unbalance it.
      const auto lower = [&](std::uint32_t i, std::uint32_t j) {
        const double ci = frame.positions[i][d], cj = frame.positions[j][d];
        return ci < cj || (ci == cj && frame.ids[i] < frame.ids[j]);
      };
      std::nth_element(rank.begin(), rank.begin() + static_cast<std::ptrdiff_t>(n / 2), rank.end(), lower);
      std::vector<std::uint8_t> colour(n, 1);
      for (std::size_t r = 0; r < n / 2; ++r) colour[rank[r]] = 0;
      black.push_back(std::move(colour));
      colouring_axis.emplace_back(name(a));
    }
  } else {
    if (frame.types.empty()) {
      throw Error("colouring by type, but the data has no particle types", where,
                  "use the median colouring or give a type column");
    }
    std::vector<int> distinct = frame.types;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    if (distinct.size() != 2) {
      std::string list;
      for (std::size_t i = 0; i < std::min<std::size_t>(distinct.size(), 8); ++i) list += (i ? ", " : "") + std::to_string(distinct[i]);
      throw Error("colouring by type needs exactly two particle types; the reference frame has " +
                      std::to_string(distinct.size()) + " (" + list + ")",
                  where, distinct.size() < 2 ? "a one-colour bed cannot be analysed by type; use the median colouring"
                                             : "map the types onto two groups before the analysis");
    }
    std::vector<std::uint8_t> colour(n);
    std::size_t white = 0;
    for (std::size_t i = 0; i < n; ++i) {
      colour[i] = frame.types[i] == distinct[0] ? 0 : 1;
      white += colour[i] == 0;
    }
    black.push_back(std::move(colour));
    colouring_axis.emplace_back("all");
    notes.push_back("colouring by type: type " + std::to_string(distinct[0]) + " white (" + std::to_string(white) +
                    " particles), type " + std::to_string(distinct[1]) + " black (" + std::to_string(n - white) + ")");
  }

  ids = frame.ids;
  sorted_ids = std::move(sorted);
  sorted_to_reference = std::move(order);
  reference_positions = frame.positions;
  alive.assign(n, 1);
  alive_count = n;

  // Neighbour-distance partners: each particle's nearest other particle in the reference frame.
  const bool need_partner = uses(o, Method::neighbour_distance);
  if (need_partner || uses(o, Method::nearest_neighbours)) {
    const std::size_t need = need_partner ? 2 : static_cast<std::size_t>(o.neighbours) + 1;
    if (n < need) {
      throw Error("the reference frame has " + std::to_string(n) + " particles; the neighbour methods need at least " +
                      std::to_string(need), where, "use more particles or fewer neighbours");
    }
  }
  std::vector<std::uint32_t> all(n);
  std::iota(all.begin(), all.end(), 0u);
  if (need_partner) {
    partner = k_nearest_neighbours(pack(frame.positions, all, data_dims), 1);
    const D0 d0 = o.d0;
    if (d0 != D0::measured) {
      if (frame.diameters.empty()) {
        throw Error("d0 = " + std::string(name_of(d0_names, d0)) + " needs particle diameters and the data has none", where,
                    "give diameters or use d0 = measured");
      }
      double sum = 0;
      for (double dp : frame.diameters) {
        if (!(std::isfinite(dp) && dp > 0)) {
          throw Error("a particle diameter is not positive and finite (" + format_number(dp) + " m)", where,
                      "repair the diameter column");
        }
        sum += dp;
      }
      const double dp = sum / static_cast<double>(n);
      const double per_axis = dp * (d0 == D0::paper ? paper_projected_contact_distance()
                                                    : isotropic_projected_contact_distance(static_cast<int>(data_dims.size())));
      d0_axis.fill(per_axis);
      d0_full = dp;
      notes.push_back("neighbour_distance: d0 = " + std::string(name_of(d0_names, d0)) + ", mean diameter d_p = " +
                      format_number(dp) + " m, d0 per axis = " + format_number(per_axis) + " m, full distance d0 = d_p");
    } else {
      std::array<double, 3> sum_axis{};
      double sum_full = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const Vec3 r = frame.positions[partner[i]] - frame.positions[i];
        double r2 = 0;
        for (std::size_t d : data_dims) {
          sum_axis[d] += std::abs(r[d]);
          r2 += r[d] * r[d];
        }
        sum_full += std::sqrt(r2);
      }
      std::string text = "neighbour_distance: d0 = measured (mean reference-frame partner distance):";
      for (std::size_t d : data_dims) {
        d0_axis[d] = sum_axis[d] / static_cast<double>(n);
        text += " " + std::string(name(static_cast<Axis>(d))) + " " + format_number(d0_axis[d]) + " m,";
      }
      d0_full = sum_full / static_cast<double>(n);
      notes.push_back(text + " full " + format_number(d0_full) + " m");
    }
  }
  if (uses(o, Method::lacey)) choose_lacey_grid(frame);

  // Curves, in the order of the options.
  const std::string d0_variant(name_of(d0_names, o.d0));
  const std::string lacey_variant(name_of(lacey_variant_names, o.lacey_variant));
  for (Method m : o.methods) {
    switch (m) {
      case Method::average_height:
      case Method::dispersion:
        for (Axis a : axes) curves.push_back({m, std::string(name(a)), {}, {}, {}});
        break;
      case Method::lacey:
      case Method::nearest_neighbours:
        for (const std::string& a : colouring_axis) {
          curves.push_back({m, a, m == Method::lacey ? lacey_variant : (o.normalise_by_colour_fraction ? "colour_fraction" : "paper"), {}, {}});
        }
        break;
      case Method::neighbour_distance:
        for (Axis a : axes) curves.push_back({m, std::string(name(a)), d0_variant, {}, {}});
        curves.push_back({m, "all", d0_variant, {}, {}});
        break;
      case Method::doucet:
        curves.push_back({m, "all", "1 - lambda_max/lambda_max(t0)", {}, {}});
        break;
    }
  }
}

void Analysis::State::compute(const Snapshot& frame, const std::vector<Vec3>& current,
                              const std::vector<std::uint32_t>& active, const std::vector<std::uint8_t>& active_alive,
                              bool is_reference, const std::string& where, std::vector<Pending>& out) {
  const AnalysisOptions& o = options;
  const std::size_t n = active.size();
  const auto nd = static_cast<double>(n);
  const std::size_t colourings = black.size();
  // Colours of the active particles.
  std::vector<std::vector<std::uint8_t>> colour(colourings, std::vector<std::uint8_t>(n));
  std::vector<std::size_t> black_count(colourings, 0);
  for (std::size_t c = 0; c < colourings; ++c) {
    std::size_t count = 0;  // an integer sum: the same for any thread count
#pragma omp parallel for schedule(static) reduction(+ : count)
    for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n); ++i) {
      colour[c][static_cast<std::size_t>(i)] = black[c][active[static_cast<std::size_t>(i)]];
      count += colour[c][static_cast<std::size_t>(i)];
    }
    black_count[c] = count;
  }
  const auto colouring_of = [&](Axis a) -> std::size_t {
    if (o.colouring == Colouring::type) return 0;
    return static_cast<std::size_t>(std::find(axes.begin(), axes.end(), a) - axes.begin());
  };
  const auto fail = [&](const Error& e, const std::string& method) -> Error {
    return Error(method + ": " + e.problem(), where, e.hint());
  };

  const bool nn = std::find(o.methods.begin(), o.methods.end(), Method::nearest_neighbours) != o.methods.end();
  if (nn && n <= static_cast<std::size_t>(o.neighbours)) {
    throw Error("nearest_neighbours: " + std::to_string(n) + " particles, fewer than neighbours + 1 = " +
                    std::to_string(o.neighbours + 1), where, "use fewer neighbours");
  }

  // The current frame's coordinates packed once for the methods that need them (k-NN, random pairs, Doucet).
  std::optional<PointSet> packed;
  const auto points_now = [&]() -> const PointSet& {
    if (!packed) packed = pack(current, active, data_dims);
    return *packed;
  };

  std::vector<Method> order;
  for (Method m : o.methods) {
    if (m != Method::nearest_neighbours) order.push_back(m);
  }
  if (nn) order.push_back(Method::nearest_neighbours);
  for (Method m : order) {
    switch (m) {
      case Method::average_height: {
        for (Axis a : axes) {
          const std::size_t d = index(a);
          std::vector<double> height(n);
          std::vector<std::uint8_t> white(n);
          const std::vector<std::uint8_t>& col = colour[colouring_of(a)];
#pragma omp parallel for schedule(static)
          for (std::ptrdiff_t ii = 0; ii < static_cast<std::ptrdiff_t>(n); ++ii) {
            const auto i = static_cast<std::size_t>(ii);
            height[i] = current[active[i]][d] - frame.box.lower[d];
            white[i] = col[i] ? 0 : 1;
          }
          try {
            out.push_back({curve_index(m, std::string(name(a))), average_height_index(height, white)});
          } catch (const Error& e) {
            throw fail(e, "average_height along " + std::string(name(a)));
          }
        }
        break;
      }
      case Method::lacey: {
        std::vector<std::uint64_t> cell(n);
#pragma omp parallel for schedule(static)
        for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n); ++i) {
          cell[static_cast<std::size_t>(i)] = cell_number(current[active[static_cast<std::size_t>(i)]], frame.box, lacey_cells);
        }
        std::vector<std::span<const std::uint8_t>> spans(colour.begin(), colour.end());
        const CellOccupancy occ = occupy_cells(cell, spans);
        for (std::size_t c = 0; c < colourings; ++c) {
          try {
            out.push_back({curve_index(m, colouring_axis[c]), lacey_from_occupancy(occ, c, o.min_per_cell, o.lacey_variant).index});
          } catch (const Error& e) {
            throw fail(e, "lacey (" + colouring_axis[c] + ")");
          }
        }
        break;
      }
      case Method::nearest_neighbours: {
        const auto k = static_cast<std::size_t>(o.neighbours);
        // Unlike neighbours per particle and colouring, from one search for all colourings.
        // All colourings of a particle as the bits of one byte: one random access per neighbour.
        BEDMIX_ASSERT(colourings <= 8);
        std::vector<std::uint8_t> bits(n, 0);
        for (std::size_t c = 0; c < colourings; ++c) {
          for (std::size_t i = 0; i < n; ++i) bits[i] = static_cast<std::uint8_t>(bits[i] | (colour[c][i] << c));
        }
        std::vector<std::uint8_t> unlike(n * colourings);
        NeighbourSearch(points_now()).for_each_k_nearest(o.neighbours, [&](std::size_t i, std::span<const std::uint32_t> nb) {
          std::array<unsigned, 8> count{};
          const unsigned mine = bits[i];
          for (std::uint32_t j : nb) {
            const unsigned differ = bits[j] ^ mine;
            for (std::size_t c = 0; c < colourings; ++c) count[c] += (differ >> c) & 1u;
          }
          for (std::size_t c = 0; c < colourings; ++c) unlike[i * colourings + c] = static_cast<std::uint8_t>(count[c]);
        });
        for (std::size_t c = 0; c < colourings; ++c) {
          std::uint64_t total = 0;  // an integer sum: the same for any thread count
          for (std::size_t i = 0; i < n; ++i) total += unlike[i * colourings + c];
          const double fraction = static_cast<double>(total) / (nd * static_cast<double>(k));
          double index_value = 2.0 * fraction;  // eq 22
          if (o.normalise_by_colour_fraction) {
            const double phi = static_cast<double>(black_count[c]) / nd;
            if (!(phi > 0 && phi < 1)) {
              throw Error("nearest_neighbours (" + colouring_axis[c] + "): only one colour is left", where,
                          "check the colouring");
            }
            index_value = fraction / (2.0 * phi * (1.0 - phi));
          }
          out.push_back({curve_index(m, colouring_axis[c]), index_value});
        }
        break;
      }
      case Method::neighbour_distance: {
        std::array<double, 3> partner_sum{};
        double partner_full = 0;
        std::size_t pairs = 0;
        for (std::size_t i = 0; i < n; ++i) {
          const std::uint32_t r = active[i];
          const std::uint32_t p = partner[r];
          if (!active_alive[p]) continue;
          const Vec3 dr = current[p] - current[r];
          double r2 = 0;
          for (std::size_t d : data_dims) {
            partner_sum[d] += std::abs(dr[d]);
            r2 += dr[d] * dr[d];
          }
          partner_full += std::sqrt(r2);
          ++pairs;
        }
        if (pairs == 0) {
          throw Error("neighbour_distance: no reference partner pair is left", where, "keep more particles in every frame");
        }
        const auto np = static_cast<double>(pairs);
        // Random-pair means: exact over all pairs per axis (sorting), sampled or exact for the full distance.
        std::vector<double> random_axis(axes.size());
        const auto na = static_cast<std::ptrdiff_t>(axes.size());
#pragma omp parallel for schedule(dynamic, 1)
        for (std::ptrdiff_t ai = 0; ai < na; ++ai) {
          const std::size_t d = index(axes[static_cast<std::size_t>(ai)]);
          std::vector<double> x(n);
          for (std::size_t i = 0; i < n; ++i) x[i] = current[active[i]][d];
          random_axis[static_cast<std::size_t>(ai)] = mean_abs_difference_all_pairs(x);
        }
        const PointSet& points = points_now();
        const double random_full = n < o.exact_random_pairs_below
                                       ? mean_distance_all_pairs(points.coordinates, points.dimension)
                                       : mean_distance_sampled_pairs(points.coordinates, points.dimension,
                                                                     o.random_pairs_per_particle, o.seed);
        const auto ratio = [&](double partner_mean, double random_mean, double d0, const std::string& axis) {
          if (!(random_mean - d0 > 0)) {
            throw Error("neighbour_distance (" + axis + "): the mean random-pair distance " + format_number(random_mean) +
                            " m does not exceed d0 = " + format_number(d0) + " m, so eq 23-24 is undefined",
                        where, "the particles are packed within about one diameter; use d0 = measured or check the units");
          }
          return (partner_mean - d0) / (random_mean - d0);  // eqs 23-24
        };
        for (std::size_t ai = 0; ai < axes.size(); ++ai) {
          const std::size_t d = index(axes[ai]);
          const std::string axis(name(axes[ai]));
          out.push_back({curve_index(m, axis), ratio(partner_sum[d] / np, random_axis[ai], d0_axis[d], axis)});
        }
        out.push_back({curve_index(m, "all"), ratio(partner_full / np, random_full, d0_full, "all")});
        break;
      }
      case Method::doucet: {
        try {
          const PointSet& now = points_now();
          const PointSet then = pack(reference_positions, active, data_dims);
          const double lambda = doucet_largest_eigenvalue(now.coordinates, then.coordinates, now.dimension);
          if (is_reference) doucet_reference = lambda;
          // With particles dropped (common_ids), normalise by the reference value over the same particles.
          const double lambda0 = n == ids.size() ? doucet_reference
                                                 : doucet_largest_eigenvalue(then.coordinates, then.coordinates, then.dimension);
          out.push_back({curve_index(m, "all"), 1.0 - lambda / lambda0});
        } catch (const Error& e) {
          throw fail(e, "doucet");
        }
        break;
      }
      case Method::dispersion: {
        if (is_reference) break;  // D needs t > t0
        const double dt = frame.time - reference_time;
        for (Axis a : axes) {
          const std::size_t d = index(a);
          double sum = 0;
          for (std::size_t i = 0; i < n; ++i) {
            const double dx = current[active[i]][d] - reference_positions[active[i]][d];
            sum += dx * dx;
          }
          out.push_back({curve_index(m, std::string(name(a))), sum / nd / (2.0 * dt)});
        }
        break;
      }
    }
  }
}

void Analysis::add(const Snapshot& frame) {
  State& s = *state_;
  const std::string where = frame_where(s.frames, frame.time);
  validate_frame(frame, where);
  const bool is_reference = s.frames == 0;
  if (!is_reference) {
    if (!(frame.time > s.last_time)) {
      throw Error("frame times must increase; this frame's time " + format_number(frame.time) +
                      " s is not after the previous " + format_number(s.last_time) + " s",
                  where, "sort the frames by time and remove duplicates");
    }
    if (frame.has_axis != s.has_axis) {
      throw Error("the frame's axes differ from the reference frame's", where, "give every frame the same coordinates");
    }
  }

  std::vector<Pending> pending;
  if (is_reference) {
    State fresh;
    fresh.options = s.options;
    fresh.set_reference(frame, where);  // on a copy, so that a rejected frame leaves no trace
    std::vector<std::uint32_t> active(frame.size());
    std::iota(active.begin(), active.end(), 0u);
    fresh.compute(frame, frame.positions, active, fresh.alive, true, where, pending);
    fresh.reference_time = frame.time;
    s = std::move(fresh);
  } else {
    const std::size_t nref = s.ids.size();
    // Same particles in the same order (the common case): the frame's positions as they are.
    const std::vector<Vec3>* current = &frame.positions;
    std::vector<Vec3> matched;
    std::vector<std::uint8_t> alive = s.alive;
    std::size_t dropped = 0, ignored = 0;
    if (frame.ids != s.ids) {
      current = &matched;
      auto [sorted, order] = sort_ids(frame.ids, where);
      matched.assign(nref, Vec3{});
      std::vector<std::uint8_t> present(nref, 0);
      std::size_t i = 0, j = 0;
      std::int64_t example_missing = 0, example_extra = 0;
      std::size_t missing = 0, extra = 0;
      while (i < s.sorted_ids.size() || j < sorted.size()) {
        if (j == sorted.size() || (i < s.sorted_ids.size() && s.sorted_ids[i] < sorted[j])) {
          if (missing++ == 0) example_missing = s.sorted_ids[i];
          ++i;
        } else if (i == s.sorted_ids.size() || sorted[j] < s.sorted_ids[i]) {
          if (extra++ == 0) example_extra = sorted[j];
          ++j;
        } else {
          const std::uint32_t r = s.sorted_to_reference[i];
          matched[r] = frame.positions[order[j]];
          present[r] = 1;
          ++i;
          ++j;
        }
      }
      if ((missing || extra) && !s.options.common_ids) {
        std::string what = "the particle ids differ from the reference frame's:";
        if (missing) what += " " + std::to_string(missing) + " reference ids missing (e.g. " + std::to_string(example_missing) + ")";
        if (extra) what += std::string(missing ? "," : "") + " " + std::to_string(extra) + " ids not in the reference frame (e.g. " + std::to_string(example_extra) + ")";
        throw Error(what, where,
                    "frames are matched by id; give the same particles in every frame, or set common_ids to analyse "
                    "only the particles present in every frame");
      }
      for (std::size_t r = 0; r < nref; ++r) {
        if (alive[r] && !present[r]) {
          alive[r] = 0;
          ++dropped;
        }
      }
      ignored = extra;
    }
    std::vector<std::uint32_t> active;
    active.reserve(nref);
    for (std::size_t r = 0; r < nref; ++r) {
      if (alive[r]) active.push_back(static_cast<std::uint32_t>(r));
    }
    if (active.empty()) {
      throw Error("no particle of the reference frame is present in this frame", where, "check the ids of the frames");
    }
    if (s.options.colouring == Colouring::type) {
      std::size_t b = 0;
      for (std::uint32_t r : active) b += s.black[0][r];
      if (b == 0 || b == active.size()) {
        throw Error("only one colour is left among the particles present in every frame", where,
                    "the analysis by type needs both types; check the ids");
      }
    }
    s.compute(frame, *current, active, alive, false, where, pending);
    if (dropped || ignored != s.last_ignored) {
      std::string text = where + ": ";
      if (dropped) {
        text += std::to_string(dropped) + " reference particles absent, dropped from here on (" +
                std::to_string(active.size()) + " of " + std::to_string(nref) + " remain)";
      }
      if (ignored != s.last_ignored) {
        text += std::string(dropped ? "; " : "") + std::to_string(ignored) + " ids not in the reference frame ignored";
      }
      s.notes.push_back(text);
    }
    s.alive = std::move(alive);
    s.alive_count = active.size();
    s.last_ignored = ignored;
  }
  for (const Pending& p : pending) {
    s.curves[p.curve].time.push_back(frame.time);
    s.curves[p.curve].index.push_back(p.value);
  }
  s.last_time = frame.time;
  ++s.frames;
}

}  // namespace bedmix::mixing

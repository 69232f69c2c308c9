#include "mixing/neighbours.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <nanoflann.hpp>

#include "core/error.hpp"

namespace bedmix::mixing {
namespace {

// "The k nearest" are the first k other points in the order (squared distance, index). Squared
// distances are summed axis by axis from 0 as (query - point)^2, as nanoflann's L2_Simple_Adaptor
// does; this file is compiled with -ffp-contract=off (src/mixing/CMakeLists.txt), so that GCC's
// default contraction into fused multiply-adds, which depends on inlining and vectorisation, does
// not make the grid, the tree and squared_distance() disagree by an ulp on near-ties.
inline bool before(double d2a, std::uint32_t ia, double d2b, std::uint32_t ib) {
  return d2a < d2b || (d2a == d2b && ia < ib);
}

// The k best candidates so far, sorted by (squared distance, index).
class Best {
 public:
  explicit Best(std::size_t k) : k_(k), d2_(k), index_(k) {}
  void clear() { count_ = 0; }
  bool full() const { return count_ == k_; }
  double worst() const { return d2_[k_ - 1]; }  // when full()
  void offer(double d2, std::uint32_t i) {
    if (count_ == k_) {
      if (!before(d2, i, d2_[k_ - 1], index_[k_ - 1])) return;
      --count_;
    }
    std::size_t j = count_;
    for (; j > 0 && before(d2, i, d2_[j - 1], index_[j - 1]); --j) {
      d2_[j] = d2_[j - 1];
      index_[j] = index_[j - 1];
    }
    d2_[j] = d2;
    index_[j] = i;
    ++count_;
  }
  std::span<const std::uint32_t> indices() const { return {index_.data(), count_}; }

 private:
  std::size_t k_, count_ = 0;
  std::vector<double> d2_;
  std::vector<std::uint32_t> index_;
};

struct Searcher {
  virtual ~Searcher() = default;
  virtual void for_each_k_nearest(int k, const NeighbourVisit& visit) const = 0;
};

// ---------------------------------------------------------------------------------------------
// Uniform cell grid (linked cells). Cells are cubes of edge h chosen for `target_per_cell` points
// per cell over the points' bounding box (an axis thinner than h gets one cell). Points are
// counting-sorted by cell (x fastest), so a row of cells along x is one contiguous range. A query
// first takes the 3^Dim block of cells around its own (gathered once per cell for all the cell's
// points), then adds shells of cells at Chebyshev distance s = 2, 3, ... until the k-th distance
// is below the distance from the point to the outside of the searched block: exact.
template <int Dim>
class GridSearch final : public Searcher {
 public:
  // About 3 points per cell and a first guess of 1.4 times the previous point's squared k-th
  // distance took the fewest instructions on uniform random data at solids fraction 0.6 (k = 12;
  // bench/results/mixing.md).
  static constexpr double target_per_cell = 3.0;
  static constexpr double guess_factor = 1.4;

  explicit GridSearch(const PointSet& points) : n_(points.size()) {
    const double* c = points.coordinates.data();
    std::array<double, Dim> hi{};
    for (int d = 0; d < Dim; ++d) {
      double l = c[d], u = c[d];  // min and max are exact: the same for any thread count
#pragma omp parallel for schedule(static) reduction(min : l) reduction(max : u)
      for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n_); ++i) {
        l = std::min(l, c[static_cast<std::size_t>(i) * Dim + static_cast<std::size_t>(d)]);
        u = std::max(u, c[static_cast<std::size_t>(i) * Dim + static_cast<std::size_t>(d)]);
      }
      lo_[d] = l;
      hi[d] = u;
    }
    choose_cells(hi);
    std::size_t cells = 1;
    for (int d = 0; d < Dim; ++d) {
      stride_[d] = cells;
      cells *= static_cast<std::size_t>(cells_[d]);
    }
    // Counting sort by cell (stable: within a cell, points keep their index order).
    std::vector<std::uint32_t> cell_of(n_);
    start_.assign(cells + 1, 0);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t ii = 0; ii < static_cast<std::ptrdiff_t>(n_); ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      std::size_t id = 0;
      for (int d = 0; d < Dim; ++d) id += static_cast<std::size_t>(coordinate(c[i * Dim + d], d)) * stride_[d];
      cell_of[i] = static_cast<std::uint32_t>(id);
    }
    for (std::size_t i = 0; i < n_; ++i) ++start_[cell_of[i] + 1];
    for (std::size_t k = 0; k < cells; ++k) start_[k + 1] += start_[k];
    std::vector<std::uint32_t> next(start_.begin(), start_.end() - 1);
    index_.resize(n_);
    for (int d = 0; d < Dim; ++d) sorted_[d].resize(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      const std::uint32_t p = next[cell_of[i]]++;
      index_[p] = static_cast<std::uint32_t>(i);
      for (int d = 0; d < Dim; ++d) sorted_[d][p] = c[i * Dim + d];
    }
    double seen = 0;  // sum over points of the population of their own cell
    for (std::size_t k = 0; k < cells; ++k) {
      const double m = start_[k + 1] - start_[k];
      seen += m * m;
    }
    mean_seen_occupancy_ = seen / static_cast<double>(n_);
  }

  /// The mean over points of the number of points in their cell: about target + 1 for uniform
  /// random data, much more for clustered data.
  double mean_seen_occupancy() const { return mean_seen_occupancy_; }

  void for_each_k_nearest(int k, const NeighbourVisit& visit) const override {
    const auto kk = static_cast<std::size_t>(k);
    const auto cells = static_cast<std::ptrdiff_t>(start_.size() - 1);
#pragma omp parallel
    {
      Best best(kk);
      std::array<std::vector<double>, Dim> block;
      std::vector<std::uint32_t> block_index;
      std::vector<double> d2;
      std::vector<std::uint32_t> near;
      double guess = std::numeric_limits<double>::max();
#pragma omp for schedule(dynamic, 64)
      for (std::ptrdiff_t cell = 0; cell < cells; ++cell) {
        const std::uint32_t first = start_[static_cast<std::size_t>(cell)];
        const std::uint32_t last = start_[static_cast<std::size_t>(cell) + 1];
        if (first == last) continue;
        std::array<int, Dim> cq{};
        {
          std::size_t rest = static_cast<std::size_t>(cell);
          for (int d = 0; d < Dim; ++d) {
            cq[d] = static_cast<int>(rest % static_cast<std::size_t>(cells_[d]));
            rest /= static_cast<std::size_t>(cells_[d]);
          }
        }
        // The 3^Dim block around the cell, once for all its points; `own` is where the cell starts in it.
        for (auto& b : block) b.clear();
        block_index.clear();
        std::size_t own = 0;
        for_each_row(cq, 1, [&](std::size_t row_first, std::size_t row_last, bool) {
          const std::uint32_t a = start_[row_first], e = start_[row_last + 1];
          if (row_first <= static_cast<std::size_t>(cell) && static_cast<std::size_t>(cell) <= row_last) {
            own = block_index.size() + (first - a);
          }
          for (int d = 0; d < Dim; ++d) block[d].insert(block[d].end(), sorted_[d].begin() + a, sorted_[d].begin() + e);
          block_index.insert(block_index.end(), index_.begin() + a, index_.begin() + e);
        });
        const std::size_t m = block_index.size();
        d2.resize(m);
        near.resize(m);
        for (std::uint32_t p = first; p < last; ++p) {
          std::array<double, Dim> q;
          for (int d = 0; d < Dim; ++d) q[d] = sorted_[d][p];
          squared_distances(q, block, m, d2.data());
          const std::size_t self = own + (p - first);
          d2[self] = std::numeric_limits<double>::infinity();
          // Usually the k-th distance is near the previous point's: the candidates within 1.4
          // times its square (selected branch-free) are few and, if at least k, hold the k
          // nearest of the block.
          std::size_t c = 0;
          for (std::size_t j = 0; j < m; ++j) {
            near[c] = static_cast<std::uint32_t>(j);
            c += d2[j] <= guess ? 1 : 0;
          }
          best.clear();
          if (c >= kk) {
            for (std::size_t t = 0; t < c; ++t) best.offer(d2[near[t]], block_index[near[t]]);
          } else {
            for (std::size_t j = 0; j < m; ++j) {
              if (j != self) best.offer(d2[j], block_index[j]);
            }
          }
          // Fewer than k others in the block (sparse data): whole shells until there are k.
          int s = 1;
          for (; !best.full(); ++s) scan_shell(q, cq, s + 1, best);
          // Then the cells beyond the searched block that may hold a point within the k-th distance.
          const double bound = outside_distance(q, cq, s);
          if (!(best.worst() < bound * bound) && bound != std::numeric_limits<double>::infinity()) {
            scan_sphere(q, cq, s, best);
          }
          guess = best.worst() * guess_factor;
          visit(index_[p], best.indices());
        }
      }
    }
  }

 private:
  static void squared_distances(const std::array<double, Dim>& q, const std::array<std::vector<double>, Dim>& block,
                                std::size_t m, double* __restrict out) {
    const double* __restrict x = block[0].data();
    const double* __restrict y = block[1].data();
    if constexpr (Dim == 2) {
      for (std::size_t j = 0; j < m; ++j) {
        const double tx = q[0] - x[j], ty = q[1] - y[j];
        out[j] = tx * tx + ty * ty;
      }
    } else {
      const double* __restrict z = block[2].data();
      for (std::size_t j = 0; j < m; ++j) {
        const double tx = q[0] - x[j], ty = q[1] - y[j], tz = q[2] - z[j];
        out[j] = tx * tx + ty * ty + tz * tz;
      }
    }
  }

  void choose_cells(const std::array<double, Dim>& hi) {
    std::array<double, Dim> extent{};
    std::array<bool, Dim> thin{};
    for (int d = 0; d < Dim; ++d) {
      extent[d] = hi[d] - lo_[d];
      thin[d] = !(extent[d] > 0);
    }
    const double n = static_cast<double>(n_);
    double h = 1;
    // An axis shorter than the cell edge gets one cell; the edge is then chosen over the others.
    for (int pass = 0; pass <= Dim; ++pass) {
      double volume = 1;
      int wide = 0;
      for (int d = 0; d < Dim; ++d) {
        if (!thin[d]) {
          volume *= extent[d];
          ++wide;
        }
      }
      if (wide == 0) break;
      h = std::pow(volume * target_per_cell / n, 1.0 / wide);
      bool changed = false;
      for (int d = 0; d < Dim; ++d) {
        if (!thin[d] && extent[d] < h) thin[d] = changed = true;
      }
      if (!changed) break;
    }
    if (!(h > 0 && std::isfinite(h))) h = 1;
    // Never more than about 2 cells per point (rounding up the counts of few cells, or extreme shapes).
    for (;;) {
      double total = 1;
      for (int d = 0; d < Dim; ++d) {
        cells_[d] = thin[d] ? 1 : static_cast<int>(std::min(std::ceil(extent[d] / h), 1e9));
        if (cells_[d] < 1) cells_[d] = 1;
        total *= cells_[d];
      }
      if (total <= 2.0 * n + 64.0) break;
      h *= 1.25;
    }
    h_ = h;
    inv_h_ = 1.0 / h;
  }

  int coordinate(double x, int d) const {
    if (cells_[d] == 1) return 0;
    const double u = (x - lo_[d]) * inv_h_;
    const int c = static_cast<int>(std::min(u, static_cast<double>(cells_[d] - 1)));
    return c;
  }

  // Distance from q to the outside of the block of cells within Chebyshev distance s of cq (in
  // the same rounding as the binning, less a margin of 1e-9 cell); infinity when the block
  // covers the whole grid.
  double outside_distance(const std::array<double, Dim>& q, const std::array<int, Dim>& cq, int s) const {
    double bound = std::numeric_limits<double>::infinity();
    for (int d = 0; d < Dim; ++d) {
      if (cells_[d] == 1) continue;
      const double u = (q[d] - lo_[d]) * inv_h_;
      if (cq[d] - s > 0) bound = std::min(bound, u - (cq[d] - s));
      if (cq[d] + s + 1 < cells_[d]) bound = std::min(bound, (cq[d] + s + 1) - u);
    }
    if (bound == std::numeric_limits<double>::infinity()) return bound;
    return std::max(0.0, bound - 1e-9) * h_;
  }

  // Calls row(first_cell, last_cell, on_face) for each row along x of cells within Chebyshev
  // distance s of cq (clipped to the grid); on_face: the row lies in the shell at distance s
  // along y or z, so all its cells are at distance s (otherwise only its two end cells are).
  template <class Row>
  void for_each_row(const std::array<int, Dim>& cq, int s, Row&& row) const {
    const int x0 = std::max(0, cq[0] - s), x1 = std::min(cells_[0] - 1, cq[0] + s);
    const auto emit = [&](std::size_t base, bool face) {
      row(base + static_cast<std::size_t>(x0), base + static_cast<std::size_t>(x1), face);
    };
    const int y0 = std::max(0, cq[1] - s), y1 = std::min(cells_[1] - 1, cq[1] + s);
    if constexpr (Dim == 2) {
      for (int y = y0; y <= y1; ++y) emit(static_cast<std::size_t>(y) * stride_[1], std::abs(y - cq[1]) == s);
    } else {
      const int z0 = std::max(0, cq[2] - s), z1 = std::min(cells_[2] - 1, cq[2] + s);
      for (int z = z0; z <= z1; ++z) {
        for (int y = y0; y <= y1; ++y) {
          emit(static_cast<std::size_t>(z) * stride_[2] + static_cast<std::size_t>(y) * stride_[1],
               std::abs(y - cq[1]) == s || std::abs(z - cq[2]) == s);
        }
      }
    }
  }

  void scan_cells(const std::array<double, Dim>& q, std::size_t first_cell, std::size_t last_cell, Best& best) const {
    for (std::uint32_t p = start_[first_cell], e = start_[last_cell + 1]; p < e; ++p) {
      double r = 0;
      for (int d = 0; d < Dim; ++d) {
        const double t = q[d] - sorted_[d][p];
        r += t * t;
      }
      best.offer(r, index_[p]);
    }
  }

  // Offers the points of every cell beyond the block of Chebyshev distance s around cq whose box
  // comes within the current k-th distance of q (best is full; that distance only shrinks, so
  // one pass over the cells within its initial value suffices). Distances in cell units, from
  // the same rounding as the binning, with a margin.
  void scan_sphere(const std::array<double, Dim>& q, const std::array<int, Dim>& cq, int s, Best& best) const {
    std::array<double, Dim> u{};
    for (int d = 0; d < Dim; ++d) u[d] = (q[d] - lo_[d]) * inv_h_;
    const double w = std::sqrt(best.worst()) * inv_h_ * (1.0 + 1e-12) + 1e-9;
    const auto gap = [&](int d, int c) {
      return cells_[d] == 1 ? 0.0 : std::max(0.0, std::max(c - u[d], u[d] - (c + 1)));
    };
    const auto range = [&](int d, double reach, int& c0, int& c1) {
      if (cells_[d] == 1) {
        c0 = c1 = 0;
        return;
      }
      const double top = cells_[d] - 1;
      c0 = static_cast<int>(std::clamp(std::floor(u[d] - reach), 0.0, top));
      c1 = static_cast<int>(std::clamp(std::floor(u[d] + reach), 0.0, top));
    };
    const auto row = [&](std::size_t base, double reach2, bool inner) {
      int x0 = 0, x1 = 0;
      range(0, std::sqrt(reach2), x0, x1);
      if (!inner) {
        scan_cells(q, base + static_cast<std::size_t>(x0), base + static_cast<std::size_t>(x1), best);
        return;
      }
      if (x0 <= cq[0] - s - 1) {
        scan_cells(q, base + static_cast<std::size_t>(x0), base + static_cast<std::size_t>(std::min(x1, cq[0] - s - 1)), best);
      }
      if (x1 >= cq[0] + s + 1) {
        scan_cells(q, base + static_cast<std::size_t>(std::max(x0, cq[0] + s + 1)), base + static_cast<std::size_t>(x1), best);
      }
    };
    const auto rows_in_plane = [&](std::size_t base, double reach2, bool inner_z) {
      int y0 = 0, y1 = 0;
      range(1, std::sqrt(reach2), y0, y1);
      for (int y = y0; y <= y1; ++y) {
        const double gy = gap(1, y);
        const double left = reach2 - gy * gy;
        if (left < 0) continue;
        row(base + static_cast<std::size_t>(y) * stride_[1], left, inner_z && std::abs(y - cq[1]) <= s);
      }
    };
    if constexpr (Dim == 2) {
      rows_in_plane(0, w * w, true);
    } else {
      int z0 = 0, z1 = 0;
      range(2, w, z0, z1);
      for (int z = z0; z <= z1; ++z) {
        const double gz = gap(2, z);
        const double left = w * w - gz * gz;
        if (left < 0) continue;
        rows_in_plane(static_cast<std::size_t>(z) * stride_[2], left, std::abs(z - cq[2]) <= s);
      }
    }
  }

  // Offers every point of the cells at Chebyshev distance exactly s from cq.
  void scan_shell(const std::array<double, Dim>& q, const std::array<int, Dim>& cq, int s, Best& best) const {
    for_each_row(cq, s, [&](std::size_t first_cell, std::size_t last_cell, bool face) {
      if (face) {
        scan_cells(q, first_cell, last_cell, best);
        return;
      }
      const std::size_t base = first_cell - static_cast<std::size_t>(std::max(0, cq[0] - s));
      if (cq[0] - s >= 0) {
        const std::size_t cell = base + static_cast<std::size_t>(cq[0] - s);
        scan_cells(q, cell, cell, best);
      }
      if (cq[0] + s < cells_[0]) {
        const std::size_t cell = base + static_cast<std::size_t>(cq[0] + s);
        scan_cells(q, cell, cell, best);
      }
    });
  }

  std::size_t n_;
  std::array<double, Dim> lo_{};
  double h_ = 1, inv_h_ = 1;
  std::array<int, Dim> cells_{};
  std::array<std::size_t, Dim> stride_{};
  std::vector<std::uint32_t> start_;                 // first sorted slot of each cell; size cells + 1
  std::array<std::vector<double>, Dim> sorted_;      // coordinates in cell order
  std::vector<std::uint32_t> index_;                 // point index of each sorted slot
  double mean_seen_occupancy_ = 0;
};

// ---------------------------------------------------------------------------------------------
// nanoflann k-d tree, for data the grid handles badly. nanoflann keeps the first of several
// points at the k-th distance that it happens to meet, so the order (distance, index) is restored
// here: k + 2 points are asked for (self and one more), and when the (k+1)-th other point is as far
// as the k-th, every point within that distance is collected and sorted.
template <int Dim>
struct PointSetAdaptor {
  const double* data;
  std::size_t count;
  std::size_t kdtree_get_point_count() const { return count; }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return data[i * Dim + d]; }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const { return false; }
};

template <int Dim>
class TreeSearch final : public Searcher {
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointSetAdaptor<Dim>>,
                                                   PointSetAdaptor<Dim>, Dim, std::uint32_t>;

 public:
  explicit TreeSearch(const PointSet& points)
      : points_(points),
        adaptor_{points.coordinates.data(), points.size()},
        tree_(Dim, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}

  void for_each_k_nearest(int k, const NeighbourVisit& visit) const override {
    // tree_.vAcc is the permutation of the points into leaf order: neighbouring queries then
    // touch the same tree nodes and the same coordinates.
    const std::vector<std::uint32_t>& order = tree_.vAcc;
    const auto n = static_cast<std::ptrdiff_t>(order.size());
    const auto kk = static_cast<std::size_t>(k);
    const std::size_t ask = std::min(kk + 2, points_.size());
#pragma omp parallel
    {
      std::vector<std::uint32_t> found(ask);
      std::vector<double> distance2(ask);
      std::vector<std::pair<double, std::uint32_t>> others;
      std::vector<std::pair<std::uint32_t, double>> within;
      std::vector<std::uint32_t> result(kk);
#pragma omp for schedule(dynamic, 1024)
      for (std::ptrdiff_t q = 0; q < n; ++q) {
        const std::uint32_t i = order[static_cast<std::size_t>(q)];
        const double* query = points_.coordinates.data() + static_cast<std::size_t>(i) * Dim;
        nanoflann::KNNResultSet<double, std::uint32_t> set(ask);
        set.init(found.data(), distance2.data());
        tree_.findNeighbors(set, query, nanoflann::SearchParams());
        others.clear();
        for (std::size_t j = 0; j < set.size(); ++j) {
          if (found[j] != i) others.emplace_back(distance2[j], found[j]);
        }
        std::sort(others.begin(), others.end());
        if (others.size() > kk && !(others[kk].first > others[kk - 1].first)) {
          // A tie at the k-th distance: everything within it, in the order (distance, index).
          within.clear();
          const double radius = std::nextafter(others[kk - 1].first, std::numeric_limits<double>::infinity());
          tree_.radiusSearch(query, radius, within, nanoflann::SearchParams(32, 0, false));
          others.clear();
          for (const auto& [j, r2] : within) {
            if (j != i) others.emplace_back(r2, j);
          }
          std::sort(others.begin(), others.end());
        }
        for (std::size_t j = 0; j < kk; ++j) result[j] = others[j].second;
        visit(static_cast<std::size_t>(i), std::span<const std::uint32_t>(result.data(), kk));
      }
    }
  }

 private:
  const PointSet& points_;
  PointSetAdaptor<Dim> adaptor_;
  Tree tree_;
};

// Above this mean population of a point's own cell (about 4 for uniform data) the data are
// strongly clustered and the k-d tree is used.
constexpr double clustered_occupancy = 24.0;

template <int Dim>
std::unique_ptr<Searcher> make_searcher(const PointSet& points, NeighbourSearch::Kind& kind) {
  if (kind != NeighbourSearch::Kind::kd_tree) {
    auto grid = std::make_unique<GridSearch<Dim>>(points);
    if (kind == NeighbourSearch::Kind::grid || grid->mean_seen_occupancy() <= clustered_occupancy) {
      kind = NeighbourSearch::Kind::grid;
      return grid;
    }
  }
  kind = NeighbourSearch::Kind::kd_tree;
  return std::make_unique<TreeSearch<Dim>>(points);
}

}  // namespace

double squared_distance(const double* a, const double* b, int dimension) {
  double r = 0;
  for (int d = 0; d < dimension; ++d) {
    const double t = a[d] - b[d];
    r += t * t;
  }
  return r;
}

struct NeighbourSearch::Impl {
  Kind kind;
  std::size_t size;
  std::unique_ptr<Searcher> searcher;
};

NeighbourSearch::NeighbourSearch(const PointSet& points, Kind kind) : impl_(std::make_unique<Impl>()) {
  if (points.dimension != 2 && points.dimension != 3) {
    throw Error("neighbour search in " + std::to_string(points.dimension) + " dimensions", "nearest neighbours",
                "give 2D or 3D points");
  }
  impl_->size = points.size();
  impl_->searcher = points.dimension == 2 ? make_searcher<2>(points, kind) : make_searcher<3>(points, kind);
  impl_->kind = kind;
}
NeighbourSearch::~NeighbourSearch() = default;

NeighbourSearch::Kind NeighbourSearch::kind() const { return impl_->kind; }

void NeighbourSearch::for_each_k_nearest(int k, const NeighbourVisit& visit) const {
  if (k < 1 || impl_->size <= static_cast<std::size_t>(k)) {
    throw Error(std::to_string(impl_->size) + " points, fewer than k + 1 = " + std::to_string(k + 1), "nearest neighbours",
                "use fewer neighbours");
  }
  impl_->searcher->for_each_k_nearest(k, visit);
}

std::vector<std::uint32_t> k_nearest_neighbours(const PointSet& points, int k, NeighbourSearch::Kind kind) {
  const auto kk = static_cast<std::size_t>(k);
  std::vector<std::uint32_t> table(points.size() * kk);
  NeighbourSearch(points, kind).for_each_k_nearest(k, [&](std::size_t i, std::span<const std::uint32_t> nb) {
    std::copy(nb.begin(), nb.end(), table.begin() + static_cast<std::ptrdiff_t>(i * kk));
  });
  return table;
}

}  // namespace bedmix::mixing

#include "dem/neighbour_list.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace bedmix::dem {

PeriodicImage::PeriodicImage(const Box& box, const std::array<bool, 3>& periodic) {
  length = box.extent();
  for (std::size_t a = 0; a < 3; ++a) inverse_length[a] = periodic[a] ? 1.0 / length[a] : 0.0;
}

void CellGrid::bin(std::span<const Vec3> x, const Box& box, double min_cell_size, int threads,
                   double cells_per_particle) {
  const Vec3 extent = box.extent();
  const double max_cells = cells_per_particle * static_cast<double>(x.size()) + 64.0;
  double size = min_cell_size;
  for (;;) {
    double total = 1.0;
    for (std::size_t a = 0; a < 3; ++a) total *= std::max(1.0, std::floor(extent[a] / size));
    if (total <= max_cells) break;
    size *= 1.25;
  }
  lower = box.lower;
  for (std::size_t a = 0; a < 3; ++a) {
    count[a] = std::max(1, static_cast<int>(std::floor(extent[a] / size)));
    inverse_size[a] = count[a] / extent[a];
  }
  const std::size_t n_cells = cells();
  start.assign(n_cells + 1, 0);
  cell_index_.resize(x.size());
  auto& cell_index = cell_index_;
#pragma omp parallel for schedule(static) num_threads(std::max(1, threads)) if (threads > 1)
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto c = cell_of(x[i]);
    cell_index[i] = static_cast<std::uint32_t>(c[0] + count[0] * (c[1] + count[1] * c[2]));
  }
  for (std::size_t i = 0; i < x.size(); ++i) ++start[cell_index[i] + 1];
  for (std::size_t c = 0; c < n_cells; ++c) start[c + 1] += start[c];
  particles.resize(x.size());
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < x.size(); ++i) particles[fill[cell_index[i]]++] = static_cast<std::uint32_t>(i);
}

std::array<int, 3> CellGrid::cell_of(const Vec3& p) const {
  std::array<int, 3> c{};
  for (std::size_t a = 0; a < 3; ++a) {
    const double f = std::floor((p[a] - lower[a]) * inverse_size[a]);
    // Particles pressed slightly into a wall, or not yet wrapped, go to the edge cell.
    c[a] = f < 0.0 ? 0 : (f >= count[a] ? count[a] - 1 : static_cast<int>(f));
  }
  return c;
}

void NeighbourList::build(std::span<const Vec3> x, std::span<const double> radius, double skin, const Box& box,
                          const std::array<bool, 3>& periodic, std::span<const std::uint32_t> old_to_new,
                          int threads) {
  const std::size_t n = x.size();
  double r_max = 0.0;
  for (double r : radius) r_max = std::max(r_max, r);
  // Cells as close to the pair reach as the budget of cells allows: the 27 cells around a particle
  // are its candidates, so cells 1.25x larger than the reach test twice as many pairs (a bed filling
  // a fifth of a tall box, as the paper's, needs about 4 cells per particle for the smallest size;
  // 8 allowed, 32 bytes of cell starts per particle). The pairs found do not depend on the cells.
  grid_.bin(x, box, 2.0 * r_max + skin, std::max(1, threads), 8.0);
  const PeriodicImage image(box, periodic);

  // Rows in parallel: each thread takes a contiguous block of particles, so the list is the same
  // whatever the number of threads. The old rows are kept (swapped, so that no buffer is given
  // back to the system and faulted in again at the next build) for the spring transfer.
  threads = std::max(1, threads);
  block_neighbours_.resize(static_cast<std::size_t>(threads));
  row_count_.resize(n);
  old_offsets_.swap(offsets_);
  old_neighbours_.swap(neighbours_);
  old_springs_.swap(springs_);
  const std::size_t old_n = old_offsets_.size() < 2 ? 0 : old_offsets_.size() - 1;
  // Same slots as at the last build: the spring of pair (i, j), i < j, moves from old row i to new
  // row i, a merge of two ascending rows done by the thread that owns the row.
  const bool merge_rows = old_to_new.empty() && old_n == n;
  offsets_.resize(n + 1);
  // Plain pointers for the candidate loop (the row writes could alias the vectors' members).
  const std::uint32_t* cell_start = grid_.start.data();
  const std::uint32_t* cell_particles = grid_.particles.data();
  const Vec3* xs = x.data();
  const double* rs = radius.data();
  const int nx = grid_.count[0], ny = grid_.count[1];
  const bool periodic_any = periodic[0] || periodic[1] || periodic[2];
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t begin = n * t / static_cast<std::size_t>(threads);
    const std::size_t end = n * (t + 1) / static_cast<std::size_t>(threads);
    // The thread's rows in a vector of its own while it works on them: the vectors' headers in
    // block_neighbours_ share a cache line, and resizing them in place (twice per row) bounced
    // that line between the cores (the rows took 1.33x less time on two threads than on one,
    // not 2x).
    std::vector<std::uint32_t> out;
    out.swap(block_neighbours_[t]);
    out.clear();
    out.reserve((end - begin) * 8);
    for (std::size_t i = begin; i < end; ++i) {
      const auto c = grid_.cell_of(x[i]);
      const std::size_t row_begin = out.size();
      // The distinct neighbour cells along each axis (all of them on a periodic axis of fewer
      // than three cells, so that no cell is visited twice).
      std::array<std::array<int, 3>, 3> around{};
      std::array<int, 3> around_count{};
      for (std::size_t a = 0; a < 3; ++a) {
        const int m = grid_.count[a];
        if (periodic[a] && m < 3) {
          for (int q = 0; q < m; ++q) around[a][static_cast<std::size_t>(around_count[a]++)] = q;
          continue;
        }
        for (int dq = -1; dq <= 1; ++dq) {
          int q = c[a] + dq;
          if (q < 0 || q >= m) {
            if (!periodic[a]) continue;
            q = (q + m) % m;
          }
          around[a][static_cast<std::size_t>(around_count[a]++)] = q;
        }
      }
      // The candidates j > i of the cells around, written branch-free into room made at the end of
      // the block's rows (kept when closer than the reach, the others overwritten). Cells are in
      // x-fastest order, so neighbours along x are consecutive cells whose particles are
      // consecutive in `cell_particles`: ranges that meet are merged (about 9 loops over ~5
      // candidates instead of 27 over ~2, whose exits the branch predictor misses; the distinct
      // cells do not overlap, so neither do the merged ranges).
      std::size_t candidates = 0;
      std::array<std::array<std::uint32_t, 2>, 27> ranges{};
      std::size_t range_count = 0;
      for (int iz = 0; iz < around_count[2]; ++iz)
        for (int iy = 0; iy < around_count[1]; ++iy)
          for (int ix = 0; ix < around_count[0]; ++ix) {
            const std::size_t cell = static_cast<std::size_t>(
                around[0][static_cast<std::size_t>(ix)] +
                nx * (around[1][static_cast<std::size_t>(iy)] + ny * around[2][static_cast<std::size_t>(iz)]));
            const std::uint32_t b = cell_start[cell], e = cell_start[cell + 1];
            candidates += e - b;
            if (range_count > 0 && ranges[range_count - 1][1] == b)
              ranges[range_count - 1][1] = e;
            else
              ranges[range_count++] = {b, e};
          }
      out.resize(row_begin + candidates);
      std::uint32_t* __restrict row = out.data() + row_begin;
      std::size_t kept = 0;
      const Vec3 xi = xs[i];
      const double ri = rs[i];
      for (std::size_t q = 0; q < range_count; ++q) {
        for (std::uint32_t k = ranges[q][0]; k < ranges[q][1]; ++k) {
          const std::uint32_t j = cell_particles[k];
          const Vec3 d = periodic_any ? image(xs[j] - xi) : xs[j] - xi;
          const double reach = ri + rs[j] + skin;
          row[kept] = j;
          kept += static_cast<std::size_t>(j > i) & static_cast<std::size_t>(norm2(d) < reach * reach);
        }
      }
      out.resize(row_begin + kept);
      // Ascending j within a row: the order of summation does not depend on the cell layout.
      // (Insertion sort: rows hold a handful of entries, for which std::sort's set-up costs more.)
      for (std::size_t a = 1; a < kept; ++a) {
        const std::uint32_t key = row[a];
        std::size_t b = a;
        for (; b > 0 && row[b - 1] > key; --b) row[b] = row[b - 1];
        row[b] = key;
      }
      row_count_[i] = static_cast<std::uint32_t>(out.size() - row_begin);
    }
#pragma omp barrier
#pragma omp single
    {
      offsets_[0] = 0;
      for (std::size_t i = 0; i < n; ++i) offsets_[i + 1] = offsets_[i] + row_count_[i];
      neighbours_.resize(offsets_[n]);
      springs_.resize(offsets_[n]);
    }  // implicit barrier
    std::copy(out.begin(), out.end(), neighbours_.begin() + offsets_[begin]);
    if (merge_rows) {
      for (std::size_t i = begin; i < end; ++i) {
        std::uint32_t q = old_offsets_[i];
        const std::uint32_t q_end = old_offsets_[i + 1];
        for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) {
          const std::uint32_t j = neighbours_[k];
          while (q < q_end && old_neighbours_[q] < j) ++q;
          springs_[k] = q < q_end && old_neighbours_[q] == j ? old_springs_[q] : Vec3{};
        }
      }
    } else {
      std::fill(springs_.begin() + offsets_[begin], springs_.begin() + offsets_[end], Vec3{});
    }
    block_neighbours_[t].swap(out);  // (its memory kept for the next build)
  }
  if (merge_rows || old_n == 0) return;

  // Slots reordered: collect the springs of touching pairs under their new lower slot (a spring
  // changes sign when the roles of i and j swap), then look each new pair up in its short bucket.
  const auto map = [&](std::uint32_t s) { return old_to_new.empty() ? s : old_to_new[s]; };
  struct Carried {
    std::uint32_t j;
    Vec3 spring;
  };
  std::vector<std::uint32_t> bucket_start(n + 1, 0);
  for (std::size_t i = 0; i < old_n; ++i) {
    for (std::uint32_t k = old_offsets_[i]; k < old_offsets_[i + 1]; ++k) {
      if (old_springs_[k] == Vec3{}) continue;
      const std::uint32_t a = map(static_cast<std::uint32_t>(i));
      const std::uint32_t b = map(old_neighbours_[k]);
      ++bucket_start[std::min(a, b) + 1];
    }
  }
  for (std::size_t i = 0; i < n; ++i) bucket_start[i + 1] += bucket_start[i];
  std::vector<Carried> carried(bucket_start[n]);
  std::vector<std::uint32_t> fill(bucket_start.begin(), bucket_start.end() - 1);
  for (std::size_t i = 0; i < old_n; ++i) {
    for (std::uint32_t k = old_offsets_[i]; k < old_offsets_[i + 1]; ++k) {
      if (old_springs_[k] == Vec3{}) continue;
      const std::uint32_t a = map(static_cast<std::uint32_t>(i));
      const std::uint32_t b = map(old_neighbours_[k]);
      if (a < b) carried[fill[a]++] = {b, old_springs_[k]};
      else carried[fill[b]++] = {a, -old_springs_[k]};
    }
  }
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t c = bucket_start[i]; c < bucket_start[i + 1]; ++c) {
      for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) {
        if (neighbours_[k] == carried[c].j) {
          springs_[k] = carried[c].spring;
          break;
        }
      }
    }
  }
}

std::size_t NeighbourList::bytes() const {
  std::size_t b = (offsets_.capacity() + old_offsets_.capacity() + neighbours_.capacity() +
                   old_neighbours_.capacity() + row_count_.capacity() + grid_.start.capacity() +
                   grid_.particles.capacity() + grid_.cell_index_.capacity()) * sizeof(std::uint32_t) +
                  (springs_.capacity() + old_springs_.capacity()) * sizeof(Vec3);
  for (const auto& block : block_neighbours_) b += block.capacity() * sizeof(std::uint32_t);
  return b;
}

}  // namespace bedmix::dem

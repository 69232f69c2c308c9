#include "tfm/checkpoint.hpp"

#include <fmt/format.h>

#include <array>
#include <cstring>

#include "core/binary_io.hpp"
#include "core/error.hpp"

namespace bedmix::tfm {
namespace {

constexpr std::array<char, 16> magic{'B', 'E', 'D', 'M', 'I', 'X', '-', 'T', 'F', 'M', '-', 'C', 'K', 'P', 'T', '\n'};
constexpr std::array<char, 8> end_mark{'E', 'N', 'D', '-', 'C', 'K', 'P', 'T'};

using binary::damaged;
using binary::get;
using binary::get_vector;
using binary::put;
using binary::put_vector;

std::array<std::size_t, 3> face_counts(const fluid::Grid& grid) {
  std::array<std::size_t, 3> f{};
  for (int a = 0; a < 3; ++a) {
    if (!grid.is_active(a)) continue;
    std::size_t n = 1;
    for (int b = 0; b < 3; ++b) n *= static_cast<std::size_t>(grid.count(b) + (a == b ? 1 : 0));
    f[static_cast<std::size_t>(a)] = n;
  }
  return f;
}

// The arrays of a TwoFluidState, in the order they are stored.
void put_state(std::ostream& out, const TwoFluidState& s) {
  put(out, s.time);
  put_vector(out, s.solids_fraction);
  put_vector(out, s.pressure);
  put_vector(out, s.granular_temperature);
  for (std::size_t a = 0; a < 3; ++a) put_vector(out, s.gas_velocity[a]);
  for (std::size_t a = 0; a < 3; ++a) put_vector(out, s.solids_velocity[a]);
}
TwoFluidState get_state(std::istream& in, const fluid::Grid& grid, const std::string& where) {
  const std::size_t cells = grid.cell_count();
  const auto faces = face_counts(grid);
  TwoFluidState s;
  s.time = get<double>(in, where, "the time");
  s.solids_fraction = get_vector<double>(in, where, "solids fraction", cells);
  s.pressure = get_vector<double>(in, where, "gas pressure", cells);
  s.granular_temperature = get_vector<double>(in, where, "granular temperature", cells);
  for (std::size_t a = 0; a < 3; ++a) s.gas_velocity[a] = get_vector<double>(in, where, "gas velocity", faces[a]);
  for (std::size_t a = 0; a < 3; ++a) s.solids_velocity[a] = get_vector<double>(in, where, "solids velocity", faces[a]);
  return s;
}

}  // namespace

void write_checkpoint_header_and_state(std::ostream& out, const fluid::Grid& grid, const TfmLoopState& loop) {
  out.write(magic.data(), magic.size());
  put(out, checkpoint_version);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(grid.dimension));
  put<std::uint64_t>(out, grid.cell_count());
  for (std::size_t f : face_counts(grid)) put<std::uint64_t>(out, f);
  put_state(out, loop.state);
  put_state(out, loop.at_tracer_start);
  put_vector(out, loop.tracers.ids);
  put_vector(out, loop.tracers.positions);
  put(out, loop.tracer_time);
  put<std::int64_t>(out, loop.since_tracers);
  put(out, loop.next_sample);
  put(out, loop.next_snapshot);
  put(out, loop.next_checkpoint);
  put(out, loop.step_control.time_step);
  put<std::int64_t>(out, loop.step_control.successes);
  for (std::size_t v : {loop.steps, loop.outer_iterations, loop.retries}) put<std::uint64_t>(out, v);
  put(out, loop.initial_solids_volume);
  put<std::uint64_t>(out, loop.samples.size());
  for (const TfmSample& s : loop.samples) {
    put(out, s.time);
    put(out, s.pressure_drop);
    put(out, s.bed_height);
    put(out, s.solids_volume);
    put<std::int64_t>(out, s.outer_iterations);
    put(out, s.time_step);
  }
}

TfmLoopState read_checkpoint_header_and_state(std::istream& in, const fluid::Grid& grid, const std::string& where) {
  std::array<char, 16> head{};
  in.read(head.data(), head.size());
  if (!in || head != magic)
    throw Error("not a two-fluid checkpoint of bedmix", where, "give the results folder of a model = \"tfm\" run");
  const auto version = get<std::uint32_t>(in, where, "the header");
  if (version != checkpoint_version)
    throw Error(fmt::format("checkpoint version {}, this bedmix reads version {}", version, checkpoint_version), where,
                "finish the run with the bedmix that started it, or run the case again");
  const auto dimension = get<std::uint32_t>(in, where, "the header");
  const auto cells = get<std::uint64_t>(in, where, "the header");
  std::array<std::uint64_t, 3> faces{};
  for (auto& f : faces) f = get<std::uint64_t>(in, where, "the header");
  const auto want = face_counts(grid);
  if (dimension != static_cast<std::uint32_t>(grid.dimension) || cells != grid.cell_count() || faces[0] != want[0] ||
      faces[1] != want[1] || faces[2] != want[2])
    throw Error(fmt::format("the checkpoint is of a {}D grid of {} cells, the case's is {}D with {}", dimension, cells,
                            grid.dimension, grid.cell_count()),
                where, "resume with the case the run was started with (the folder's case.toml)");
  TfmLoopState loop;
  loop.state = get_state(in, grid, where);
  loop.at_tracer_start = get_state(in, grid, where);
  loop.tracers.ids = get_vector<std::int64_t>(in, where, "tracer ids");
  loop.tracers.positions = get_vector<Vec3>(in, where, "tracer positions", loop.tracers.ids.size());
  loop.tracer_time = get<double>(in, where, "the loop counters");
  loop.since_tracers = static_cast<int>(get<std::int64_t>(in, where, "the loop counters"));
  loop.next_sample = get<double>(in, where, "the loop counters");
  loop.next_snapshot = get<double>(in, where, "the loop counters");
  loop.next_checkpoint = get<double>(in, where, "the loop counters");
  loop.step_control.time_step = get<double>(in, where, "the loop counters");
  loop.step_control.successes = static_cast<int>(get<std::int64_t>(in, where, "the loop counters"));
  loop.steps = static_cast<std::size_t>(get<std::uint64_t>(in, where, "the loop counters"));
  loop.outer_iterations = static_cast<std::size_t>(get<std::uint64_t>(in, where, "the loop counters"));
  loop.retries = static_cast<std::size_t>(get<std::uint64_t>(in, where, "the loop counters"));
  loop.initial_solids_volume = get<double>(in, where, "the loop counters");
  const auto samples = get<std::uint64_t>(in, where, "the time series");
  if (samples > (std::uint64_t{1} << 32)) damaged(where, "the time series claims too many samples");
  for (std::uint64_t k = 0; k < samples; ++k) {
    TfmSample s;
    s.time = get<double>(in, where, "the time series");
    s.pressure_drop = get<double>(in, where, "the time series");
    s.bed_height = get<double>(in, where, "the time series");
    s.solids_volume = get<double>(in, where, "the time series");
    s.outer_iterations = static_cast<int>(get<std::int64_t>(in, where, "the time series"));
    s.time_step = get<double>(in, where, "the time series");
    loop.samples.push_back(s);
  }
  return loop;
}

void write_numbers(std::ostream& out, const std::vector<double>& values) { put_vector(out, values); }
std::vector<double> read_numbers(std::istream& in, const std::string& where) {
  return get_vector<double>(in, where, "the run's counters");
}
void write_end_mark(std::ostream& out) { out.write(end_mark.data(), end_mark.size()); }
void read_end_mark(std::istream& in, const std::string& where) {
  std::array<char, 8> e{};
  in.read(e.data(), e.size());
  if (!in || e != end_mark) damaged(where, "the end mark is missing");
}

}  // namespace bedmix::tfm

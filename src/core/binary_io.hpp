#pragma once
// Raw binary values and arrays for checkpoints (same machine, same build: no byte-order or
// version translation), shared by every checkpoint of bedmix (DEM, gas solver, CFD-DEM, TFM).
// Readers throw an input Error naming `where` and what was being read when the data end early, a
// length is not the one expected, or a length is absurd (a damaged file must not ask for
// terabytes). A results folder holds one checkpoint (replaced atomically), so a damaged one means
// running the case again.
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"

namespace bedmix::binary {

/// Any length is accepted (get_vector's `expected`).
inline constexpr std::uint64_t any_length = ~std::uint64_t{0};
/// More values than this in one array means the file is damaged (2^36 doubles = 512 GiB).
inline constexpr std::uint64_t max_length = std::uint64_t{1} << 36;

/// The error for a checkpoint that ends early or holds nonsense.
[[noreturn]] inline void damaged(const std::string& where, std::string_view what) {
  throw Error("the checkpoint is truncated or damaged: " + std::string(what), where,
              "delete the folder's checkpoint/ and run the case again from the start");
}

template <class T>
void put(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof value);
}

/// One value; `what` names it in the error ("the time", "the loop counters").
template <class T>
T get(std::istream& in, const std::string& where, std::string_view what) {
  T value{};
  in.read(reinterpret_cast<char*>(&value), sizeof value);
  if (!in) damaged(where, "it ends inside " + std::string(what));
  return value;
}
template <class T>
void get(std::istream& in, T& value, const std::string& where, std::string_view what = "a value") {
  value = get<T>(in, where, what);
}

/// The length (64 bits), then the values.
template <class T>
void put_vector(std::ostream& out, const std::vector<T>& values) {
  put(out, static_cast<std::uint64_t>(values.size()));
  out.write(reinterpret_cast<const char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(T)));
}

/// Reads what put_vector wrote into `values`; its length must be `expected` (any_length: any; 0
/// also if `may_be_empty`).
template <class T>
void get_vector(std::istream& in, std::vector<T>& values, std::uint64_t expected, const std::string& where,
                bool may_be_empty = false, std::string_view what = "an array") {
  const auto size = get<std::uint64_t>(in, where, what);
  if (expected != any_length && size != expected && !(may_be_empty && size == 0))
    throw Error("the checkpoint's " + std::string(what) + " has " + std::to_string(size) + " values where the case needs " +
                    std::to_string(expected),
                where, "resume with the case the run was started with (the folder's case.toml)");
  if (size > max_length) damaged(where, std::string(what) + " claims " + std::to_string(size) + " values");
  values.resize(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(values.data()), static_cast<std::streamsize>(size * sizeof(T)));
  if (!in) damaged(where, "it ends inside " + std::string(what));
}
/// The same, returning the values.
template <class T>
std::vector<T> get_vector(std::istream& in, const std::string& where, std::string_view what,
                          std::uint64_t expected = any_length) {
  std::vector<T> values;
  get_vector(in, values, expected, where, false, what);
  return values;
}

}  // namespace bedmix::binary

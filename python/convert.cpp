#include "convert.hpp"

#include <pybind11/stl.h>

#include <cstdint>

#include "core/error.hpp"
#include "core/strings.hpp"

namespace bedmix::python {

template <class T>
py::array_t<T, py::array::c_style> checked_array(py::handle obj, std::string_view what, Kind kind) {
  const py::array a = py::array::ensure(obj);
  if (!a) throw py::type_error(std::string(what) + " must be an array (numpy or a nested list of numbers)");
  const char k = a.dtype().kind();
  const bool integer = k == 'i' || k == 'u';
  const bool ok = kind == Kind::floating ? k == 'f'
                  : kind == Kind::real   ? k == 'f' || integer
                  : kind == Kind::integer ? integer
                                          : integer || k == 'b';
  if (!ok) {
    const char* want = kind == Kind::floating ? "floating-point (float64)" : kind == Kind::real ? "real-number" : "integer";
    throw py::type_error(std::string(what) + " must be a " + want + " array, not dtype " + std::string(py::str(a.dtype())) +
                         (kind == Kind::floating ? "; convert with .astype(float)" : ""));
  }
  // forcecast: float32 -> float64, int32 -> int64; no copy when dtype and layout already match.
  return py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
}

template py::array_t<double, py::array::c_style> checked_array<double>(py::handle, std::string_view, Kind);
template py::array_t<std::int64_t, py::array::c_style> checked_array<std::int64_t>(py::handle, std::string_view, Kind);
template py::array_t<int, py::array::c_style> checked_array<int>(py::handle, std::string_view, Kind);

std::optional<std::vector<std::string>> Options::names(const char* name) {
  known_.insert(name);
  if (!kwargs_.contains(name) || kwargs_[name].is_none()) return std::nullopt;
  py::handle v = kwargs_[name];
  if (py::isinstance<py::str>(v)) return std::vector<std::string>{v.cast<std::string>()};
  try {
    return v.cast<std::vector<std::string>>();
  } catch (const py::cast_error&) {
    throw py::type_error(where_ + ": option " + name + " must be a name or a sequence of names, not " +
                         std::string(py::repr(v)));
  }
}

void Options::finish() const {
  std::vector<std::string_view> valid(known_.begin(), known_.end());
  for (auto item : kwargs_) {
    const std::string key = py::str(item.first);
    if (!known_.contains(key)) {
      throw Error("unknown option '" + key + "'", where_, suggestion(key, valid));
    }
  }
}

}  // namespace bedmix::python

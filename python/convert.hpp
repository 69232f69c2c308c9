#pragma once
// What every part of the Python module shares: numpy views on bedmix's own arrays (no copy), the
// checked conversion of numpy input, and keyword options read by name with bedmix's "did you
// mean" answer for a misspelt one.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace bedmix::python {

namespace py = pybind11;

/// A read-only numpy view of `data` with `shape` and byte `strides`, kept alive by `owner` (the
/// Python object that holds the C++ storage). Read-only because the owner's invariants (finite
/// positions, one row per id) were checked when it was made.
template <class T>
py::array readonly_view(const T* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides, py::handle owner) {
  py::array a(py::dtype::of<T>(), std::move(shape), std::move(strides), data, owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

template <class T>
py::array readonly_view(const std::vector<T>& v, py::handle owner) {
  return readonly_view(v.data(), {static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(T))}, owner);
}

/// The kinds of numbers an input array may hold.
enum class Kind {
  floating,         ///< positions, diameters, times: an integer array there is more likely a mistake
  real,             ///< floating or integer (a box given as [[0, 0, 0], [1, 1, 2]])
  integer,          ///< ids
  integer_or_bool,  ///< types, colours
};

/// `obj` as a C-contiguous numpy array of T: no copy when it already is one, a converted copy when
/// only its dtype or layout differs (float32 -> float64). A dtype of the wrong kind (integers for
/// positions, floats for ids) is a TypeError naming `what`.
template <class T>
py::array_t<T, py::array::c_style> checked_array(py::handle obj, std::string_view what, Kind kind);

/// Keyword options read by name; finish() rejects the ones nobody asked for, with the nearest
/// valid name (as bedmix answers a misspelt case-file key).
class Options {
 public:
  Options(py::kwargs kwargs, std::string where) : kwargs_(std::move(kwargs)), where_(std::move(where)) {}

  /// The option `name` converted to T, or nullopt when it was not given (or given as None).
  template <class T>
  std::optional<T> get(const char* name) {
    known_.insert(name);
    if (!kwargs_.contains(name)) return std::nullopt;
    py::handle v = kwargs_[name];
    if (v.is_none()) return std::nullopt;
    try {
      return v.cast<T>();
    } catch (const py::cast_error&) {
      throw py::type_error(where_ + ": option " + name + " = " + std::string(py::repr(v)) + " has the wrong type (" +
                           std::string(py::str(v.get_type().attr("__name__"))) + ")");
    }
  }
  /// A name, or a sequence of names, as a list ("lacey" -> ["lacey"]; "xz" is not split).
  std::optional<std::vector<std::string>> names(const char* name);

  void finish() const;
  const std::string& where() const { return where_; }

 private:
  py::kwargs kwargs_;
  std::string where_;
  std::set<std::string, std::less<>> known_;
};

}  // namespace bedmix::python

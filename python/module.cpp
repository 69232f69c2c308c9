// The bedmix Python module: the libraries the CLI uses (src/io, src/mixing, src/sim) bound with
// pybind11, and bedmix::Error translated into Python exceptions that keep its message, its place
// and its hint. See docs/python.md.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "core/error.hpp"

namespace bedmix::python {
namespace {

/// Python exception classes, created once when the module is imported.
struct ErrorClasses {
  py::object base, input, diverged, runtime;
};

ErrorClasses& error_classes() {
  static ErrorClasses classes;  // lives as long as the interpreter keeps the module
  return classes;
}

py::object make_class(py::module_& m, const char* name, py::tuple bases, const char* doc) {
  py::dict attrs;
  attrs["__doc__"] = doc;
  attrs["__module__"] = "bedmix";
  py::object cls = py::reinterpret_borrow<py::object>(reinterpret_cast<PyObject*>(&PyType_Type))(name, bases, attrs);
  m.attr(name) = cls;
  return cls;
}

void raise(const Error& e) {
  const ErrorClasses& c = error_classes();
  const py::object& cls = e.kind() == ErrorKind::input ? c.input : e.kind() == ErrorKind::diverged ? c.diverged : c.runtime;
  py::object exc = cls(e.what());
  exc.attr("problem") = e.problem();
  exc.attr("where") = e.where();
  exc.attr("hint") = e.hint();
  exc.attr("kind") = e.kind() == ErrorKind::input ? "input" : e.kind() == ErrorKind::diverged ? "diverged" : "runtime";
  PyErr_SetObject(cls.ptr(), exc.ptr());
}

}  // namespace
}  // namespace bedmix::python

PYBIND11_MODULE(bedmix, m) {
  using namespace bedmix::python;
  m.doc() = R"(bedmix: solids mixing in fluidized beds, from Python.

The same code as the bedmix command line: read particle frames (LAMMPS/LIGGGHTS dumps, CSV, VTK),
compute the paper's mixing indices per axis, stream a series into an analysis, fit mixing times,
run a case. numpy arrays in and out. See docs/python.md.)";
  m.attr("__version__") = BEDMIX_VERSION;

  ErrorClasses& c = error_classes();
  c.base = make_class(m, "Error", py::make_tuple(py::reinterpret_borrow<py::object>(PyExc_Exception)),
                      "A bedmix error: str() is the full message; .problem, .where (file:line, frame, key), .hint "
                      "(what to do) and .kind ('input', 'diverged' or 'runtime') its parts.");
  c.input = make_class(m, "InputError", py::make_tuple(c.base, py::reinterpret_borrow<py::object>(PyExc_ValueError)),
                       "Bad input: a data file, a case file, an option or an array (exit code 2 in the CLI).");
  c.diverged = make_class(m, "DivergedError", py::make_tuple(c.base, py::reinterpret_borrow<py::object>(PyExc_ArithmeticError)),
                          "A simulation lost stability or produced non-finite values (exit code 3 in the CLI).");
  c.runtime = make_class(m, "RunError", py::make_tuple(c.base, py::reinterpret_borrow<py::object>(PyExc_RuntimeError)),
                         "Anything else that stops a run: I/O failure, resources (exit code 1 in the CLI).");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const bedmix::Error& e) {
      raise(e);
    }
  });

  bind_frames(m);
  bind_analysis(m);
  bind_run(m);
}

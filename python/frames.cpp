// bedmix.Frame (one mixing::Snapshot), bedmix.FrameReader and read_frames (the io frame readers).
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numeric>
#include <type_traits>

#include "bindings.hpp"
#include "core/error.hpp"

namespace bedmix::python {
namespace {

// Positions are handed to numpy as an (N, 3) array over the Vec3s themselves.
static_assert(std::is_standard_layout_v<Vec3> && sizeof(Vec3) == 3 * sizeof(double) && offsetof(Vec3, y) == sizeof(double) &&
              offsetof(Vec3, z) == 2 * sizeof(double));

const char* const where_frame = "bedmix.Frame";

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

void expect_rows(const py::array& a, const char* what, py::ssize_t n) {
  if (a.ndim() != 1 || a.shape(0) != n) {
    throw Error(std::string(what) + " has shape " + shape_text(a) + " but the frame has " + std::to_string(n) + " particles",
                where_frame, "give one value per particle, shape (" + std::to_string(n) + ",)");
  }
}

}  // namespace

std::vector<std::filesystem::path> paths_of(py::handle files) {
  const py::object fspath = py::module_::import("os").attr("fspath");
  std::vector<std::filesystem::path> out;
  if (py::isinstance<py::str>(files) || py::hasattr(files, "__fspath__")) {
    out.emplace_back(fspath(files).cast<std::string>());
    return out;
  }
  try {
    for (py::handle f : py::iter(files)) out.emplace_back(fspath(f).cast<std::string>());
  } catch (const py::error_already_set&) {
    throw py::type_error("files must be a path or a sequence of paths, not " + std::string(py::repr(files)));
  }
  if (out.empty()) throw Error("no input files", "bedmix files argument", "name at least one dump, CSV or VTK file");
  return out;
}

mixing::Snapshot frame_from_arrays(py::handle positions, py::handle ids, double time, py::handle box, py::handle diameters,
                                   py::handle types) {
  mixing::Snapshot s;
  if (!std::isfinite(time)) throw Error("the frame time is not finite", where_frame, "give the time in s");
  s.time = time;
  const auto p = checked_array<double>(positions, "positions", Kind::floating);
  if (p.ndim() != 2 || (p.shape(1) != 3 && p.shape(1) != 2)) {
    throw Error("positions has shape " + shape_text(p) + ", not (N, 3) or (N, 2)", where_frame,
                "give one row x, y, z (m) per particle; (N, 2) is x, y of 2D data");
  }
  const py::ssize_t n = p.shape(0);
  const auto cols = static_cast<std::size_t>(p.shape(1));
  if (n == 0) throw Error("positions holds no particles", where_frame, "mixing needs particles");
  const auto count = static_cast<std::size_t>(n);

  if (ids.is_none()) {
    s.ids.resize(count);
    std::iota(s.ids.begin(), s.ids.end(), std::int64_t{0});
  } else {
    const auto a = checked_array<std::int64_t>(ids, "ids", Kind::integer);
    expect_rows(a, "ids", n);
    s.ids.assign(a.data(), a.data() + count);
  }

  s.positions.resize(count);
  const double* d = p.data();
  for (std::size_t i = 0; i < count; ++i) {
    const double* row = d + i * cols;
    s.positions[i] = {row[0], row[1], cols == 3 ? row[2] : 0.0};
    if (!is_finite(s.positions[i])) {
      throw Error("particle id " + std::to_string(s.ids[i]) + " (row " + std::to_string(i) + ") has a non-finite coordinate",
                  where_frame, "remove or repair the row; a diverged simulation writes NaN");
    }
  }

  if (!diameters.is_none()) {
    if (py::isinstance<py::float_>(diameters) || py::isinstance<py::int_>(diameters)) {
      s.diameters.assign(count, diameters.cast<double>());
    } else {
      const auto a = checked_array<double>(diameters, "diameters", Kind::floating);
      expect_rows(a, "diameters", n);
      s.diameters.assign(a.data(), a.data() + count);
    }
    for (std::size_t i = 0; i < count; ++i) {
      if (!(std::isfinite(s.diameters[i]) && s.diameters[i] > 0)) {
        throw Error("diameter of row " + std::to_string(i) + " is not positive and finite", where_frame,
                    "give diameters in m, > 0");
      }
    }
  }
  if (!types.is_none()) {
    const auto a = checked_array<int>(types, "types", Kind::integer_or_bool);
    expect_rows(a, "types", n);
    s.types.assign(a.data(), a.data() + count);
  }

  // An axis is inactive when every particle has the same coordinate on it, as the file readers
  // decide (a 2D bed written in x-z with y = 0), and z is inactive for (N, 2) positions.
  Vec3 lo = s.positions[0], hi = s.positions[0];
  for (const Vec3& q : s.positions) {
    for (std::size_t k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], q[k]);
      hi[k] = std::max(hi[k], q[k]);
    }
  }
  for (std::size_t k = 0; k < 3; ++k) s.has_axis[k] = k < cols && hi[k] > lo[k];
  if (box.is_none()) {
    s.box = {lo, hi};  // the particles' bounding box; give box for the true domain
  } else {
    const auto b = checked_array<double>(box, "box", Kind::real);
    if (b.ndim() != 2 || b.shape(0) != 2 || static_cast<std::size_t>(b.shape(1)) != cols) {
      throw Error("box has shape " + shape_text(b) + ", not (2, " + std::to_string(cols) + ")", where_frame,
                  "give [[x_lo, y_lo, z_lo], [x_hi, y_hi, z_hi]] in m (2 columns for 2D positions)");
    }
    for (std::size_t k = 0; k < cols; ++k) {
      s.box.lower[k] = b.at(0, k);
      s.box.upper[k] = b.at(1, k);
    }
    for (std::size_t k = cols; k < 3; ++k) s.box.lower[k] = s.box.upper[k] = 0.0;
    for (std::size_t k = 0; k < cols; ++k) {
      if (s.has_axis[k] && !(std::isfinite(s.box.lower[k]) && std::isfinite(s.box.upper[k]) && s.box.upper[k] > s.box.lower[k])) {
        throw Error("box is empty or not finite along " + std::string(name(static_cast<Axis>(k))), where_frame,
                    "give the domain bounds in m with lower < upper");
      }
    }
  }
  return s;
}

io::ReaderOptions reader_options(Options& o) {
  io::ReaderOptions r;
  if (auto f = o.get<std::string>("format")) r.format = lookup(io::format_names, *f, "input format", o.where() + ", format");
  r.dt = o.get<double>("dt");
  if (r.dt && !(*r.dt > 0)) throw Error("dt must be a positive time step in s", o.where() + ", dt", "e.g. dt=2e-5");
  r.diameter = o.get<double>("diameter");
  if (r.diameter && !(*r.diameter > 0)) throw Error("diameter must be positive (m)", o.where() + ", diameter", "e.g. diameter=1e-3");
  r.allow_changing_ids = o.get<bool>("common_ids").value_or(false);
  r.vtk_arrays.id = o.get<std::string>("id_array").value_or("");
  r.vtk_arrays.diameter = o.get<std::string>("diameter_array").value_or("");
  r.vtk_arrays.radius = o.get<std::string>("radius_array").value_or("");
  r.vtk_arrays.type = o.get<std::string>("type_array").value_or("");
  if (!r.vtk_arrays.diameter.empty() && !r.vtk_arrays.radius.empty()) {
    throw Error("diameter_array and radius_array both given", o.where(), "give one of them");
  }
  return r;
}

namespace {

constexpr const char* reader_options_doc = R"(
Reader options (those of ``bedmix mix``):
    format: "auto" (from the content), "lammps", "csv", "vtk" or "vtk-legacy".
    dt: seconds per TIMESTEP, for dumps without ITEM: TIME.
    diameter: particle diameter in m, for data without radius/diameter.
    common_ids: accept particles appearing or vanishing between frames.
    id_array, diameter_array, radius_array, type_array: VTK point-array names
        (found by their usual names otherwise; id_array="@order" uses the points' order).)";

std::string doc(const char* text, const char* options = reader_options_doc) { return std::string(text) + options; }

/// The reader with the Frame it handed out last kept by Python, not here: each frame is moved out.
struct PyFrameReader {
  io::FrameReader reader;
};

}  // namespace

void bind_frames(py::module_& m) {
  py::class_<mixing::Snapshot>(m, "Frame", R"(One frame of particle data: what the mixing methods consume, whatever produced it.

Frame(positions, *, ids=None, time=0.0, box=None, diameters=None, types=None)

positions: (N, 3) or (N, 2) floating array in m (copied once into the frame).
ids: (N,) integers, unique (default 0..N-1); frames are matched by id.
time: s.  box: [[x_lo, y_lo, z_lo], [x_hi, y_hi, z_hi]] in m (default: the particles' bounding box).
diameters: (N,) in m or one number.  types: (N,) integers or booleans (two types for colouring="type").

An axis on which every particle has the same coordinate is inactive (2D data), as the file readers
decide. The arrays of a Frame (positions, ids, diameters, types) are read-only numpy views on the
frame's own storage: no copy.)")
      .def(py::init(&frame_from_arrays), py::arg("positions"), py::kw_only(), py::arg("ids") = py::none(),
           py::arg("time") = 0.0, py::arg("box") = py::none(), py::arg("diameters") = py::none(),
           py::arg("types") = py::none())
      .def_readonly("time", &mixing::Snapshot::time, "The frame's time in s.")
      .def_property_readonly(
          "positions",
          [](py::object self) {
            const auto& s = self.cast<const mixing::Snapshot&>();
            return readonly_view(s.positions.empty() ? nullptr : &s.positions.front().x,
                                 {static_cast<py::ssize_t>(s.size()), 3},
                                 {static_cast<py::ssize_t>(sizeof(Vec3)), static_cast<py::ssize_t>(sizeof(double))}, self);
          },
          "(N, 3) float64 view, m (inactive axes hold the common coordinate).")
      .def_property_readonly(
          "ids", [](py::object self) { return readonly_view(self.cast<const mixing::Snapshot&>().ids, self); },
          "(N,) int64 view.")
      .def_property_readonly(
          "diameters", [](py::object self) { return readonly_view(self.cast<const mixing::Snapshot&>().diameters, self); },
          "(N,) float64 view in m; empty when the data has none.")
      .def_property_readonly(
          "types", [](py::object self) { return readonly_view(self.cast<const mixing::Snapshot&>().types, self); },
          "(N,) int32 view; empty when the data has none.")
      .def_property_readonly(
          "box",
          [](const mixing::Snapshot& s) {
            py::array_t<double> b({2, 3});
            for (std::size_t k = 0; k < 3; ++k) {
              b.mutable_at(0, k) = s.box.lower[k];
              b.mutable_at(1, k) = s.box.upper[k];
            }
            return b;
          },
          "[[x_lo, y_lo, z_lo], [x_hi, y_hi, z_hi]] in m (a copy: 6 numbers).")
      .def_property_readonly(
          "axes",
          [](const mixing::Snapshot& s) {
            std::vector<std::string> out;
            for (Axis a : s.axes()) out.emplace_back(name(a));
            return out;
          },
          "The axes the data has, e.g. ['x', 'z'] for a 2D bed in x-z.")
      .def("__len__", &mixing::Snapshot::size)
      .def("__repr__", [](const mixing::Snapshot& s) {
        std::string axes;
        for (Axis a : s.axes()) axes += name(a);
        return "<bedmix.Frame t=" + std::string(py::str(py::float_(s.time))) + " s, " + std::to_string(s.size()) +
               " particles, axes " + axes + ">";
      });

  py::class_<PyFrameReader>(m, "FrameReader", doc(R"(Streams frames from particle files, one at a time (the readers of ``bedmix mix``).

FrameReader(files, **options) -- files: a path or a sequence of paths (several files are ordered by
their first time step). Iterate over it to get bedmix.Frame objects; each frame is handed over
without a copy. Errors (truncated files, NaN, missing columns) raise bedmix.InputError naming the
file, the frame and the line.
)").c_str())
      .def(py::init([](py::handle files, py::kwargs kwargs) {
             Options o(std::move(kwargs), "bedmix.FrameReader");
             io::ReaderOptions r = reader_options(o);
             o.finish();
             return PyFrameReader{io::FrameReader(paths_of(files), r)};
           }),
           py::arg("files"))
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__",
           [](PyFrameReader& self) {
             std::optional<mixing::Snapshot> frame;
             {
               py::gil_scoped_release release;
               frame = self.reader.next();
             }
             if (!frame) throw py::stop_iteration();
             return std::move(*frame);
           })
      .def_property_readonly("files", [](const PyFrameReader& r) { return r.reader.files(); }, "The files in reading order.")
      .def_property_readonly("frames_read", [](const PyFrameReader& r) { return r.reader.frames_read(); })
      .def_property_readonly("notes", [](const PyFrameReader& r) { return r.reader.notes(); },
                             "Choices the reader made from the data (inactive axes, times from dt, ...).")
      .def_property_readonly("last_frame_where", [](const PyFrameReader& r) { return r.reader.last_frame_where(); },
                             "Where the last frame came from: 'FILE, frame K (t = T s), line L'.");

  m.def(
      "read_frames",
      [](py::handle files, py::kwargs kwargs) {
        Options o(std::move(kwargs), "bedmix.read_frames");
        io::ReaderOptions r = reader_options(o);
        o.finish();
        const auto paths = paths_of(files);
        py::gil_scoped_release release;
        return io::read_all_frames(paths, r);
      },
      py::arg("files"),
      doc(R"(Every frame of particle files (LAMMPS/LIGGGHTS dumps, plain or .gz; CSV; VTK XML .vtp/.vtu/.pvd/.pvtp/.pvtu; legacy .vtk) as a list of bedmix.Frame.

files: a path or a sequence of paths. For long series prefer FrameReader, which holds one frame at a time.
)").c_str());
}

}  // namespace bedmix::python

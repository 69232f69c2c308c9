// The mixing analysis from Python: bedmix.Analysis (mixing::Analysis), Curve (io::FittedCurve),
// MixingTime (mixing::MixingTime), mixing_indices, fit_mixing_time, mix (io::mix_files, the data
// flow of `bedmix mix`) and read_curves.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <map>
#include <optional>

#include "bindings.hpp"
#include "core/error.hpp"
#include "core/named.hpp"
#include "io/mix_files.hpp"
#include "mixing/fit.hpp"

namespace bedmix::python {

mixing::AnalysisOptions analysis_options(Options& o) {
  mixing::AnalysisOptions a;
  const std::string& w = o.where();
  if (auto methods = o.names("methods")) {
    a.methods.clear();
    for (const auto& name : *methods) a.methods.push_back(mixing::method_by_name(name, w + ", methods"));
  }
  if (auto axes = o.names("axes")) {
    for (const auto& text : *axes) {
      const auto axis = parse_axis(text);
      if (!axis) throw Error("unknown axis '" + text + "'", w + ", axes", "axes are x, y and z (z is vertical)");
      a.axes.push_back(*axis);
    }
  }
  if (auto c = o.get<std::string>("colouring")) a.colouring = lookup(mixing::colouring_names, *c, "colouring", w + ", colouring");
  if (auto cells = o.get<std::array<int, 3>>("lacey_cells")) a.lacey_cells = *cells;
  a.lacey_cell_size = o.get<double>("lacey_cell_size");
  a.min_per_cell = o.get<int>("min_per_cell").value_or(a.min_per_cell);
  if (auto v = o.get<std::string>("lacey_variant")) a.lacey_variant = lookup(mixing::lacey_variant_names, *v, "Lacey variant", w + ", lacey_variant");
  a.neighbours = o.get<int>("neighbours").value_or(a.neighbours);
  a.normalise_by_colour_fraction = o.get<bool>("normalise_nn").value_or(false);
  if (auto d0 = o.get<std::string>("d0")) a.d0 = lookup(mixing::d0_names, *d0, "d0 choice", w + ", d0");
  a.random_pairs_per_particle = o.get<int>("random_pairs_per_particle").value_or(a.random_pairs_per_particle);
  a.exact_random_pairs_below = o.get<std::size_t>("exact_random_pairs_below").value_or(a.exact_random_pairs_below);
  a.seed = o.get<std::uint64_t>("seed").value_or(a.seed);
  a.common_ids = o.get<bool>("common_ids").value_or(false);
  return a;  // the values themselves are checked by mixing::Analysis, as for the CLI
}

namespace {

constexpr const char* analysis_options_doc = R"(
Analysis options (those of ``bedmix mix``; defaults as there):
    methods: names or short forms: "average_height" ("ah"), "lacey", "nearest_neighbours" ("nn"),
        "neighbour_distance" ("nd"), "doucet", "dispersion" [default: the paper's four].
    axes: e.g. ["x", "z"] [default: every axis of the data].
    colouring: "median" (the lower half of the reference frame along each axis is white, the paper)
        or "type" (two particle types of the data; lacey and nearest_neighbours then give axis "all").
    lacey_cells: (NX, NY, NZ) spanning the box, or lacey_cell_size (m) [default: cells of ~10 particles].
    min_per_cell: Lacey ignores cells with fewer particles [1].  lacey_variant: "paper" or "corrected".
    neighbours: per particle for eq 22 [12].  normalise_nn: divide by 2 phi(1-phi) instead of 1/2.
    d0: "paper", "isotropic" or "measured" [measured].  random_pairs_per_particle [10],
    exact_random_pairs_below [4000], seed: the neighbour-distance random pairs.
    common_ids: analyse only the particles present in every frame so far.)";

py::object optional_number(const std::optional<double>& v) { return v ? py::object(py::float_(*v)) : py::object(py::none()); }

std::string fit_model_name(mixing::FitModel m) { return std::string(name_of(mixing::fit_model_names, m)); }

mixing::FitModel fit_model(const std::string& name, const std::string& where) {
  return lookup(mixing::fit_model_names, name, "fit model", where);
}

/// Values by method and axis from the curves' last points: {"lacey": {"z": 0.93, ...}, ...}.
py::dict last_values(const std::vector<mixing::Curve>& curves) {
  py::dict out;
  for (const auto& c : curves) {
    if (c.index.empty()) continue;  // dispersion has no value at the reference frame
    const py::str method(std::string(name_of(mixing::method_names, c.method)));
    if (!out.contains(method)) out[method] = py::dict();
    out[method][py::str(c.axis)] = c.index.back();
  }
  return out;
}

/// The frame `obj` (a bedmix.Frame, used in place) or one built from an array of positions into `built`.
const mixing::Snapshot& as_frame(py::handle obj, double time_if_array, std::optional<mixing::Snapshot>& built) {
  if (py::isinstance<mixing::Snapshot>(obj)) return obj.cast<const mixing::Snapshot&>();
  built = frame_from_arrays(obj, py::none(), time_if_array, py::none(), py::none(), py::none());
  return *built;
}

}  // namespace

py::list curves_to_python(std::vector<io::FittedCurve> curves) {
  py::list out;
  for (auto& c : curves) out.append(py::cast(std::move(c)));
  return out;
}

void bind_analysis(py::module_& m) {
  py::class_<mixing::MixingTime>(m, "MixingTime", R"(A fitted mixing curve (eqs 25-27) and its 95% mixing time.

t95 (s, from the first frame) and t95_stderr are None when the curve does not approach 1; then
``reason`` (the same as ``note``) says why. ``lambda_`` is the decay rate lambda (1/s).)")
      .def_property_readonly("model", [](const mixing::MixingTime& t) { return fit_model_name(t.model); },
                             "'exp' (eq 25) or 'osc' (eq 27): the model actually fitted.")
      .def_readonly("A", &mixing::MixingTime::A)
      .def_readonly("lambda_", &mixing::MixingTime::lambda, "Decay rate, 1/s.")
      .def_readonly("omega", &mixing::MixingTime::omega, "Angular frequency of eq 27, 1/s (0 for exp).")
      .def_readonly("A_stderr", &mixing::MixingTime::A_stderr)
      .def_readonly("lambda_stderr", &mixing::MixingTime::lambda_stderr)
      .def_readonly("omega_stderr", &mixing::MixingTime::omega_stderr)
      .def_property_readonly("t95", [](const mixing::MixingTime& t) { return optional_number(t.t95); }, "s, or None.")
      .def_property_readonly("t95_stderr", [](const mixing::MixingTime& t) { return optional_number(t.t95_stderr); })
      .def_property_readonly("t_first_95", [](const mixing::MixingTime& t) { return optional_number(t.t_first_95); },
                             "The first time the raw curve reaches 0.95, s, or None.")
      .def_readonly("rms_residual", &mixing::MixingTime::rms_residual)
      .def_property_readonly("free_asymptote", [](const mixing::MixingTime& t) { return optional_number(t.free_asymptote); })
      .def_property_readonly("free_asymptote_stderr",
                             [](const mixing::MixingTime& t) { return optional_number(t.free_asymptote_stderr); })
      .def_property_readonly("oscillation_p_value",
                             [](const mixing::MixingTime& t) { return optional_number(t.oscillation_p_value); })
      .def_readonly("note", &mixing::MixingTime::note)
      .def_property_readonly(
          "reason", [](const mixing::MixingTime& t) { return t.t95 ? std::string() : t.note; },
          "Why there is no t95 ('' when there is one).")
      .def("__repr__", [](const mixing::MixingTime& t) {
        if (t.t95) {
          return "<bedmix.MixingTime " + fit_model_name(t.model) + ": t95 = " + std::string(py::str(py::float_(*t.t95))) +
                 (t.t95_stderr ? " +- " + std::string(py::str(py::float_(*t.t95_stderr))) : std::string()) + " s>";
        }
        return "<bedmix.MixingTime " + fit_model_name(t.model) + ": no t95 (" + t.note + ")>";
      });

  py::class_<io::FittedCurve>(m, "Curve", R"(A mixing curve: one method on one axis ("x", "y", "z" or "all").

time and index are read-only numpy views on the curve's own arrays (no copy). fit is a
bedmix.MixingTime, or None when no fit was made (too few frames, a dispersion coefficient); note
says why, or holds a caution about the fit.)")
      .def_readonly("method", &io::FittedCurve::method)
      .def_readonly("axis", &io::FittedCurve::axis)
      .def_readonly("variant", &io::FittedCurve::variant)
      .def_property_readonly("time", [](py::object self) { return readonly_view(self.cast<const io::FittedCurve&>().time, self); },
                             "s")
      .def_property_readonly("index", [](py::object self) { return readonly_view(self.cast<const io::FittedCurve&>().index, self); },
                             "The mixing index (m2/s for dispersion).")
      .def_readonly("fit", &io::FittedCurve::fit)
      .def_readonly("note", &io::FittedCurve::note)
      .def_readonly("is_mixing_index", &io::FittedCurve::is_mixing_index)
      .def_property_readonly("t95", [](const io::FittedCurve& c) { return c.fit ? optional_number(c.fit->t95) : py::object(py::none()); },
                             "fit.t95, or None.")
      .def_property_readonly(
          "reason",
          [](const io::FittedCurve& c) {
            if (c.fit && c.fit->t95) return std::string();
            std::string n = c.note;
            if (c.fit && !c.fit->note.empty()) n += (n.empty() ? "" : "; ") + c.fit->note;
            return n;
          },
          "Why there is no t95 ('' when there is one).")
      .def("__repr__", [](const io::FittedCurve& c) {
        return "<bedmix.Curve " + c.method + " " + c.axis + (c.variant.empty() ? "" : " (" + c.variant + ")") + ", " +
               std::to_string(c.time.size()) + " points>";
      });

  py::class_<mixing::Analysis>(m, "Analysis", (std::string(R"(The streaming mixing analysis that ``bedmix mix`` runs: add frames one at a time (the first is the reference frame that fixes colours and neighbour partners), read curves of mixing index against time.

Analysis(**options)
)") + analysis_options_doc).c_str())
      .def(py::init([](py::kwargs kwargs) {
        Options o(std::move(kwargs), "bedmix.Analysis");
        mixing::AnalysisOptions a = analysis_options(o);
        o.finish();
        return mixing::Analysis(std::move(a));
      }))
      .def(
          "add",
          [](mixing::Analysis& self, const mixing::Snapshot& frame) {
            py::gil_scoped_release release;
            self.add(frame);
          },
          py::arg("frame"),
          "Adds the next frame (a bedmix.Frame; times must increase). Bad data raise bedmix.InputError naming the frame.")
      .def_property_readonly(
          "curves",
          [](const mixing::Analysis& self) {
            std::vector<io::FittedCurve> out;
            for (const auto& c : self.curves()) out.push_back(io::from_curve(c));
            return curves_to_python(std::move(out));
          },
          "The curves so far (list of bedmix.Curve, not fitted).")
      .def(
          "fit",
          [](const mixing::Analysis& self, const std::string& model) {
            std::vector<io::FittedCurve> out;
            for (const auto& c : self.curves()) out.push_back(io::from_curve(c));
            {
              py::gil_scoped_release release;
              io::fit_curves(out, fit_model(model, "bedmix.Analysis.fit, model"));
            }
            return curves_to_python(std::move(out));
          },
          py::arg("model") = "auto",
          "The curves with their mixing-time fits, as ``bedmix mix`` fits them: model 'exp' (eq 25), 'osc' (eq 27) or "
          "'auto' (osc only where an F-test says it fits better).")
      .def_property_readonly("notes", &mixing::Analysis::notes,
                             "Choices made from the data (the Lacey grid chosen, the d0 measured, ...).")
      .def("values", [](const mixing::Analysis& self) { return last_values(self.curves()); },
           "The indices of the last frame added: {method: {axis: value}}.");

  m.def(
      "mixing_indices",
      [](py::handle frame, py::handle reference, py::kwargs kwargs) {
        Options o(std::move(kwargs), "bedmix.mixing_indices");
        mixing::AnalysisOptions a = analysis_options(o);
        o.finish();
        mixing::Analysis analysis(std::move(a));
        std::optional<mixing::Snapshot> built_then, built_now;
        if (reference.is_none()) {
          const mixing::Snapshot& now = as_frame(frame, 0.0, built_now);
          py::gil_scoped_release release;
          analysis.add(now);
        } else {
          const mixing::Snapshot& then = as_frame(reference, 0.0, built_then);
          const mixing::Snapshot& now = as_frame(frame, 1.0, built_now);
          py::gil_scoped_release release;
          analysis.add(then);
          analysis.add(now);
        }
        return last_values(analysis.curves());
      },
      py::arg("frame"), py::arg("reference") = py::none(),
      (std::string(R"(The mixing indices of one frame: {method: {axis: value}}, computed by the same Analysis as ``bedmix mix``.

frame: a bedmix.Frame or an (N, 3) / (N, 2) array of positions in m (ids 0..N-1, time 1 s; the
reference, if an array, has time 0 s). reference: the frame that fixes colours (median colouring)
and neighbour partners (neighbour_distance), matched by id; without it the frame is its own
reference, so neighbour_distance with d0="measured" is 0 by definition. For colours of your own
give a Frame with types=colours and colouring="type".
)") + analysis_options_doc).c_str());

  m.def(
      "fit_mixing_time",
      [](py::handle time, py::handle index, const std::string& model) {
        const auto t = checked_array<double>(time, "time", Kind::floating);
        const auto y = checked_array<double>(index, "index", Kind::floating);
        if (t.ndim() != 1 || y.ndim() != 1) throw Error("time and index must be one-dimensional", "bedmix.fit_mixing_time");
        const auto mm = fit_model(model, "bedmix.fit_mixing_time, model");
        py::gil_scoped_release release;
        return mixing::fit_mixing_time({t.data(), static_cast<std::size_t>(t.size())},
                                       {y.data(), static_cast<std::size_t>(y.size())}, mm);
      },
      py::arg("time"), py::arg("index"), py::arg("model") = "auto",
      R"(Fits M = 1 - A exp(-lambda t) (model "exp", eq 25) or 1 - A exp(-lambda t) cos(omega t) ("osc", eq 27), or chooses ("auto"), and gives t95 (eq 26) with its standard error.

time, index: 1D float arrays of the same length (read in place when float64 and contiguous), at
least 4 points. Returns a bedmix.MixingTime; when the curve does not approach 1 its t95 is None
and its reason says why. Mismatched lengths, NaN or times that do not increase raise bedmix.InputError.)");

  py::class_<io::MixFilesResult>(m, "MixResult", "What bedmix.mix returns: the fitted curves and what was read.")
      .def_property_readonly("curves", [](const io::MixFilesResult& r) { return curves_to_python(r.curves); })
      .def_readonly("files", &io::MixFilesResult::files, "The files in reading order.")
      .def_readonly("frames", &io::MixFilesResult::frames)
      .def_readonly("particles", &io::MixFilesResult::particles, "In the reference (first) frame.")
      .def_readonly("notes", &io::MixFilesResult::notes, "The reader's notes, then the analysis'.")
      .def("curve",
           [](const io::MixFilesResult& r, const std::string& method, const std::string& axis) {
             std::string names;
             for (const auto& c : r.curves) {
               if (c.method == method && c.axis == axis) return py::cast(c);
               names += (names.empty() ? "" : ", ") + c.method + " " + c.axis;
             }
             throw Error("no curve " + method + " along " + axis, "bedmix.MixResult.curve", "the curves are: " + names);
           },
           py::arg("method"), py::arg("axis"), "The curve of one method and axis.")
      .def("summary", [](const io::MixFilesResult& r) { return io::mixing_summary_table(r.curves); },
           "The table ``bedmix mix`` prints: method, axis, model, t95 +- stderr or the reason there is none.");

  m.def(
      "mix",
      [](py::handle files, std::optional<std::filesystem::path> out, const std::string& fit, py::kwargs kwargs) {
        // The options as given, for summary.json (the CLI records its own there the same way).
        std::vector<std::pair<std::string, std::string>> given{{"fit", fit}};
        for (auto item : kwargs) given.emplace_back(py::str(item.first), py::str(item.second));
        Options o(std::move(kwargs), "bedmix.mix");
        const io::ReaderOptions r = reader_options(o);
        const mixing::AnalysisOptions a = analysis_options(o);  // common_ids sets both, as --common-ids
        o.finish();
        const auto model = fit_model(fit, "bedmix.mix, fit");
        const std::vector<std::filesystem::path> paths = paths_of(files);
        py::gil_scoped_release release;
        io::MixFilesResult result = io::mix_files(paths, r, a, model);
        if (out) {
          io::RunInfo info;
          info.command = "mix (Python)";
          for (const auto& f : result.files) info.inputs.push_back(f.string());
          info.frames = result.frames;
          info.particles = result.particles;
          info.notes = result.notes;
          info.options = std::move(given);
          for (const auto& w : io::write_mixing_results(*out, info, result.curves)) result.notes.push_back("warning: " + w);
        }
        return result;
      },
      py::arg("files"), py::kw_only(), py::arg("out") = py::none(), py::arg("fit") = "auto",
      (std::string(R"(What ``bedmix mix FILES`` does: reads every frame, streams it into one Analysis and fits the mixing times; returns a bedmix.MixResult.

out: if given, the folder to write mixing.csv, mixing_times.csv, summary.json and plots/ into, as the CLI.
fit: "auto", "exp" or "osc".
)") + analysis_options_doc + "\n" + R"(
Reader options: format, dt, diameter, id_array, diameter_array, radius_array, type_array (as bedmix.read_frames).)")
          .c_str());

  m.def(
      "read_curves",
      [](const std::filesystem::path& file) { return curves_to_python(io::read_curves_csv(file)); }, py::arg("file"),
      "Curves from a CSV: mixing.csv as ``bedmix mix`` writes it (time,method,axis,index) or two columns time,index.");
}

}  // namespace bedmix::python

// bedmix.run: `bedmix run CASE --out DIR --set key=value ...` from Python, through sim::run_case
// (the same entry point as the CLI).
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <cmath>
#include <chrono>
#include <filesystem>
#include <optional>
#include <variant>

#include "bindings.hpp"
#include "config/case_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "sim/run_case.hpp"

namespace bedmix::python {
namespace {

/// A Python value as the TOML text of a --set value: True -> true, 0.5 -> 0.5, "x" -> "x",
/// ["lammps", "vtk"] -> ["lammps", "vtk"].
std::string toml_value(py::handle v, const std::string& key) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return std::string(py::str(v));
  if (py::isinstance<py::float_>(v)) {
    const double x = v.cast<double>();
    if (std::isnan(x)) return "nan";
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    return std::string(py::repr(v));  // shortest round-trip form, valid TOML (1e-05, 0.5)
  }
  if (py::isinstance<py::str>(v)) {
    // JSON's string escapes are a subset of TOML's basic-string escapes.
    return py::module_::import("json").attr("dumps")(v).cast<std::string>();
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    std::string s = "[";
    bool first = true;
    for (py::handle e : v) {
      s += (first ? "" : ", ") + toml_value(e, key);
      first = false;
    }
    return s + "]";
  }
  throw py::type_error("bedmix.run: set[" + key + "] = " + std::string(py::repr(v)) +
                       " is not a bool, number, string or list of them");
}

/// Passes Ctrl-C on to a running case: the run stops at its next step with a checkpoint, as the
/// CLI's does on SIGINT. Checks Python's signal flag at most every 0.2 s (it needs the GIL).
class InterruptibleProgress final : public Progress {
 public:
  void report(double, double, std::string_view) override {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_check_ < std::chrono::milliseconds(200)) return;
    last_check_ = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      interrupted_ = true;
      stop.store(true);
    }
  }
  bool interrupted() const { return interrupted_; }
  std::atomic<bool> stop{false};

 private:
  std::chrono::steady_clock::time_point last_check_{};
  bool interrupted_ = false;
};

/// The fields every model's result has (sim::RunSummary).
py::dict common(const sim::RunSummary& r) {
  py::dict d;
  d["completed"] = r.completed;
  d["time"] = r.time;
  d["steps"] = r.steps;
  d["wall_seconds"] = r.wall_seconds;
  std::vector<std::string> warnings = r.warnings;  // then gnuplot's (plots/, pictures/)
  warnings.insert(warnings.end(), r.plot_warnings.begin(), r.plot_warnings.end());
  d["warnings"] = warnings;
  d["curves"] = curves_to_python(r.curves);
  d["notes"] = r.notes;
  return d;
}

/// common() and a particle run's numbers.
py::dict particle_run(const sim::RunResult& r) {
  py::dict d = common(r);
  d["frames"] = r.frames;
  d["particles"] = r.particles;
  d["particle_steps_per_second"] = r.particle_steps_per_second;
  return d;
}

py::dict to_python(const sim::TfmRunResult& t) {
  py::dict d = common(t);
  d["model"] = "tfm";
  d["retries"] = t.retries;
  d["snapshots"] = t.snapshots;
  d["tracers"] = t.tracers;
  d["pressure"] = t.pressure;
  d["mean_pressure_drop"] = t.mean_pressure_drop;
  d["bed_weight_per_area"] = t.bed_weight_per_area;
  d["solids_volume_change"] = t.solids_volume_change;
  return d;
}

py::dict to_python(const sim::DpmRunResult& p) {
  py::dict d = particle_run(p);
  d["model"] = "dpm";
  d["settle_time"] = p.settle_time;
  d["mean_pressure_drop"] = p.mean_pressure_drop;
  d["bed_weight_per_area"] = p.bed_weight_per_area;
  d["dem_seconds"] = p.dem_seconds;
  d["mapping_seconds"] = p.mapping_seconds;
  d["gas_seconds"] = p.gas_seconds;
  d["output_seconds"] = p.output_seconds;
  return d;
}

py::dict to_python(const sim::RunResult& r) {
  py::dict d = particle_run(r);
  d["model"] = "dem";
  return d;
}

py::dict to_python(const sim::CaseResult& result) {
  return std::visit([](const auto& r) { return to_python(r); }, result);
}

}  // namespace

void bind_run(py::module_& m) {
  m.def(
      "run",
      [](const std::filesystem::path& case_file, std::optional<std::filesystem::path> out, py::object set, bool pictures,
         bool check_only) {
        config::CaseFile file = config::CaseFile::from_file(case_file);
        if (!set.is_none()) {
          if (!py::isinstance<py::dict>(set)) throw py::type_error("bedmix.run: set must be a dict {key: value}");
          for (auto item : set.cast<py::dict>()) {
            const std::string key = py::str(item.first);
            file.set(key + "=" + toml_value(item.second, key));
          }
        }
        InterruptibleProgress progress;
        sim::RunOptions options;
        options.out_dir = out ? *out : std::filesystem::path("results") / case_file.stem();
        options.pictures = pictures;
        options.check_only = check_only;
        options.progress = &progress;
        options.stop_requested = &progress.stop;
        std::optional<sim::CaseResult> result;
        {
          py::gil_scoped_release release;
          result = sim::run_case(file, options);
        }
        if (progress.interrupted()) throw py::error_already_set();  // the KeyboardInterrupt, after the checkpoint
        py::dict d = to_python(*result);
        d["out"] = options.out_dir;
        return d;
      },
      py::arg("case"), py::kw_only(), py::arg("out") = py::none(), py::arg("set") = py::none(),
      py::arg("pictures") = false, py::arg("check_only") = false,
      R"(What ``bedmix run CASE --out OUT --set key=value ...`` does: simulates the case (model "dem", "dpm" or "tfm") and writes its results folder; returns a dict of the results.

case: the case file (TOML; docs/case-files.md). out: the results folder [default: results/<case name>].
set: {key: value} overrides, e.g. {"time.end": 0.01, "output.formats": ["lammps"]} (as --set).
pictures: write pictures/ at the end (the CLI's default; off here because it runs gnuplot).
check_only: read and check every key, then return without running.

The dict holds "model", "completed", "time" (s), "steps", "out", "curves" (the in-line mixing
analysis as bedmix.Curve, fitted; empty for "dem": analyse out/dump with bedmix.mix), "notes",
"warnings" and the model's own numbers (e.g. "mean_pressure_drop" in Pa). Ctrl-C stops the run at
its next step with a checkpoint and raises KeyboardInterrupt. A bad key raises bedmix.InputError
with the nearest valid name; a diverging run bedmix.DivergedError.)");
}

}  // namespace bedmix::python

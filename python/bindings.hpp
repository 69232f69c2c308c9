#pragma once
// The parts of the Python module (module.cpp defines it) and what they share.
#include <pybind11/pybind11.h>

#include <filesystem>
#include <vector>

#include "convert.hpp"
#include "io/frame_reader.hpp"
#include "io/results.hpp"
#include "mixing/analysis.hpp"
#include "mixing/snapshot.hpp"

namespace bedmix::python {

void bind_frames(py::module_& m);    // frames.cpp: Frame, FrameReader, read_frames
void bind_analysis(py::module_& m);  // analysis.cpp: Analysis, Curve, MixingTime, mixing_indices, fit_mixing_time, mix
void bind_run(py::module_& m);       // run.cpp: run

/// The reader options of `bedmix mix` (--format, --dt, --diameter, --common-ids, --*-array).
io::ReaderOptions reader_options(Options& o);
/// The analysis options of `bedmix mix` (--methods, --axes, --colour, --cells, ...).
mixing::AnalysisOptions analysis_options(Options& o);

/// A frame from numpy arrays (the arguments of Frame(...)), checked: shapes, dtypes, finite values.
mixing::Snapshot frame_from_arrays(py::handle positions, py::handle ids, double time, py::handle box, py::handle diameters,
                                   py::handle types);

/// A path or a sequence of paths (str or os.PathLike) as paths; none is an input Error.
std::vector<std::filesystem::path> paths_of(py::handle files);

/// Curves as a Python list of bedmix.Curve (each owns its arrays; .time and .index are views).
py::list curves_to_python(std::vector<io::FittedCurve> curves);

}  // namespace bedmix::python

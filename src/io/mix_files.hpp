#pragma once
// The data flow of `bedmix mix` (ARCHITECTURE.md): read frames from files, stream them into one
// mixing analysis, fit the mixing times. The CLI (apps/bedmix/cmd_mix.cpp) and the Python module
// (python/) both call this, so the two give the same numbers by construction.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "core/progress.hpp"
#include "io/frame_reader.hpp"
#include "io/results.hpp"
#include "mixing/analysis.hpp"
#include "mixing/fit.hpp"

namespace bedmix::io {

struct MixFilesResult {
  std::vector<FittedCurve> curves;            ///< the analysis' curves, each fitted (fit_curves)
  std::vector<std::filesystem::path> files;   ///< in reading order
  std::size_t frames = 0;
  std::size_t particles = 0;                  ///< in the reference (first) frame
  std::vector<std::string> notes;             ///< the reader's, then the analysis'
};

/// Reads every frame of `files`, adds it to a mixing::Analysis made with `analysis`, and fits
/// every curve with `fit`. An axis asked for but absent from the data, and any error of the
/// reader or the analysis, is an input Error naming the file and the frame. `progress` (optional)
/// is told the fraction of the input read after each frame.
MixFilesResult mix_files(const std::vector<std::filesystem::path>& files, const ReaderOptions& reader,
                         const mixing::AnalysisOptions& analysis, mixing::FitModel fit, Progress* progress = nullptr);

}  // namespace bedmix::io

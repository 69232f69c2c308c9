#include "io/mix_files.hpp"

#include <fmt/format.h>

#include <optional>

#include "core/error.hpp"

namespace bedmix::io {

MixFilesResult mix_files(const std::vector<std::filesystem::path>& files, const ReaderOptions& reader_options,
                         const mixing::AnalysisOptions& analysis_options, mixing::FitModel fit, Progress* progress) {
  FrameReader reader(files, reader_options);
  MixFilesResult result;
  std::optional<mixing::Analysis> analysis;
  mixing::Snapshot frame;  // one snapshot, its memory reused frame after frame
  while (reader.next(frame)) {
    if (!analysis) {
      for (Axis a : analysis_options.axes) {
        if (!frame.has_axis[index(a)]) {
          throw Error(fmt::format("axis {} is not in the data (every particle of the first frame has the same {})", name(a), name(a)),
                      reader.files().front().string(), "leave it out of the axes asked for (--axes; the default is every axis of the data)");
        }
      }
      result.particles = frame.size();
      analysis.emplace(analysis_options);
    }
    try {
      analysis->add(frame);
    } catch (const Error& e) {
      throw e.with_context(reader.last_frame_where());
    }
    if (progress) progress->report(reader.fraction_done(), 1.0, fmt::format("frame {}, t = {:.4g} s", reader.frames_read(), frame.time));
  }
  if (progress) progress->finish();
  if (!analysis) {
    // The readers reject empty input themselves; this guards the contract of the result.
    throw Error("the input holds no frame", reader.files().empty() ? std::string("no file") : reader.files().front().string(),
                "give files with at least one frame");
  }
  for (const auto& c : analysis->curves()) result.curves.push_back(from_curve(c));
  fit_curves(result.curves, fit);
  result.files = reader.files();
  result.frames = reader.frames_read();
  result.notes = reader.notes();
  for (const auto& n : analysis->notes()) result.notes.push_back(n);
  return result;
}

}  // namespace bedmix::io

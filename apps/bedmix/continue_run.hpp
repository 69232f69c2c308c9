#pragma once
// Continuing a run to a later end time: `bedmix run --resume DIR --set time.end=T` and a study
// rerun with a longer --set time.end. The checkpoint a run writes at its end holds everything the
// longer run needs, so the continued run is the one a straight run to T would have been (bit for
// bit, same threads); everything but time.end must stay as it was run.
#include <filesystem>
#include <string>
#include <vector>

#include "config/case_file.hpp"

namespace bedmix::cli {

/// Applies `sets` (which may only be `time.end=...`) to the case of a results folder, `file`, read
/// from `where` (its case.toml). Refuses any other key, an end not after the run's end, and for
/// DEM/CFD-DEM cases a frame interval that would change with the end (output.every not given) or
/// an end that lies between two frames. Returns the run's previous end, s.
double continue_to_later_end(config::CaseFile& file, const std::vector<std::string>& sets, const std::string& where);

/// How a study's combination `expected_text` relates to the run in a folder (its case.toml,
/// `previous_text`): the same case, the same case with only time.end later, or another case. The
/// spelling of time.end (3 or 3.0) does not matter.
enum class RunRelation { same, longer, different };
RunRelation compare_with_run(const std::string& expected_text, const std::string& previous_text);

/// Writes `file` as `dir`/case.toml, replacing it atomically (a stopped write leaves the old one).
void rewrite_case_file(const config::CaseFile& file, const std::filesystem::path& dir);

}  // namespace bedmix::cli

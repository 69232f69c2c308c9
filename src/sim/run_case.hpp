#pragma once
// `bedmix run` without the command line: the table of models and the run of a case with the model
// its file names. The CLI (apps/bedmix: run, study, run --resume --set time.end) and the Python
// module (python/) ask this table, so that a case runs the same way from either and a model is
// added in one place: its adapter (sim/run_loop.hpp) and one row here.
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "config/case_file.hpp"
#include "sim/dem_run.hpp"
#include "sim/dpm_run.hpp"
#include "sim/tfm_run.hpp"

namespace bedmix::sim {

/// What a run returns: the result type of the model's run, each a RunSummary
/// (sim/run_result.hpp) with the model's own numbers.
using CaseResult = std::variant<RunResult, DpmRunResult, TfmRunResult>;

/// A row of the table of models.
struct ModelEntry {
  std::string_view name;  ///< the value of the case key `model`
  /// Runs a case of this model (sim::run_model on its adapter).
  CaseResult (*run)(config::CaseFile& file, const RunOptions& options);
  /// Its frames lie on a grid of output.every from t = 0, with one more at time.end (a fixed
  /// step, sim::Schedule): a run continued to a later time.end must have ended on that grid.
  bool frames_on_grid = false;
  /// A finished run without mixing_times.csv gets `bedmix mix` on its dumps from `bedmix study`
  /// (a DEM run has no in-line analysis; a CFD-DEM run made before it had one).
  bool study_mixes_dumps = false;
};

/// Every model, the default ("dem") first.
std::span<const ModelEntry> models();

/// The row of the model a case names: the key `model` (the first row's when absent). An unknown
/// name is an input Error with the valid ones.
const ModelEntry& case_model_entry(config::CaseFile& file);
/// Its name.
std::string case_model(config::CaseFile& file);

/// Runs `file` with the model it names, with the same options for every model.
CaseResult run_case(config::CaseFile& file, const RunOptions& options);

}  // namespace bedmix::sim

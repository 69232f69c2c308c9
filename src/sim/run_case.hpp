#pragma once
// `bedmix run` without the command line: the case's model ("dem", "dpm" or "tfm") chosen from its
// file and run with one set of options. The CLI (apps/bedmix/cmd_run.cpp) and the Python module
// (python/) both call this, so that a case runs the same way from either.
#include <string>
#include <variant>

#include "config/case_file.hpp"
#include "sim/dem_run.hpp"
#include "sim/dpm_run.hpp"
#include "sim/tfm_run.hpp"

namespace bedmix::sim {

/// The model a case names: the key `model` ("dem", "dpm" or "tfm"; "dem" when absent). An unknown
/// name is an input Error with the valid ones.
std::string case_model(config::CaseFile& file);

/// What a run returns: the result type of the model's run loop, each a RunSummary
/// (sim/run_result.hpp) with the model's own numbers.
using CaseResult = std::variant<RunResult, DpmRunResult, TfmRunSummary>;

/// Runs `file` with the loop its model names, with the same options for every model.
CaseResult run_case(config::CaseFile& file, const RunOptions& options);

}  // namespace bedmix::sim

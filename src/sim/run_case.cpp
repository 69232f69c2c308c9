#include "sim/run_case.hpp"

#include <array>
#include <string_view>

namespace bedmix::sim {

std::string case_model(config::CaseFile& file) {
  static constexpr std::array<std::string_view, 3> models{"dem", "dpm", "tfm"};
  return file.root().choice("model", "dem", models);
}

CaseResult run_case(config::CaseFile& file, const RunOptions& options) {
  const std::string model = case_model(file);
  if (model == "tfm") {
    TfmRunOptions tfm;
    tfm.out_dir = options.out_dir;
    tfm.progress = options.progress;
    tfm.resume = options.resume;
    tfm.check_only = options.check_only;
    tfm.pictures = options.pictures;
    tfm.stop_requested = options.stop_requested;
    tfm.stop_after_steps = options.stop_after_steps;
    tfm.warning = options.warning;
    return run_tfm_case(file, tfm);
  }
  if (model == "dpm") return run_dpm_case(file, options);
  return run_dem_case(file, options);
}

}  // namespace bedmix::sim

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
  if (model == "tfm") return run_tfm_case(file, options);
  if (model == "dpm") return run_dpm_case(file, options);
  return run_dem_case(file, options);
}

}  // namespace bedmix::sim

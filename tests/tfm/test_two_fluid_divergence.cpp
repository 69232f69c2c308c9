// A two-fluid run that diverges stops with a diverged Error naming the time, the quantity, its value
// and where (cell or face with its position). The paper bed with Schaeffer's frictional pressure,
// 1e24 Pa (eps_s - 0.5)^10 = 1e13 Pa at the initial 0.58, blows up in its first step.
#include <gtest/gtest.h>

#include <string>

#include "config/case_file.hpp"
#include "core/error.hpp"
#include "sim/tfm_case.hpp"
#include "tfm/tfm_case.hpp"

namespace bedmix::tfm {
namespace {

using sim::read_tfm_case;

TEST(TwoFluidDivergence, StopsWithTimeQuantityAndPlace) {
  auto file = config::CaseFile::from_file(std::string(BEDMIX_SOURCE_DIR) + "/cases/paper/tfm.toml");
  file.set("solids.frictional=\"schaeffer\"");
  file.set("solids.bed_solids_fraction=0.58");
  file.set("solids.bed_height=0.025");
  file.set("time.min_step=1e-6");
  const TfmCase c = read_tfm_case(file.root());
  TwoFluidSolver solver(c.grid, c.settings);
  TwoFluidState st = solver.initial_bed(c.bed_height, c.bed_solids_fraction, 0.0, c.initial_granular_temperature,
                                        c.initial_perturbation, c.initial_seed);
  try {
    solver.advance_to(st, 1e-3);
    FAIL() << "the Schaeffer pressure at 0.58 did not diverge";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.kind(), ErrorKind::diverged) << what;
    EXPECT_NE(what.find("diverged at t = "), std::string::npos) << what;
    EXPECT_NE(what.find("velocity"), std::string::npos) << what;
    EXPECT_NE(what.find(") m"), std::string::npos) << what;  // the position of the face or cell
    EXPECT_NE(what.find("value"), std::string::npos) << what;
    std::printf("%s\n", what.c_str());
  }
  EXPECT_EQ(st.time, 0.0);  // the state is left as it was before the failed step
}

// A step that only succeeds at a smaller time step says why it had to shrink (the run log prints it):
// 500 times the paper's step on the paper's bed fails within its first steps.
TEST(TwoFluidDivergence, RetriedStepReportsTheFailureThatShrankIt) {
  auto file = config::CaseFile::from_file(std::string(BEDMIX_SOURCE_DIR) + "/cases/paper/tfm.toml");
  file.set("time.step=1e-2");
  const TfmCase c = read_tfm_case(file.root());
  TwoFluidSolver solver(c.grid, c.settings);
  TwoFluidState st = solver.initial_bed(c.bed_height, c.bed_solids_fraction, 0.0, c.initial_granular_temperature,
                                        c.initial_perturbation, c.initial_seed);
  TwoFluidStepReport r;
  int steps = 0;
  for (; steps < 20 && r.retries == 0; ++steps) {
    r = solver.step(st);
    if (r.retries == 0) {
      EXPECT_TRUE(r.retry_reason.empty()) << r.retry_reason;
    }
  }
  ASSERT_GT(r.retries, 0) << "20 steps at dt = 1e-2 s were accepted without halving";
  EXPECT_LT(r.time_step, 1e-2);
  EXPECT_NE(r.retry_reason.find(" at "), std::string::npos) << r.retry_reason;
  EXPECT_NE(r.retry_reason.find("dt = "), std::string::npos) << r.retry_reason;
  std::printf("step %d: %d halvings, last: %s\n", steps, r.retries, r.retry_reason.c_str());
}

}  // namespace
}  // namespace bedmix::tfm

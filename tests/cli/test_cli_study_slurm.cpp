// `bedmix study --scheduler slurm` without a cluster: the command-line checks, the error without
// Slurm, the batch script and the manifest it writes (sbatch and squeue replaced by small scripts
// on PATH that record what they were given), and `bedmix study-task`, the command of each array
// task, run by hand as Slurm would run it. tests/slurm/test_slurm_study.sh runs the whole flow
// on a real Slurm.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/cli_process.hpp"
#include "support/temp_dir.hpp"
#include "tiny_cases.hpp"

namespace bedmix {
namespace {

namespace fs = std::filesystem;
using test::slurp;

test::CommandResult bedmix(const std::string& args, const std::string& env = "") {
  return test::run_capturing(BEDMIX_BINARY, "-q " + args, env);
}

nlohmann::json manifest(const fs::path& dir) { return nlohmann::json::parse(slurp(dir / "study.json")); }

/// A folder of stand-ins for Slurm's commands, first on PATH: sbatch records its arguments and a
/// copy of the script and prints `sbatch_out` (its stdout) / `sbatch_err` (stderr) with
/// `sbatch_exit`; squeue prints `squeue_out` (nothing: the job has ended).
struct FakeSlurm {
  fs::path bin;
  explicit FakeSlurm(const fs::path& dir) : bin(dir / "bin") { fs::create_directories(bin); }
  void sbatch(const std::string& out, const std::string& err = "", int exit_code = 0) const {
    write_script("sbatch", "echo \"$@\" >> \"$(dirname \"$0\")/sbatch.calls\"\ncp \"$2\" \"$(dirname \"$0\")/submitted.sbatch\"\n"
                               "printf '%s' '" + out + "'\nprintf '%s' '" + err + "' >&2\nexit " + std::to_string(exit_code) + "\n");
  }
  void squeue(const std::string& out) const {
    write_script("squeue", "printf '%s' '" + out + "'\n" + (out.empty() ? "echo 'slurm_load_jobs error: Invalid job id specified' >&2\nexit 1\n" : ""));
  }
  std::string env() const { return "PATH=" + bin.string() + ":/usr/bin:/bin"; }
  std::string calls() const { return slurp(bin / "sbatch.calls"); }
  std::string script() const { return slurp(bin / "submitted.sbatch"); }

 private:
  void write_script(const std::string& name, const std::string& body) const {
    std::ofstream(bin / name) << "#!/bin/sh\n" << body;
    fs::permissions(bin / name, fs::perms::owner_all);
  }
};

TEST(CliStudySlurm, RejectsAnUnknownSchedulerAndSlurmOptionsWithoutIt) {
  test::TempDir dir("cli-slurm-args");
  const auto file = dir.write("dem.toml", test::tiny_dem_case);
  const std::string study = "study " + file.string() + " --vary particles.density=900,1000 --out " + (dir / "s").string();
  auto r = bedmix(study + " --scheduler slurmm");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown scheduler 'slurmm'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'slurm'?"), std::string::npos) << r.output;
  r = bedmix(study + " --partition compute");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--partition is an option of --scheduler slurm"), std::string::npos) << r.output;
  FakeSlurm slurm(dir.path());
  slurm.sbatch("1\n");
  for (const char* bad : {" --cpus-per-task 0", " --time \"1 h\"", " --sbatch-arg=qos", " --mem \"\""}) {
    r = bedmix(study + " --scheduler slurm" + bad, slurm.env());
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "s"));
  EXPECT_FALSE(fs::exists(slurm.bin / "sbatch.calls"));
}

TEST(CliStudySlurm, WithoutSlurmItSaysSoAndWritesNothing) {
  test::TempDir dir("cli-slurm-none");
  const auto file = dir.write("dem.toml", test::tiny_dem_case);
  const auto r = bedmix("study " + file.string() + " --vary particles.density=900,1000 --scheduler slurm --out " +
                            (dir / "s").string(),
                        "PATH=/nonexistent");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--scheduler slurm needs Slurm, but sbatch is not on PATH here"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("leave out --scheduler slurm"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "s"));
}

TEST(CliStudySlurm, AnSbatchFailureIsReportedWithItsMessage) {
  test::TempDir dir("cli-slurm-fail");
  const auto file = dir.write("dem.toml", test::tiny_dem_case);
  FakeSlurm slurm(dir.path());
  slurm.sbatch("", "sbatch: error: invalid partition specified: nosuch", 1);
  const auto r = bedmix("study " + file.string() + " --vary particles.density=900,1000 --scheduler slurm --partition nosuch --out " +
                            (dir / "s").string(),
                        slurm.env());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("sbatch failed (exit 1): sbatch: error: invalid partition specified: nosuch"), std::string::npos) << r.output;
  // The folder is written as a local study would write it; nothing is queued.
  ASSERT_TRUE(fs::exists(dir / "s" / "study.json"));
  const auto m = manifest(dir / "s");  // a named value: a range-for over a temporary's member would dangle
  for (const auto& c : m["cases"]) EXPECT_EQ(c["status"], "pending");
  EXPECT_FALSE(fs::exists(dir / "s" / "slurm" / "jobs.txt"));
}

TEST(CliStudySlurm, SubmitsTheUnfinishedCasesAsOneArrayAndEachTaskRunsItsCase) {
  test::TempDir dir("cli-slurm-submit");
  const auto file = dir.write("dem.toml", test::tiny_dem_case);
  const auto out = dir / "study";
  // Two of the four cases are finished by a local study first.
  ASSERT_EQ(bedmix("study " + file.string() + " --vary particles.density=900,1000 --out " + out.string()).exit_code, 0);
  FakeSlurm slurm(dir.path());
  slurm.sbatch("4242\n");
  slurm.squeue("");
  const std::string study = "study " + file.string() + " --vary particles.density=900,950,1000,1100 --out " + out.string() +
                            " --scheduler slurm --partition debug --time 00:10:00 --cpus-per-task 2 --mem 1G --account proj"
                            " --sbatch-arg=--qos=low --jobs 2";
  auto r = bedmix(study, slurm.env());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("submitted 2 of 4 cases"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("job array 4242 (tasks 1,3)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("squeue -j 4242"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bedmix report " + out.string()), std::string::npos) << r.output;

  const fs::path script = out / "slurm" / "study.sbatch";
  EXPECT_EQ(slurm.calls(), "--parsable " + script.string() + "\n");
  const std::string text = slurm.script();
  EXPECT_EQ(text, slurp(script));
  for (const std::string& line : std::vector<std::string>{
           "#SBATCH --array=1,3%2\n", "#SBATCH --output=" + (out / "slurm" / "%A_%a.log").string() + "\n",
        "#SBATCH --chdir=" + out.string() + "\n", "#SBATCH --partition=debug\n", "#SBATCH --time=00:10:00\n",
        "#SBATCH --cpus-per-task=2\n", "#SBATCH --mem=1G\n", "#SBATCH --account=proj\n", "#SBATCH --qos=low\n",
        "exec '" + fs::canonical(BEDMIX_BINARY).string() + "' study-task '" + out.string() + "' \"$SLURM_ARRAY_TASK_ID\"\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << "\nin\n" << text;

  auto m = manifest(out);
  ASSERT_EQ(m["cases"].size(), 4u);
  EXPECT_EQ(m["cases"][0]["status"], "done");
  EXPECT_EQ(m["cases"][1]["status"], "queued");
  EXPECT_EQ(m["cases"][1]["note"], "Slurm job 4242_1");
  EXPECT_EQ(m["cases"][2]["status"], "done");
  EXPECT_EQ(m["cases"][3]["status"], "queued");
  EXPECT_EQ(slurp(out / "slurm" / "jobs.txt").rfind("4242\t1,3\t", 0), 0u);

  // While Slurm still lists tasks of the job, the study is not submitted (nor run) again.
  slurm.squeue("4242_3\n");
  r = bedmix(study, slurm.env());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("Slurm job 4242 of this study still has tasks queued or running"), std::string::npos) << r.output;
  r = bedmix("study " + file.string() + " --vary particles.density=900,950,1000,1100 --out " + out.string(), slurm.env());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  slurm.squeue("");

  // Each array task: `bedmix study-task DIR INDEX`, as the script runs it.
  r = test::run_capturing(BEDMIX_BINARY, "study-task " + out.string() + " 1", slurm.env());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("case particles.density=950 (index 1 of the study in"), std::string::npos) << r.output;
  m = manifest(out);
  EXPECT_EQ(m["cases"][1]["status"], "done");
  EXPECT_EQ(m["cases"][3]["status"], "queued");  // another task's case: untouched
  EXPECT_TRUE(fs::exists(out / "particles.density=950" / "study_done"));
  EXPECT_TRUE(fs::exists(out / "particles.density=950" / "mixing_times.csv"));  // `bedmix mix` on the DEM dumps
  EXPECT_NE(slurp(out / "study.csv").find("particles.density=950,950,dem,done"), std::string::npos);
  EXPECT_EQ(test::run_capturing(BEDMIX_BINARY, "study-task " + out.string() + " 3", slurm.env()).exit_code, 0);
  EXPECT_EQ(test::run_capturing(BEDMIX_BINARY, "study-task " + out.string() + " 4", slurm.env()).exit_code, 2);

  // Everything finished: the same command submits nothing, and the report works on the folder.
  r = bedmix(study, slurm.env());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("all 4 cases in " + out.string() + "/ are finished; nothing submitted"), std::string::npos) << r.output;
  EXPECT_EQ(slurm.calls(), "--parsable " + script.string() + "\n");  // sbatch not called again
  m = manifest(out);
  for (const auto& c : m["cases"]) EXPECT_EQ(c["status"], "done");
  EXPECT_EQ(bedmix("report " + out.string()).exit_code, 0);

  // A later time.end continues every case from its checkpoint, as in a local study: all four are
  // submitted, and a task takes its case on to the new end.
  slurm.sbatch("4243\n");
  r = bedmix(study + " --set time.end=0.02", slurm.env());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("submitted 4 of 4 cases"), std::string::npos) << r.output;
  EXPECT_EQ(manifest(out)["cases"][0]["note"], "Slurm job 4243_0; continues from its checkpoint to time.end = 0.02 s");
  r = test::run_capturing(BEDMIX_BINARY, "study-task " + out.string() + " 0", slurm.env());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("resumed"), std::string::npos) << r.output;
  EXPECT_NE(slurp(out / "particles.density=900" / "case.toml").find("end = 0.02"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "particles.density=900" / "dump" / "particles_000010.lammpstrj"));
}

}  // namespace
}  // namespace bedmix

#pragma once
// `bedmix study --scheduler slurm`: the study's cases as one Slurm job array. The study folder is
// the one a local study writes (study.hpp); what this adds lives in its slurm/ subfolder:
//   slurm/study.sbatch      the batch script of the last submission (one array task per case to run;
//                           the array index is the case's index in study.json)
//   slurm/jobs.txt          one line per submission: job id, array indices, time (UTC)
//   slurm/<job>_<index>.log each array task's output (the case's own run.log is in its folder)
// Each task runs `bedmix study-task DIR INDEX` (cmd_study.cpp), which runs its one case by the
// local study's rules and records its end in study.json and study.csv under the study's lock.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace bedmix::cli {

/// The resources of each array task, as given on the command line (not given: Slurm's or the
/// site's default applies).
struct SlurmOptions {
  std::optional<std::string> partition;
  std::optional<std::string> time;  ///< --time, any form sbatch takes (HH:MM:SS, D-HH:MM, minutes)
  std::optional<int> cpus_per_task;
  std::optional<std::string> mem;   ///< --mem, e.g. 4G
  std::optional<std::string> account;
  std::vector<std::string> sbatch_args;  ///< further #SBATCH options, each one option (--qos=high)
  int max_running = 0;       ///< the array's "%N": at most N tasks at once (--jobs); 0 no limit
};

/// Checks the options (one word each, at least one CPU, an sbatch option for each --sbatch-arg);
/// input Error if bad.
void check_slurm_options(const SlurmOptions& options);

/// The absolute path of `program` on PATH, if it is there and executable.
std::optional<std::filesystem::path> find_on_path(const std::string& program);

/// sbatch on PATH, or an input Error saying that Slurm is not available here and what to do.
std::filesystem::path require_sbatch();

/// "0-2,5,7-8": Slurm's --array list of the indices (sorted, no repeats).
std::string array_ranges(const std::vector<std::size_t>& indices);

/// The batch script: #SBATCH lines from the options, then the task's command, `self study-task
/// DIR $SLURM_ARRAY_TASK_ID`. `dir` and `self` are absolute.
std::string slurm_script(const std::filesystem::path& self, const std::filesystem::path& dir,
                         const std::vector<std::size_t>& indices, const SlurmOptions& options);

/// Submits the script with `sbatch --parsable`; the job id. Runtime Error with sbatch's own message
/// (its stderr) if sbatch fails.
std::string submit_script(const std::filesystem::path& sbatch, const std::filesystem::path& script);

/// Appends the submission to DIR/slurm/jobs.txt.
void record_submission(const std::filesystem::path& dir, const std::string& job_id, const std::string& array);

/// The job id of the study's last submission whose tasks Slurm still lists as queued or running
/// (squeue), if any. Without a submission, or without squeue on PATH, none.
std::optional<std::string> active_submission(const std::filesystem::path& dir);

/// An exclusive lock on DIR/study.lock for as long as the object lives: the array tasks and the
/// submission read, change and write study.json under it, so that no update is lost.
class StudyLock {
 public:
  explicit StudyLock(const std::filesystem::path& dir);
  ~StudyLock();
  StudyLock(const StudyLock&) = delete;
  StudyLock& operator=(const StudyLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace bedmix::cli

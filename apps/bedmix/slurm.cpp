#include "slurm.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>

#include "core/error.hpp"
#include "core/strings.hpp"

extern char** environ;

namespace bedmix::cli {
namespace fs = std::filesystem;

namespace {

struct ProgramResult {
  int exit_code = -1;  ///< 128 + signal if killed
  std::string out, err;
};

/// Runs `argv` (argv[0] an absolute path) with stdin from /dev/null and returns its exit code,
/// stdout and stderr. Both pipes are drained together, so a chatty stderr cannot block it.
ProgramResult run_program(const std::vector<std::string>& args) {
  int out_pipe[2], err_pipe[2];
  if (pipe2(out_pipe, O_CLOEXEC) != 0) throw Error(std::string("pipe: ") + std::strerror(errno), args[0], "", ErrorKind::runtime);
  if (pipe2(err_pipe, O_CLOEXEC) != 0) {
    close(out_pipe[0]);
    close(out_pipe[1]);
    throw Error(std::string("pipe: ") + std::strerror(errno), args[0], "", ErrorKind::runtime);
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], STDERR_FILENO);
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0].c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out_pipe[1]);
  close(err_pipe[1]);
  ProgramResult r;
  if (rc != 0) {
    close(out_pipe[0]);
    close(err_pipe[0]);
    throw Error(fmt::format("cannot start {}: {}", args[0], std::strerror(rc)), args[0], "check that it is executable",
                ErrorKind::runtime);
  }
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&r.out, &r.err};
  int open_fds = 2;
  char buf[4096];
  while (open_fds > 0) {
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t got = read(fds[i].fd, buf, sizeof buf);
      if (got > 0) {
        sinks[i]->append(buf, static_cast<std::size_t>(got));
      } else if (got == 0 || errno != EINTR) {
        close(fds[i].fd);
        fds[i].fd = -1;  // poll ignores negative descriptors
        --open_fds;
      }
    }
  }
  for (auto& f : fds)
    if (f.fd >= 0) close(f.fd);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

/// A value for a #SBATCH line: double quotes keep a path with blanks in one argument (sbatch
/// unquotes them); a value holding a double quote cannot be written so and is refused.
std::string sbatch_value(const std::string& value, const std::string& what) {
  if (value.find('"') != std::string::npos)
    throw Error(what + " holds a double quote, which a #SBATCH line cannot carry", value, "choose a name without '\"'");
  if (value.find_first_of(" \t") == std::string::npos) return value;
  return "\"" + value + "\"";
}

/// Single quotes for the shell, ' written as '\''.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

void check_slurm_options(const SlurmOptions& o) {
  const auto one_line = [](const std::string& value, const std::string& option) {
    if (value.find_first_of("\n\r") != std::string::npos)
      throw Error(option + " holds a line break", option, "give the value on one line");
  };
  const auto one_word = [&](const std::string& value, const std::string& option, const std::string& example) {
    one_line(value, option);
    if (value.empty() || value.find_first_of(" \t\"") != std::string::npos)
      throw Error(fmt::format("{} needs a value without blanks or quotes, not '{}'", option, value), option + " " + value,
                  "e.g. " + option + " " + example);
  };
  if (o.partition) one_word(*o.partition, "--partition", "compute");
  if (o.time) one_word(*o.time, "--time", "02:00:00 (hours:minutes:seconds; sbatch also takes D-HH:MM:SS)");
  if (o.mem) one_word(*o.mem, "--mem", "4G");
  if (o.account) one_word(*o.account, "--account", "myproject");
  if (o.cpus_per_task && *o.cpus_per_task < 1)
    throw Error("--cpus-per-task must be at least 1", fmt::format("--cpus-per-task {}", *o.cpus_per_task), "e.g. --cpus-per-task 4");
  for (const auto& a : o.sbatch_args) {
    one_line(a, "--sbatch-arg");
    if (a.size() < 2 || a[0] != '-')
      throw Error(fmt::format("--sbatch-arg takes one sbatch option, e.g. --qos=high, not '{}'", a), "--sbatch-arg " + a,
                  "write the option with its value in one word: --sbatch-arg=--qos=high (repeat for more)");
  }
}

std::optional<fs::path> find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return std::nullopt;
  for (const auto& entry : split(path, ':')) {
    if (entry.empty()) continue;
    const fs::path candidate = fs::path(std::string(entry)) / program;
    if (access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate)) return fs::absolute(candidate);
  }
  return std::nullopt;
}

fs::path require_sbatch() {
  if (auto sbatch = find_on_path("sbatch")) return *sbatch;
  throw Error("--scheduler slurm needs Slurm, but sbatch is not on PATH here", "--scheduler slurm",
              "run the command on a machine of the cluster that submits jobs (where `sbatch` and `squeue` work; "
              "perhaps after `module load slurm`), or leave out --scheduler slurm to run the cases on this machine; "
              "tests/slurm/single_node.sh starts a one-node Slurm here to try it (docs/user-guide.md, "
              "\"Studies on a cluster\")");
}

std::string array_ranges(const std::vector<std::size_t>& indices) {
  std::string out;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += j == i ? fmt::format("{}", indices[i]) : fmt::format("{}-{}", indices[i], indices[j]);
    i = j + 1;
  }
  return out;
}

std::string slurm_script(const fs::path& self, const fs::path& dir, const std::vector<std::size_t>& indices,
                         const SlurmOptions& o) {
  std::string s;
  s += "#!/bin/bash\n";
  s += fmt::format("# Written by `bedmix study --scheduler slurm` for the study in {}:\n", dir.string());
  s += "# one array task per case still to run; the array index is the case's index in study.json.\n";
  s += "# To continue the study later, run the same `bedmix study` command again rather than this\n";
  s += "# script: it skips finished cases and continues stopped ones from their checkpoints.\n";
  std::string name = dir.filename().string();
  for (char& c : name)
    if (c == ' ' || c == '\t' || c == '"') c = '_';
  s += fmt::format("#SBATCH --job-name=bedmix-study-{}\n", name);
  std::string array = array_ranges(indices);
  if (o.max_running > 0) array += fmt::format("%{}", o.max_running);
  s += fmt::format("#SBATCH --array={}\n", array);
  s += fmt::format("#SBATCH --output={}\n", sbatch_value((dir / "slurm" / "%A_%a.log").string(), "the study folder's path"));
  s += fmt::format("#SBATCH --chdir={}\n", sbatch_value(dir.string(), "the study folder's path"));
  s += "#SBATCH --ntasks=1\n";
  if (o.partition) s += fmt::format("#SBATCH --partition={}\n", *o.partition);
  if (o.time) s += fmt::format("#SBATCH --time={}\n", *o.time);
  if (o.cpus_per_task) s += fmt::format("#SBATCH --cpus-per-task={}\n", *o.cpus_per_task);
  if (o.mem) s += fmt::format("#SBATCH --mem={}\n", *o.mem);
  if (o.account) s += fmt::format("#SBATCH --account={}\n", *o.account);
  for (const auto& a : o.sbatch_args) s += fmt::format("#SBATCH {}\n", a);
  s += "\n";
  s += "# The case's OpenMP threads are the CPUs Slurm gave the task, unless OMP_NUM_THREADS was set\n";
  s += "# when the study was submitted (sbatch passes the environment on).\n";
  s += "if [ -z \"${OMP_NUM_THREADS:-}\" ]; then export OMP_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\"; fi\n";
  s += "# exec: Slurm's SIGTERM (scancel, the time limit) reaches bedmix itself, which stops the case\n";
  s += "# with a checkpoint.\n";
  s += fmt::format("exec {} study-task {} \"$SLURM_ARRAY_TASK_ID\"\n", shell_quote(self.string()), shell_quote(dir.string()));
  return s;
}

std::string submit_script(const fs::path& sbatch, const fs::path& script) {
  const ProgramResult r = run_program({sbatch.string(), "--parsable", script.string()});
  const std::string err(trim(r.err));
  if (r.exit_code != 0)
    throw Error(fmt::format("sbatch failed (exit {}): {}", r.exit_code, err.empty() ? std::string("no message") : err),
                script.string(),
                "correct the Slurm options (--partition, --time, --cpus-per-task, --mem, --account, --sbatch-arg) for "
                "this cluster (`sinfo` lists its partitions), then run the same command again",
                ErrorKind::runtime);
  // --parsable prints "jobid" or "jobid;cluster".
  std::string id(trim(r.out));
  id = id.substr(0, id.find(';'));
  if (id.empty() || !parse_int(id))
    throw Error(fmt::format("sbatch gave no job id (it printed '{}'{})", std::string(trim(r.out)), err.empty() ? "" : ", " + err),
                script.string(), "check the cluster's Slurm with `squeue`", ErrorKind::runtime);
  return id;
}

void record_submission(const fs::path& dir, const std::string& job_id, const std::string& array) {
  const std::time_t now = std::time(nullptr);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  std::ofstream out(dir / "slurm" / "jobs.txt", std::ios::app);
  out << job_id << '\t' << array << '\t' << when << '\n';
  if (!out)
    throw Error("cannot write slurm/jobs.txt", (dir / "slurm" / "jobs.txt").string(),
                fmt::format("Slurm job {} was submitted; check the study folder's disk", job_id), ErrorKind::runtime);
}

std::optional<std::string> active_submission(const fs::path& dir) {
  std::ifstream in(dir / "slurm" / "jobs.txt");
  std::string line, last;
  while (std::getline(in, line))
    if (!trim(line).empty()) last = line;
  if (last.empty()) return std::nullopt;
  const std::string job = last.substr(0, last.find('\t'));
  const auto squeue = find_on_path("squeue");
  if (!squeue) return std::nullopt;
  // squeue lists the job's tasks still pending or running; a job that has ended is unknown to it
  // (an error, exit 1) or lists nothing.
  const ProgramResult r = run_program({squeue->string(), "-h", "-j", job, "-o", "%i"});
  if (r.exit_code == 0 && !trim(r.out).empty()) return job;
  return std::nullopt;
}

StudyLock::StudyLock(const fs::path& dir) {
  const fs::path file = dir / "study.lock";
  fd_ = open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw Error(fmt::format("cannot open the study's lock file: {}", std::strerror(errno)), file.string(),
                "check that the study folder is writable", ErrorKind::runtime);
  while (flock(fd_, LOCK_EX) != 0) {
    if (errno == EINTR) continue;
    const int e = errno;
    close(fd_);
    throw Error(fmt::format("cannot lock the study folder: {}", std::strerror(e)), file.string(),
                "the file system must support flock (local disks and NFSv4 do)", ErrorKind::runtime);
  }
}

StudyLock::~StudyLock() {
  if (fd_ >= 0) close(fd_);  // closing the descriptor releases the lock
}

}  // namespace bedmix::cli

#include "shard_executor.hpp"

#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/parallel_for.hpp"
#include "procspace/sampling/sampler.hpp"
#include "procspace/train/pipeline.hpp"
#include "progress.hpp"

extern char** environ;

namespace procspace::cli {
namespace {

class LocalExecutor : public ShardExecutor {
 public:
  LocalExecutor(int parallel, train::SlotPool* slots) : parallel_(parallel), slots_(slots) {}
  void run(const std::string&, const std::vector<ShardTask>& tasks) override {
    std::vector<const ShardTask*> missing;
    for (const ShardTask& task : tasks)
      if (!task.done()) missing.push_back(&task);
    parallel_for(static_cast<Eigen::Index>(missing.size()), parallel_, [&](Eigen::Index i) {
      const train::SlotLease lease(slots_, 1);
      missing[static_cast<size_t>(i)]->run();
    });
  }
  int width() const override { return parallel_; }

 private:
  int parallel_;
  train::SlotPool* slots_;
};

struct CommandResult {
  int code = -1;       // -1: it could not run or did not exit normally
  std::string output;  // stdout and stderr
};

// Runs argv (searched on PATH) and waits for it.
CommandResult run_command(const std::vector<std::string>& argv) {
  int fds[2];
  if (::pipe(fds) != 0) throw IoError(fmt::format("cannot run {}: no pipe", argv.at(0)));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  CommandResult r;
  if (spawned != 0) {
    ::close(fds[0]);
    r.output = std::strerror(spawned);
    return r;
  }
  char buffer[4096];
  ssize_t n = 0;
  while ((n = ::read(fds[0], buffer, sizeof buffer)) > 0) r.output.append(buffer, static_cast<size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string trimmed(std::string text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  const size_t start = text.find_first_not_of(" \t\n");
  return start == std::string::npos ? std::string() : text.substr(start);
}

// A Slurm command that must succeed: its output, or Error with what it said.
std::string slurm(const std::vector<std::string>& argv) {
  const CommandResult r = run_command(argv);
  if (r.code != 0)
    throw Error(fmt::format("{} failed{}: {}", argv[0], r.code < 0 ? " to run (is Slurm installed?)" : "",
                            trimmed(r.output)));
  return trimmed(r.output);
}

// One word for a POSIX shell: single-quoted, a ' as '\''.
std::string shell_word(const std::string& word) {
  std::string quoted = "'";
  for (char ch : word) quoted += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return quoted + "'";
}

// The last non-empty line of a log, or why there is none.
std::string last_line(const std::string& path) {
  std::ifstream in(path);
  if (!in) return "no log written";
  std::string line, last;
  while (std::getline(in, line))
    if (!trimmed(line).empty()) last = trimmed(line);
  return last.empty() ? "empty log" : last;
}

class SlurmExecutor : public ShardExecutor {
 public:
  explicit SlurmExecutor(SlurmOptions options) : options_(std::move(options)) {}

  void run(const std::string& stage, const std::vector<ShardTask>& tasks) override {
    std::vector<const ShardTask*> missing;
    for (const ShardTask& task : tasks)
      if (!task.done()) missing.push_back(&task);
    if (missing.empty()) return;
    std::filesystem::create_directories(options_.log_dir);
    const std::string script = (std::filesystem::path(options_.log_dir) / (stage + ".sh")).string();
    std::string text =
        fmt::format("#!/bin/sh\n# procspace pipeline: stage {}, one shard per array task\n", stage);
    text += "case \"$SLURM_ARRAY_TASK_ID\" in\n";
    for (size_t i = 0; i < missing.size(); ++i) {
      std::string line = shell_word(options_.binary);
      for (const std::string& arg : missing[i]->command) line += " " + shell_word(arg);
      text += fmt::format("  {}) exec {} ;;\n", i, line);
    }
    text += "esac\necho \"no shard for array task $SLURM_ARRAY_TASK_ID\" >&2\nexit 2\n";
    write_file_atomically(script, text);

    std::vector<std::string> sbatch{"sbatch", "--parsable", "--job-name=procspace-" + stage,
                                    "--cpus-per-task=1",
                                    "--output=" + options_.log_dir + "/" + stage + "-%A_%a.log"};
    sbatch.push_back(fmt::format("--array=0-{}{}", missing.size() - 1,
                                 options_.max_jobs > 0 ? fmt::format("%{}", options_.max_jobs) : ""));
    if (!options_.partition.empty()) sbatch.push_back("--partition=" + options_.partition);
    sbatch.push_back(script);
    const std::string reply = slurm(sbatch);
    const std::string job = reply.substr(0, reply.find(';'));
    fmt::print("  {}: {} shard{} as Slurm job array {} (logs: {}/{}-{}_*.log)\n", stage, missing.size(),
               missing.size() == 1 ? "" : "s", job, options_.log_dir, stage, job);
    std::fflush(stdout);
    wait_for(job);

    constexpr size_t kNamed = 3;  // failed tasks named with their log; the rest are counted
    std::vector<std::string> failed;
    size_t failures = 0;
    for (size_t i = 0; i < missing.size(); ++i)
      if (!missing[i]->done() && ++failures <= kNamed) {
        const std::string log = fmt::format("{}/{}-{}_{}.log", options_.log_dir, stage, job, i);
        failed.push_back(fmt::format("{} (log {}: {})", missing[i]->label, log, last_line(log)));
      }
    if (failures > kNamed) failed.push_back(fmt::format("{} more, logs beside them", failures - kNamed));
    if (failures > 0)
      throw Error(
          fmt::format("{}: {} of {} shards failed on Slurm: {}; fix and run the pipeline again, the "
                      "finished shards are kept",
                      stage, failures, missing.size(), fmt::join(failed, "; ")));
  }

  int width() const override { return options_.max_jobs > 0 ? std::min(options_.max_jobs, 4) : 4; }

 private:
  // Polls squeue until no task of `job` is pending or running, saying every 30 s what its tasks wait for;
  // Ctrl-C cancels the job (scancel).
  static void wait_for(const std::string& job) {
    const auto start = std::chrono::steady_clock::now();
    auto next_report = start + std::chrono::seconds(30);
    for (;;) {
      try {
        check_cancel("Slurm job " + job);
      } catch (const CancelledError&) {
        run_command({"scancel", job});
        throw;
      }
      const CommandResult r = run_command({"squeue", "--noheader", "--jobs=" + job, "--format=%T (%r)"});
      if (r.code != 0 && r.output.find("Invalid job id") == std::string::npos)
        throw Error(fmt::format("squeue failed while waiting for Slurm job {}: {}", job, trimmed(r.output)));
      if (r.code != 0 || trimmed(r.output).empty()) return;
      if (std::chrono::steady_clock::now() >= next_report) {
        std::map<std::string, int> states;  // "PENDING (Resources)" -> tasks (a pending range counts once)
        std::istringstream lines(r.output);
        for (std::string line; std::getline(lines, line);)
          if (!trimmed(line).empty()) ++states[trimmed(line)];
        std::string summary;
        for (const auto& [state, count] : states)
          summary += fmt::format("{}{} {}", summary.empty() ? "" : ", ", count, state);
        fmt::print("  waiting {} s for Slurm job {}: {}\n",
                   std::chrono::duration_cast<std::chrono::seconds>(std::chrono::steady_clock::now() - start)
                       .count(),
                   job, summary);
        std::fflush(stdout);
        next_report += std::chrono::seconds(30);
      }
      std::this_thread::sleep_for(std::chrono::seconds(1));
    }
  }

  SlurmOptions options_;
};

}  // namespace

std::unique_ptr<ShardExecutor> local_executor(int parallel, train::SlotPool* slots) {
  return std::make_unique<LocalExecutor>(parallel, slots);
}

std::unique_ptr<ShardExecutor> slurm_executor(const SlurmOptions& options) {
  return std::make_unique<SlurmExecutor>(options);
}

}  // namespace procspace::cli

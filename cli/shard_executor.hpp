// Where `procspace pipeline` computes the shards of its parallel stages (train/shards.hpp): in this process
// (--executor local), or as one Slurm job array per batch (--executor slurm), each task a plain `procspace`
// shard command writing its file into the shared output folder (docs/SCALING.md).
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace procspace::train {
class SlotPool;
}

namespace procspace::cli {

struct ShardTask {
  std::string label;                 // "cv fold 3/10 params", for messages
  std::vector<std::string> command;  // `procspace` arguments that compute it in a fresh process
  std::function<void()> run;         // computes it in this process
  std::function<bool()> done;        // whether its file holds its result
};

class ShardExecutor {
 public:
  virtual ~ShardExecutor() = default;
  // Computes every task of `stage` whose done() is false. Throws Error naming each task that is still not
  // done afterwards (with its log where it ran elsewhere), CancelledError on Ctrl-C; what is done stays.
  virtual void run(const std::string& stage, const std::vector<ShardTask>& tasks) = 0;
  // Independent tasks worth starting at once (a batch of the c search's candidates).
  virtual int width() const = 0;
};

// Runs the tasks in this process, `parallel` at a time, each holding one slot of `slots` where given (the
// pipeline's budget, shared with the stages running beside; it must outlive the executor).
std::unique_ptr<ShardExecutor> local_executor(int parallel, train::SlotPool* slots = nullptr);

struct SlurmOptions {
  std::string partition;  // sbatch --partition (empty: the cluster's default)
  int max_jobs = 0;       // array tasks running at once (0: as many as Slurm starts)
  std::string log_dir;    // batch scripts and one log per task: STAGE-JOBID_INDEX.log
  std::string binary;     // the procspace that tasks run (on the shared file system)
};
// Submits each batch as `sbatch --array` of the tasks' commands and waits for it (squeue, every second).
std::unique_ptr<ShardExecutor> slurm_executor(const SlurmOptions& options);

}  // namespace procspace::cli

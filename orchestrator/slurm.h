// Slurm as talusd's Slurm backend uses it (slurm_backend.h): the three commands, run as
// processes (command.h), their arguments built and their output parsed here and nowhere else.
//   sbatch  one job array per batch of attempts (a script that runs `talus-engine task` on its
//           manifest line, engine/app/task.h), named so that one squeue finds all of ours;
//   squeue  the state of every task of ours, one call per poll (never one per job);
//   scancel the tasks of a cancelled campaign, one call per batch;
//   sacct   the final state of the tasks squeue no longer lists, one call per poll, when the
//           cluster keeps accounting. Without it (no slurmdbd: sacct answers "accounting storage
//           is disabled") such a task is resolved from the files it leaves (its answer, its exit
//           file) alone: slurm_backend.h.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace talus::orch {

struct SlurmSettings {
  std::string partition, account, qos;     // "" : the cluster's default
  int cpus_per_task = 1;
  int time_limit_minutes = 0;              // 0: the partition's default
  std::vector<std::string> sbatch_args;    // passed through, in order, before the script
  double command_timeout = 60;             // [s] for one sbatch / squeue / scancel
  std::string job_name = "talus";          // every array of this talusd (squeue finds them by it)
};

// What one squeue line says of one task.
struct SlurmTaskState {
  std::string state;  // PENDING, RUNNING, COMPLETING, ... (squeue %T)
  std::string node;   // "" while pending
  std::string reason; // why pending, or the node failure reason
};

// Whether a task in this squeue state is over (COMPLETED, FAILED, CANCELLED, TIMEOUT, NODE_FAIL,
// PREEMPTED, BOOT_FAIL, OUT_OF_MEMORY, DEADLINE): squeue --states=all lists such a task until
// Slurm forgets it (MinJobAge, 300 s by default).
bool slurm_final(const std::string& state);

// "<array job id>_<task index>": how Slurm names one task of an array.
std::string slurm_task_id(const std::string& array_job, int task);

// Submits the array of `tasks` tasks (indices 0 .. tasks - 1) running `script`, at most
// `throttle` at once (0: no limit), its output in `log_pattern`, after the jobs `after_ok`
// succeeded (a failed one cancels the array: --kill-on-invalid-dep). The array's job id, or
// nullopt with the reason in `error`.
std::optional<std::string> sbatch_array(const SlurmSettings& s, const std::string& script, int tasks, int throttle,
                                        const std::string& log_pattern, const std::vector<std::string>& after_ok,
                                        std::string* error);
// Submits one job running `script` with `args`, its output in `log`. Its job id, or nullopt.
std::optional<std::string> sbatch_job(const SlurmSettings& s, const std::string& script,
                                      const std::vector<std::string>& args, const std::string& log, std::string* error);

// Every task of our arrays Slurm lists now, ended ones included, by slurm_task_id (pending ranges
// expanded). nullopt
// (reason in `error`) when squeue could not answer: nothing is known then, nothing is resolved.
std::optional<std::map<std::string, SlurmTaskState>> squeue_tasks(const SlurmSettings& s, std::string* error);
// Parses squeue's output for the format squeue_tasks asks for ("%i|%T|%N|%r", one line a task).
std::map<std::string, SlurmTaskState> parse_squeue(const std::string& out);

// The state sacct recorded for these tasks (slurm_task_id), in one call: final states of tasks
// Slurm's controller forgot, by slurm_task_id (the reason holds "exit code N:S"). nullopt with
// the reason in `error` when sacct did not answer; `no_accounting` then tells whether the cluster
// keeps no accounting at all (asking again is useless).
std::optional<std::map<std::string, SlurmTaskState>> sacct_tasks(const SlurmSettings& s,
                                                                 const std::vector<std::string>& tasks,
                                                                 bool* no_accounting, std::string* error);
// Parses sacct's output for the format sacct_tasks asks for (--parsable2, JobID|State|NodeList|
// ExitCode, one line an allocation; steps' lines, "<id>.batch", skipped).
std::map<std::string, SlurmTaskState> parse_sacct(const std::string& out);

// The CPUs of the partition's nodes (sinfo %C's total; the default partition when none is set),
// or nullopt (reason in `error`).
std::optional<int> sinfo_cpus(const SlurmSettings& s, std::string* error);

// scancel of these tasks (slurm_task_id), in one call. False with the reason in `error`.
bool scancel_tasks(const SlurmSettings& s, const std::vector<std::string>& tasks, std::string* error);

}  // namespace talus::orch

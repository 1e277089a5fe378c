// One short external command run to its end: argv (searched on PATH), no stdin, stdout and
// stderr captured, a deadline after which it is killed. For the batch scheduler's commands
// (sbatch, squeue, scancel: slurm.h), never for the engine (worker_process.h).
#pragma once
#include <map>
#include <string>
#include <vector>

namespace talus::orch {

struct CommandResult {
  int status = -1;         // exit status; -1: it could not start, was killed or timed out
  std::string out, err;    // what it wrote
  std::string failure;     // "" when it ran to an exit status; else how it ended
  bool ok() const { return status == 0; }
};

// `env`: variables set for the command on top of talusd's environment.
// `text` without its trailing newlines and spaces (a command's output, a one-line file).
std::string trimmed(std::string text);

CommandResult run_command(const std::vector<std::string>& argv, double timeout_seconds,
                          const std::map<std::string, std::string>& env = {});

}  // namespace talus::orch

// Slurm's commands (slurm.h).
#include "slurm.h"

#include <sstream>

#include "command.h"

namespace talus::orch {

namespace {

std::string what_failed(const char* command, const CommandResult& r) {
  if (!r.failure.empty()) return r.failure;
  return std::string(command) + " exited with " + std::to_string(r.status) + ": " + trimmed(r.err);
}

}  // namespace

bool slurm_final(const std::string& state) {
  for (const char* f : {"COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "NODE_FAIL", "PREEMPTED", "BOOT_FAIL",
                        "OUT_OF_MEMORY", "DEADLINE"})
    if (state == f) return true;
  return false;
}

std::string slurm_task_id(const std::string& array_job, int task) { return array_job + "_" + std::to_string(task); }

namespace {

// sbatch with our settings, `extra` options, the script and its arguments: the job id, or nullopt.
std::optional<std::string> sbatch(const SlurmSettings& s, const std::vector<std::string>& extra, const std::string& script,
                                  const std::vector<std::string>& args, const std::string& log, std::string* error) {
  std::vector<std::string> argv = {"sbatch", "--parsable", "--job-name=" + s.job_name, "--output=" + log,
                                   "--cpus-per-task=" + std::to_string(s.cpus_per_task)};
  argv.insert(argv.end(), extra.begin(), extra.end());
  if (!s.partition.empty()) argv.push_back("--partition=" + s.partition);
  if (!s.account.empty()) argv.push_back("--account=" + s.account);
  if (!s.qos.empty()) argv.push_back("--qos=" + s.qos);
  if (s.time_limit_minutes > 0) argv.push_back("--time=" + std::to_string(s.time_limit_minutes));
  argv.insert(argv.end(), s.sbatch_args.begin(), s.sbatch_args.end());
  argv.push_back(script);
  argv.insert(argv.end(), args.begin(), args.end());
  const CommandResult r = run_command(argv, s.command_timeout);
  if (!r.ok()) {
    if (error) *error = what_failed("sbatch", r);
    return std::nullopt;
  }
  // --parsable: "<job id>" or "<job id>;<cluster>".
  std::string id = trimmed(r.out);
  id = id.substr(0, id.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    if (error) *error = "sbatch answered no job id: " + trimmed(r.out);
    return std::nullopt;
  }
  return id;
}

}  // namespace

std::optional<std::string> sbatch_array(const SlurmSettings& s, const std::string& script, int tasks, int throttle,
                                        const std::string& log_pattern, const std::vector<std::string>& after_ok,
                                        std::string* error) {
  std::vector<std::string> extra = {"--array=0-" + std::to_string(tasks - 1) +
                                    (throttle > 0 ? "%" + std::to_string(throttle) : "")};
  if (!after_ok.empty()) {
    std::string dep = "--dependency=afterok";
    for (const std::string& id : after_ok) dep += ":" + id;
    extra.push_back(dep);
    extra.push_back("--kill-on-invalid-dep=yes");
  }
  return sbatch(s, extra, script, {}, log_pattern, error);
}

std::optional<std::string> sbatch_job(const SlurmSettings& s, const std::string& script,
                                      const std::vector<std::string>& args, const std::string& log, std::string* error) {
  return sbatch(s, {}, script, args, log, error);
}

namespace {

// The four '|'-separated fields of one line of squeue or sacct output (the last one may hold
// bars), or fewer when the line has fewer.
std::vector<std::string> four_fields(const std::string& line) {
  std::vector<std::string> f;
  std::size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t bar = line.find('|', start);
    if (bar == std::string::npos) return f;
    f.push_back(line.substr(start, bar - start));
    start = bar + 1;
  }
  f.push_back(line.substr(start));
  return f;
}

}  // namespace

std::map<std::string, SlurmTaskState> parse_squeue(const std::string& out) {
  std::map<std::string, SlurmTaskState> tasks;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    const std::vector<std::string> f = four_fields(trimmed(line));
    if (f.size() != 4) continue;
    tasks[f[0]] = {f[1], f[2] == "(null)" ? "" : f[2], f[3] == "None" ? "" : f[3]};
  }
  return tasks;
}

std::map<std::string, SlurmTaskState> parse_sacct(const std::string& out) {
  std::map<std::string, SlurmTaskState> tasks;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    const std::vector<std::string> f = four_fields(trimmed(line));
    if (f.size() != 4 || f[0].find('.') != std::string::npos) continue;  // a step's line
    // "CANCELLED by 1000": the state is the first word.
    const std::string state = f[1].substr(0, f[1].find(' '));
    const std::string node = f[2] == "None assigned" ? "" : f[2];
    tasks[f[0]] = {state, node, f[3].empty() ? "" : "exit code " + f[3]};
  }
  return tasks;
}

std::optional<std::map<std::string, SlurmTaskState>> squeue_tasks(const SlurmSettings& s, std::string* error) {
  const CommandResult r =
      run_command({"squeue", "--noheader", "--array", "--states=all", "--name=" + s.job_name, "--format=%i|%T|%N|%r"},
                  s.command_timeout);
  if (!r.ok()) {
    if (error) *error = what_failed("squeue", r);
    return std::nullopt;
  }
  return parse_squeue(r.out);
}

std::optional<std::map<std::string, SlurmTaskState>> sacct_tasks(const SlurmSettings& s,
                                                                 const std::vector<std::string>& tasks,
                                                                 bool* no_accounting, std::string* error) {
  if (no_accounting) *no_accounting = false;
  if (tasks.empty()) return std::map<std::string, SlurmTaskState>{};
  std::string list;
  for (const std::string& t : tasks) list += (list.empty() ? "" : ",") + t;
  const CommandResult r = run_command(
      {"sacct", "--noheader", "--parsable2", "--allocations", "--jobs=" + list, "--format=JobID,State,NodeList,ExitCode"},
      s.command_timeout);
  if (!r.ok()) {
    if (no_accounting) *no_accounting = r.err.find("accounting storage is disabled") != std::string::npos;
    if (error) *error = what_failed("sacct", r);
    return std::nullopt;
  }
  return parse_sacct(r.out);
}

std::optional<int> sinfo_cpus(const SlurmSettings& s, std::string* error) {
  std::vector<std::string> argv = {"sinfo", "--noheader", "--format=%C"};
  if (!s.partition.empty()) argv.push_back("--partition=" + s.partition);
  const CommandResult r = run_command(argv, s.command_timeout);
  if (!r.ok()) {
    if (error) *error = what_failed("sinfo", r);
    return std::nullopt;
  }
  // One line per partition: allocated/idle/other/total.
  int total = 0;
  std::istringstream lines(r.out);
  std::string line;
  while (std::getline(lines, line)) {
    const std::size_t slash = line.rfind('/');
    if (slash == std::string::npos) continue;
    try {
      total += std::stoi(line.substr(slash + 1));
    } catch (const std::exception&) {
    }
  }
  if (total <= 0) {
    if (error) *error = "sinfo listed no CPUs: " + trimmed(r.out);
    return std::nullopt;
  }
  return total;
}

bool scancel_tasks(const SlurmSettings& s, const std::vector<std::string>& tasks, std::string* error) {
  if (tasks.empty()) return true;
  std::vector<std::string> argv = {"scancel"};
  argv.insert(argv.end(), tasks.begin(), tasks.end());
  const CommandResult r = run_command(argv, s.command_timeout);
  if (!r.ok()) {
    if (error) *error = what_failed("scancel", r);
    return false;
  }
  return true;
}

}  // namespace talus::orch

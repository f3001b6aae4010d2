// The Slurm backend: the sweep as a job-array script, submitted with sbatch, and what is queued.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <pwd.h>
#include <set>
#include <signal.h>
#include <sstream>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "config/yaml_reader.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/read_file.h"
#include "core/strings.h"
#include "sweep/runner.h"
#include "train/run_lock.h"

namespace caerl::sweep {

namespace fs = std::filesystem;

namespace {

// "0-3,5,7-9"
std::string index_ranges(const std::vector<std::size_t>& idx) {
  std::string out;
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && idx[j + 1] == idx[j] + 1) ++j;
    if (!out.empty()) out += ",";
    out += std::to_string(idx[i]);
    if (j > i) out += "-" + std::to_string(idx[j]);
    i = j + 1;
  }
  return out;
}

}  // namespace

void check_slurm_options(const Sweep& s, const std::string& root_dir) {
  const SlurmOptions& so = s.slurm;
  const std::string root = fs::absolute(root_dir).string();
  std::string bad;
  const auto check = [&](const std::string& what, const std::string& problem) {
    if (!problem.empty()) bad += "\n  " + what + ": " + problem;
  };
  check("sweep.slurm.mem (--mem)", config::sbatch_word()(so.mem));
  check("sweep.slurm.time (--time)", config::sbatch_word()(so.time));
  check("sweep.slurm.partition (--partition)", config::sbatch_word(true)(so.partition));
  check("sweep.slurm.account (--account)", config::sbatch_word(true)(so.account));
  check("sweep.slurm.extra (--sbatch)", config::sbatch_line()(so.extra));
  check("the sweep directory (--out), written into #SBATCH --output",
        config::sbatch_word()(root).empty() && root.find('%') == std::string::npos
            ? ""
            : "a path with spaces, line breaks or '%' (sbatch expands it): '" + root + "'");
  CAERL_CHECK(bad.empty(), s.file, ": cannot write the Slurm job script; nothing was written:", bad);
}

namespace {

// what a command run through the shell printed (its stdout, and stderr where it redirects it)
struct ShellOutput {
  bool started = false;  // false: the shell could not be started (errno says why)
  int status = -1;       // pclose's status
  std::string text;
};
ShellOutput shell_output(const std::string& cmd) {
  ShellOutput r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  r.started = true;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) r.text += buf;
  r.status = ::pclose(p);
  return r;
}

// the name of the sweep's Slurm jobs (squeue shows it; queued_plans() matches it)
std::string slurm_job_name(const Sweep& s) { return "caerl-" + s.experiment; }

// the runs the tasks of earlier submissions (slurm/job_ids.txt; each job's <job>.runs maps task
// indices to "name plan") still hold in the queue (pending, running, ...), each with the plan ids
// its queued tasks were submitted with. `note` says why it could not tell (no squeue): those runs
// are then submitted again. Only jobs named `job_name` count: an id in job_ids.txt that Slurm has
// since given to another job of the user (a cluster reset restarts the ids) is not ours
std::map<std::string, std::set<std::string>> queued_plans(const fs::path& dir, const std::string& job_name,
                                                          std::string& note) {
  std::map<std::string, std::set<std::string>> out;
  std::set<std::string> jobs;
  {
    // the sweep root's own files, read as every file caerl reads: regular files only
    std::istringstream ids(read_file_if_exists((dir / "job_ids.txt").string(), "", 16ull << 20).value_or(""));
    for (std::string line; std::getline(ids, line);) {
      if (!trim(line).empty()) jobs.insert(trim(line));
    }
  }
  if (jobs.empty()) return out;
  const struct passwd* pw = ::getpwuid(::geteuid());
  const std::string user = pw != nullptr ? pw->pw_name : std::to_string(::geteuid());
  const std::string cmd = "squeue -h -r -o '%i %T %j' -u " + shell_quote(user) + " 2>&1";
  const ShellOutput q = shell_output(cmd);
  const std::string& text = q.text;
  if (q.status != 0) {
    note = "cannot ask squeue which tasks of the earlier submissions (" + (dir / "job_ids.txt").string() +
           ") are still queued (" + trim(text).substr(0, 200) +
           "): their runs are submitted again (a duplicate "
           "task exits when it finds its run taken or done)";
    return out;
  }
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> runs_of;  // job -> (name, plan) by index
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream fields(line);
    std::string id, state, listed_name;
    fields >> id >> state;
    std::getline(fields >> std::ws, listed_name);  // the job name, last: it may hold spaces
    if (listed_name != job_name) continue;
    // a task that will still start or is running (not one COMPLETING after it ended)
    static const std::set<std::string> kLive = {"PENDING",      "RUNNING",     "CONFIGURING", "REQUEUED",
                                                "REQUEUE_HOLD", "REQUEUE_FED", "RESIZING",    "SUSPENDED"};
    if (!kLive.count(state)) continue;
    const auto us = id.find('_');
    if (us == std::string::npos || !jobs.count(id.substr(0, us))) continue;
    const std::string job = id.substr(0, us);
    char* end = nullptr;
    const long index = std::strtol(id.c_str() + us + 1, &end, 10);
    if (end == id.c_str() + us + 1 || index < 0) continue;  // "123_[0-4]": a range squeue did not expand
    auto [it, fresh] = runs_of.try_emplace(job);
    if (fresh) {
      std::istringstream f(read_file_if_exists((dir / (job + ".runs")).string(), "", 64ull << 20).value_or(""));
      for (std::string name, plan; f >> name >> plan;) it->second.emplace_back(name, plan);
    }
    if (static_cast<std::size_t>(index) >= it->second.size()) continue;
    const auto& [name, plan] = it->second[static_cast<std::size_t>(index)];
    out[name].insert(plan);
  }
  return out;
}

}  // namespace

int run_slurm(const Sweep& s, const SlurmRunOptions& o) {
  const fs::path root = fs::absolute(o.root);
  const fs::path dir = root / "slurm";
  std::error_code ec;
  fs::create_directories(dir, ec);
  CAERL_CHECK(!ec, dir.string(), ": cannot create: ", ec.message());

  // runs whose task of an earlier submission is still queued with the same plan are not
  // submitted twice (a task with another plan refuses to start: its run is submitted again)
  std::string queue_note;
  const std::map<std::string, std::set<std::string>> queued = queued_plans(dir, slurm_job_name(s), queue_note);
  std::vector<std::string> plans;  // plan_id of each run, in the order of s.runs
  for (const Run& r : s.runs) plans.push_back(plan_id(r.config));
  if (!queue_note.empty()) std::printf("caerl sweep: warning: %s\n", queue_note.c_str());
  std::vector<std::size_t> todo;
  int busy = 0, in_queue = 0;
  for (std::size_t i = 0; i < s.runs.size(); ++i) {
    const RunStatus st = read_status(run_dir(root.string(), s.runs[i]), s.runs[i].config.train.total_steps);
    if (st.state == "done") continue;
    if (st.state == "running") {
      ++busy;
      continue;
    }
    if (const auto q = queued.find(s.runs[i].name); q != queued.end() && q->second.count(plans[i])) {
      ++in_queue;
      continue;
    }
    todo.push_back(i);
  }
  std::printf(
      "caerl sweep %s (slurm): %zu runs, %zu to submit, %d running elsewhere, %d queued in Slurm already, "
      "%zu done\n",
      s.file.c_str(), s.runs.size(), todo.size(), busy, in_queue,
      s.runs.size() - todo.size() - static_cast<std::size_t>(busy) - static_cast<std::size_t>(in_queue));
  if (todo.empty()) return 0;

  const SlurmOptions& so = s.slurm;
  check_slurm_options(s, root.string());
  const std::string caerl = !so.caerl.empty() ? so.caerl : o.caerl;
  // one job array per distinct cpu count (sweep.slurm.cpus, or each run's train.threads x
  // train.critic_threads): a one-core run does not ask for the cores of a two-core one
  std::map<std::int64_t, std::vector<std::size_t>> by_cpus;
  for (std::size_t i : todo) by_cpus[so.cpus != 0 ? so.cpus : config::cores_per_run(s.runs[i].config)].push_back(i);
  // sweep.sbatch, or sweep_cpus<N>.sbatch when there are several
  const auto script_for = [&](std::int64_t cpus) {
    return dir / (by_cpus.size() == 1 ? std::string("sweep.sbatch") : "sweep_cpus" + std::to_string(cpus) + ".sbatch");
  };
  // the scripts of an earlier submission go: which files there are depends on the runs left
  std::vector<fs::path> old_scripts;
  for (const auto& f : fs::directory_iterator(dir, ec)) {
    if (f.path().filename().string().rfind("sweep", 0) == 0 && f.path().extension() == ".sbatch") {
      old_scripts.push_back(f.path());
    }
  }
  for (const auto& f : old_scripts) fs::remove(f, ec);
  for (const auto& [cpus, tasks] : by_cpus) {
    const fs::path script = script_for(cpus);
    std::ofstream f(script);
    f << "#!/bin/bash\n"
      << "# written by `caerl sweep " << s.file << " --backend slurm`: one array task per run;\n"
      << "# each runs `caerl train` on its resolved config (resumes from its checkpoint if any)\n"
      << "#SBATCH --job-name=" << slurm_job_name(s) << "\n"
      << "#SBATCH --array=" << index_ranges(tasks) << (o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : "")
      << "\n"
      << "#SBATCH --ntasks=1\n"
      << "#SBATCH --cpus-per-task=" << cpus << "\n"
      << "#SBATCH --mem=" << so.mem << "\n"
      << "#SBATCH --time=" << so.time << "\n"
      << "#SBATCH --output=" << (dir / "%A_%a.out").string()
      << "\n"
      // SIGTERM two minutes before the time limit: the trainer checkpoints and exits
      << "#SBATCH --signal=B:TERM@120\n";
    if (!so.partition.empty()) f << "#SBATCH --partition=" << so.partition << "\n";
    if (!so.account.empty()) f << "#SBATCH --account=" << so.account << "\n";
    for (const auto& e : so.extra) f << "#SBATCH " << e << "\n";
    // each task's run and the plan it was submitted with (caerl train --plan refuses a config
    // that another sweep invocation rewrote while the task was pending)
    f << "set -euo pipefail\nruns=(\n";
    for (const Run& r : s.runs) f << "  " << shell_quote(r.name) << "\n";
    f << ")\nplans=(\n";
    for (const auto& plan : plans) f << "  " << plan << "\n";
    f << ")\nroot=" << shell_quote(root.string()) << "\n"
      << "name=${runs[$SLURM_ARRAY_TASK_ID]}\n"
      << "echo \"caerl sweep task $SLURM_ARRAY_TASK_ID: $name on $(hostname)\"\n"
      << "exec " << shell_quote(caerl) << " train \"$root/configs/$name.yaml\" --out \"$root/$name\" --quiet"
      << " --plan \"${plans[$SLURM_ARRAY_TASK_ID]}\"\n";
    CAERL_CHECK(f.good(), script.string(), ": write failed");
    f.close();
    fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add, ec);
  }
  if (!o.submit) {
    for (const auto& [cpus, tasks] : by_cpus) {
      std::printf(
          "caerl sweep: wrote %s (%zu array tasks, %lld cpus each); not submitted (--no-submit). Submit "
          "with: sbatch %s\n",
          script_for(cpus).c_str(), tasks.size(), static_cast<long long>(cpus), script_for(cpus).c_str());
    }
    return 0;
  }
  // the task index -> run (and plan) map, the same for every array of this call (indices are
  // into s.runs), written beside each job for the next invocation's queue look
  std::ostringstream runs_map;
  for (std::size_t i = 0; i < s.runs.size(); ++i) runs_map << s.runs[i].name << " " << plans[i] << "\n";
  bool submitted_before = false;  // an earlier array of this call
  for (const auto& [cpus, tasks] : by_cpus) {
    const fs::path script = script_for(cpus);
    const std::string cmd = "sbatch --parsable " + shell_quote(script.string()) + " 2>&1";
    const ShellOutput sb = shell_output(cmd);
    CAERL_CHECK(sb.started, "cannot run sbatch: ", std::strerror(errno));
    const int rc = sb.status;
    const std::string out = trim(sb.text);
    if (rc != 0) {
      const bool missing = WIFEXITED(rc) && WEXITSTATUS(rc) == 127;
      throw Error("sbatch failed" + std::string(missing ? " (is Slurm installed? sbatch is not on PATH)" : "") + ": " +
                  out + "\n  the script is " + script.string() + "; --no-submit writes it without submitting" +
                  (submitted_before
                       ? " (the arrays before it were submitted, " + dir.string() +
                             "/job_ids.txt: scancel them before re-running, or their runs are queued twice)"
                       : ""));
    }
    const std::string job = out.substr(0, out.find(';'));
    write_file_atomically((dir / (job + ".runs")).string(), runs_map.str());
    std::ofstream(dir / "job_ids.txt", std::ios::app) << job << "\n";
    std::printf("caerl sweep: submitted job array %s (%zu tasks, %lld cpus each): %s\n", job.c_str(), tasks.size(),
                static_cast<long long>(cpus), script.c_str());
    submitted_before = true;
  }
  std::printf("  progress: caerl sweep status %s --out %s\n", s.file.c_str(), o.root.c_str());
  return 0;
}

}  // namespace caerl::sweep

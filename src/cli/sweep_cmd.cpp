// `caerl sweep FILE.yaml` (local processes or a Slurm job array) and `caerl sweep status FILE.yaml`.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "cli/option_checks.h"
#include "core/error.h"
#include "core/strings.h"
#include "sweep/runner.h"
#include "sweep/sweep.h"

namespace caerl::cli {

namespace {

std::atomic<int> g_interrupts{0};

extern "C" void on_sweep_signal(int) { g_interrupts.fetch_add(1); }

struct SweepArgs {
  std::string file;
  int jobs = 0;
  bool dry_run = false;
  std::string out;
  std::vector<std::string> sets;
  double budget = 1.0;
  std::vector<std::string> only;
  std::string backend = "local";
  bool no_submit = false;
  double refresh = 60.0;
  // Slurm overrides of the sweep file's sweep.slurm section ("" / 0: keep the file's)
  std::int64_t cpus = 0;
  std::string mem, time, partition, account;
  std::vector<std::string> sbatch_extra;
};

sweep::Sweep expand(const SweepArgs& a) {
  sweep::ExpandOptions eo;
  eo.sets = a.sets;
  eo.budget = a.budget;
  eo.only = a.only;
  return sweep::load_sweep(a.file, eo);
}

void print_plan(const sweep::Sweep& s, const std::string& root) {
  std::printf("%s: %zu runs (configs checked) -> %s\n", s.file.c_str(), s.runs.size(), root.c_str());
  for (const auto& r : s.runs) {
    std::printf("  %-48s %9lld steps  %s\n", r.name.c_str(), static_cast<long long>(r.config.train.total_steps),
                r.assignments.empty() ? "" : join(r.assignments, " ").c_str());
  }
}

void run_sweep(const SweepArgs& a) {
  sweep::Sweep s = expand(a);
  if (a.cpus > 0) s.slurm.cpus = a.cpus;
  if (!a.mem.empty()) s.slurm.mem = a.mem;
  if (!a.time.empty()) s.slurm.time = a.time;
  if (!a.partition.empty()) s.slurm.partition = a.partition;
  if (!a.account.empty()) s.slurm.account = a.account;
  s.slurm.extra.insert(s.slurm.extra.end(), a.sbatch_extra.begin(), a.sbatch_extra.end());
  const std::string root = a.out.empty() ? sweep::default_root(s) : a.out;
  CAERL_CHECK(a.backend == "local" || a.backend == "slurm", "sweep: --backend is local or slurm, got '", a.backend,
              "'");
  // before anything is written: configs/ must never hold settings the run directories were not
  // trained with (queued Slurm tasks read them)
  sweep::check_no_conflicts(s, root);
  if (a.backend == "slurm") sweep::check_slurm_options(s, root);
  if (a.dry_run) {
    print_plan(s, root);
    return;
  }
  sweep::write_configs(s, root);
  int rc = 0;
  if (a.backend == "slurm") {
    sweep::SlurmRunOptions o;
    o.root = root;
    o.caerl = sweep::self_executable();
    o.submit = !a.no_submit;
    o.max_parallel = a.jobs;
    rc = sweep::run_slurm(s, o);
  } else {
    sweep::LocalOptions o;
    o.root = root;
    // --jobs N: N runs at a time; default: as many runs as the cores hold (a run with
    // train.critic_threads 2 takes two)
    o.jobs = a.jobs;
    o.cores = a.jobs > 0 ? 0 : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    o.caerl = sweep::self_executable();
    o.interrupts = &g_interrupts;
    o.plain_refresh_s = a.refresh;
    std::signal(SIGINT, on_sweep_signal);
    std::signal(SIGTERM, on_sweep_signal);
    rc = sweep::run_local(s, o);
  }
  if (rc != 0) throw CLI::RuntimeError(rc);
}

void sweep_status(const SweepArgs& a) {
  const sweep::Sweep s = expand(a);
  const std::string root = a.out.empty() ? sweep::default_root(s) : a.out;
  std::vector<sweep::RunStatus> st;
  int done = 0, running = 0, problem = 0;
  std::vector<std::string> conflicts;
  for (const auto& r : s.runs) {
    st.push_back(sweep::read_status(sweep::run_dir(root, r), r.config.train.total_steps));
    const std::string c = sweep::config_conflict(sweep::run_dir(root, r), r.config);
    if (!c.empty()) {
      st.back().state = "other config";
      conflicts.push_back(c);
    }
    done += st.back().state == "done";
    running += st.back().state == "running";
    problem += st.back().state == "failed" || st.back().state == "stopped" || st.back().state == "unreadable";
  }
  std::printf("%s -> %s\n%s", s.file.c_str(), root.c_str(), sweep::format_status_table(s, st).c_str());
  std::printf("%d/%zu done, %d running, %d failed, stopped or unreadable, %zu not finished\n", done, s.runs.size(),
              running, problem, s.runs.size() - static_cast<std::size_t>(done));
  for (const auto& c : conflicts) std::printf("other config: %s\n", c.c_str());
  for (const auto& x : st) {
    if (x.state == "unreadable") std::printf("unreadable: %s\n", x.problem.c_str());
  }
}

void add_common(CLI::App* cmd, SweepArgs& a) {
  cmd->add_option("--out", a.out, "The sweep's root: one run directory per run (default: runs/<experiment>)")
      ->check(non_empty_path());
  cmd->add_option("--set", a.sets,
                  "Override a config key in every run, e.g. --set train.total_steps=20000 "
                  "(repeatable)")
      ->allow_extra_args(false);  // one value per --set: a later FILE.yaml stays positional
  cmd->add_option("--budget", a.budget,
                  "Scale every run's steps (total, start, eval/checkpoint/log "
                  "intervals) by this factor, e.g. 0.01 for a smoke run")
      ->check(positive_number());
  cmd->add_option("--only", a.only,
                  "Only the runs whose name matches this shell glob, e.g. "
                  "'Pendulum-v1__*__s[012]' (repeatable)")
      ->allow_extra_args(false);
}

}  // namespace

void add_sweep_commands(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  auto* cmd = app.add_subcommand("sweep",
                                 "Run a sweep file (algorithms x envs x seeds x any keys) as local processes or a "
                                 "Slurm job array; re-running resumes (docs/experiments.md)");
  cmd->add_option("file", a->file, "Sweep file (YAML: a run config plus a sweep: section)");
  cmd->add_option("--jobs,-j", a->jobs,
                  "Runs at a time (local: default as many as the cores hold, a run taking "
                  "train.threads x train.critic_threads of them; slurm: "
                  "each job array's %N limit, default none)")
      ->check(non_negative_integer());
  cmd->add_flag("--dry-run", a->dry_run, "Expand and check every run's config, list the runs, run nothing");
  cmd->add_option("--backend", a->backend, "local (child processes) or slurm (sbatch job array)")
      ->check(CLI::IsMember({"local", "slurm"}));
  cmd->add_flag("--no-submit", a->no_submit, "slurm: write the job script, do not submit it");
  cmd->add_option("--cpus-per-task", a->cpus, "slurm: cpus per array task (overrides sweep.slurm.cpus)")
      ->check(positive_integer());
  cmd->add_option("--mem", a->mem, "slurm: memory per task, e.g. 8G (overrides sweep.slurm.mem)");
  cmd->add_option("--time", a->time, "slurm: time limit per task, e.g. 48:00:00 (overrides sweep.slurm.time)");
  cmd->add_option("--partition", a->partition, "slurm: partition (overrides sweep.slurm.partition)");
  cmd->add_option("--account", a->account, "slurm: account (overrides sweep.slurm.account)");
  cmd->add_option("--sbatch", a->sbatch_extra,
                  "slurm: one more #SBATCH option, e.g. --sbatch=--qos=long "
                  "(repeatable; added to sweep.slurm.extra)");
  cmd->add_option("--refresh", a->refresh,
                  "Seconds between status tables when output is not a "
                  "terminal (state changes are always printed)")
      ->capture_default_str()
      ->check(positive_number());
  add_common(cmd, *a);

  auto sa = std::make_shared<SweepArgs>();
  auto* status = cmd->add_subcommand("status",
                                     "Where every run of a sweep stands, read from the run "
                                     "directories (any backend)");
  status->add_option("file", sa->file, "Sweep file")->required();
  add_common(status, *sa);
  status->callback([sa] { sweep_status(*sa); });

  cmd->callback([a, cmd] {
    if (cmd->got_subcommand("status")) return;
    CAERL_CHECK(!a->file.empty(),
                "sweep: give a sweep file (caerl sweep FILE.yaml), or `caerl sweep status FILE.yaml`");
    run_sweep(*a);
  });
}

}  // namespace caerl::cli

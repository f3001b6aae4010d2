// Sweeps: one YAML file -> the list of runs it stands for (algorithms x environments x seeds x any
// other config keys), expanded and checked before anything starts. Torch-free.
//
// A sweep file is a run config (every key of docs/config.md, include: allowed) plus a top-level
// `sweep:` section (docs/experiments.md):
//
//   experiment: quickstart
//   env: {id: Pendulum-v1, obs: position}
//   sweep:
//     seeds: [0, 1]                     # or a count: `seeds: 5` is 0..4
//     axes:                             # cartesian product, in the order written
//       algo.name: [cae_td3, fw_td3]    # a key axis: one value per run
//       task:                           # a bundle axis: each value sets several keys
//         - {env.id: Ant-v4}
//         - {env.id: Pendulum-v1, train.total_steps: 100000}
//     slurm: {cpus: 1, mem: 4G, time: "48:00:00"}
//
// Run names are `<env.id>__<algo.name>[__<label>...]__s<seed>`: a label for every axis whose values
// env.id and algo.name alone do not tell apart (`history-5`, `variant-1`, a bundle's `label:`).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "config/schema.h"

namespace caerl::sweep {

struct SlurmOptions {
  std::int64_t cpus = 0;          // cpus per task; 0: each run's train.threads x critic_threads
  std::string mem = "4G";         // --mem per task
  std::string time = "72:00:00";  // --time per task
  std::string partition;          // "" = the cluster's default
  std::string account;
  std::string caerl;               // the caerl binary the tasks run; "" = this one
  std::vector<std::string> extra;  // more #SBATCH lines, e.g. "--qos=long"

  template <class V>
  void visit(V& v) {
    v.field("cpus", cpus,
            "cpus per array task (0: each run's train.threads x train.critic_threads, one array per count)",
            config::at_least(0));
    v.field("mem", mem, "memory per array task (sbatch --mem)", config::sbatch_word());
    v.field("time", time, "time limit per array task (sbatch --time)", config::sbatch_word());
    v.field("partition", partition, "partition (empty: the cluster's default)", config::sbatch_word(true));
    v.field("account", account, "account to charge (empty: none)", config::sbatch_word(true));
    v.field("caerl", caerl, "caerl binary the tasks run (empty: the one submitting)");
    v.field("extra", extra, "more #SBATCH options, e.g. [\"--qos=long\"]", config::sbatch_line());
  }
};

struct Run {
  std::string name;  // unique within the sweep; the run directory's name
  std::int64_t seed = 0;
  // the axis assignments that made this run, "algo.name=cae_td3" (for listings)
  std::vector<std::string> assignments;
  // the line label in reports: the name without env id and seed, "cae_td3" or "cae_td3__history-5"
  std::string group;
  config::RunConfig config;  // resolved, with the budget applied
};

struct Sweep {
  std::string file;
  std::string experiment;
  std::vector<Run> runs;  // in expansion order (axes in the order written, seeds innermost)
  SlurmOptions slurm;
};

struct ExpandOptions {
  std::vector<std::string> sets;  // applied to every run, after the axes
  // scales train.total_steps, train.start_steps, train.checkpoint_every, train.log_every and
  // eval.every (each rounded, at least 1): the same structure, smaller or larger
  double budget = 1.0;
  // keep only the runs whose name matches one of these shell globs (fnmatch), e.g.
  // "Pendulum-v1__*" or "*__s[012]"; empty: all. A pattern that matches nothing is an error.
  std::vector<std::string> only;
};

// reads and expands FILE; every problem of every run is reported at once (config::ConfigError,
// with file:line:col and key paths), including duplicate run names
Sweep load_sweep(const std::string& path, const ExpandOptions& options = {});

// `<root>/<run.name>`, and where the sweep keeps its resolved configs and logs
std::string run_dir(const std::string& root, const Run& run);
std::string config_path(const std::string& root, const Run& run);
std::string log_path(const std::string& root, const Run& run);

// the default root: runs/<experiment>
std::string default_root(const Sweep& s);

// writes <root>/configs/<run>.yaml for every run and <root>/sweep.yaml (what was expanded)
void write_configs(const Sweep& s, const std::string& root);

// the settings a run was planned with, as 16 hex digits (every key, the budget too): the sweep
// passes it to `caerl train --plan`, which refuses to start when configs/<run>.yaml no longer
// holds them (another `caerl sweep` invocation rewrote it while this one had the run queued, or
// a Slurm task was still pending)
std::string plan_id(const config::RunConfig& cfg);

}  // namespace caerl::sweep

// Running a sweep: as local processes (at most N at a time, live status table, failure isolation,
// resume, Ctrl-C) or as a Slurm job array; and reading where every run stands from its run
// directory, whatever ran it. Torch-free.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "sweep/sweep.h"
#include "train/run_dir.h"

namespace caerl::sweep {

// where one run stands: train/run_dir.h, which owns the files (re-exported for the sweep's code)
using train::config_conflict;
using train::read_status;
using train::RunStatus;
// throws one caerl::Error listing every run directory of the sweep that holds another config;
// run_local and run_slurm expect their caller (caerl sweep) to have called it
void check_no_conflicts(const Sweep& s, const std::string& root);

// "run  state  step  steps/s  last eval  ETA" with one row per run; `extra` overrides the state
// column per run when non-empty (the local runner's "queued", "failed (exit 1)")
std::string format_status_table(const Sweep& s, const std::vector<RunStatus>& st,
                                const std::vector<std::string>& extra = {});

struct LocalOptions {
  std::string root;
  // what may run at once: at most `jobs` runs (0: no limit) and, when cores > 0, runs whose
  // cores (config::cores_per_run) add up to at most `cores`; one run always may, whatever it needs
  int jobs = 1;
  int cores = 0;
  std::string caerl;  // the binary to run (`caerl train CONFIG --out RUN --quiet`)
  // incremented by the caller's SIGINT/SIGTERM handler: 1 = stop (runs checkpoint), 2 = kill
  const std::atomic<int>* interrupts = nullptr;
  double refresh_s = 1.0;         // table refresh on a terminal
  double plain_refresh_s = 60.0;  // ... and when stdout is not one (plus every state change)
};
// which queued run the local runner starts next, as an index into `queue` (queue.size(): none
// now): the first, in queue order, that the free cores hold (a two-core run waits for two free
// cores while one-core runs behind it take single ones). `cores_of[r]` is run r's cores,
// `cores_used` the running runs' total; when nothing runs, the first queued run starts whatever
// it needs
std::size_t next_to_start(const std::vector<std::size_t>& queue, const std::vector<std::int64_t>& cores_of,
                          std::size_t running, std::int64_t cores_used, const LocalOptions& o);

// runs every run that is not done; returns the exit code: 0 all done, 1 some failed, 130
// interrupted
int run_local(const Sweep& s, const LocalOptions& o);

// the sweep.slurm values (from the file or the command-line flags) and the root path, as they go
// into #SBATCH lines: throws caerl::Error listing each bad one (the file's own values were also
// checked at their file:line when it was read)
void check_slurm_options(const Sweep& s, const std::string& root);

struct SlurmRunOptions {
  std::string root;
  std::string caerl;     // default for sweep.slurm.caerl
  bool submit = true;    // false: write the script only
  int max_parallel = 0;  // > 0: --array=...%N (each array's limit)
};
// writes <root>/slurm/sweep.sbatch (one array task per run that is not done; when the runs keep
// different numbers of cores busy, one sweep_cpus<N>.sbatch per number) and submits each with
// `sbatch --parsable`, appending each job id to <root>/slurm/job_ids.txt; returns the exit code
int run_slurm(const Sweep& s, const SlurmRunOptions& o);

// the caerl binary of this process (/proc/self/exe)
std::string self_executable();

}  // namespace caerl::sweep

// The training loop: warm-up -> act -> step -> store -> update -> evaluate -> checkpoint, with a run
// directory a researcher can leave running for hours and trust. Torch-free.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "algos/algorithm.h"
#include "config/schema.h"

namespace caerl::train {

struct TrainOptions {
  std::string run_dir;     // where everything goes (created)
  bool resume = false;     // continue from run_dir/checkpoints/latest.ckpt if present
  bool quiet = false;      // no progress lines on stdout (still in log.txt)
  bool lock_held = false;  // the caller holds run_dir's RunDirLock (train/run_lock.h)
  // polled every step; when set, the trainer writes a checkpoint and returns (Ctrl-C, SIGTERM)
  const std::atomic<bool>* stop = nullptr;
};

struct TrainResult {
  std::int64_t steps = 0;
  bool completed = false;    // reached train.total_steps
  bool interrupted = false;  // stopped by the stop flag (checkpoint written)
  double last_eval_return = 0.0;
};

// the default run directory: runs/<experiment>/<env>__<algo>__s<seed>
std::string default_run_dir(const config::RunConfig& cfg, const std::string& root = "runs");

// throws caerl::Error on bad input, incompatible checkpoints and non-finite losses (after writing
// checkpoints/failed_step_<t>.ckpt); progress goes to the console and run_dir/log.txt
TrainResult train(const config::RunConfig& cfg, const TrainOptions& opts);

struct EvalResult {
  double return_mean = 0.0;
  double return_std = 0.0;
  double length_mean = 0.0;
  int episodes = 0;
  std::int64_t checkpoint_step = 0;
};
// evaluates the policy of a checkpoint (default: run_dir/checkpoints/latest.ckpt), the same
// episodes as the run's own evaluations; trajectory non-empty: every step written there as CSV
// (episode,t,obs_*,action_*,reward)
// attention non-null: the actor's attention at every step of the episodes (algos::Algorithm::
// record_attention; throws, naming the algorithms that have it, for one without)
struct AttentionRecord {
  algos::AttentionLayout layout;
  std::vector<float> weights;  // per step, [L, L]
  std::string algo;
};
EvalResult evaluate_run(const std::string& run_dir, int episodes, const std::string& checkpoint,
                        const std::string& trajectory = "", AttentionRecord* attention = nullptr);

// the checkpoint of a run directory that `--resume` continues from
std::string latest_checkpoint_path(const std::string& run_dir);
// <run_dir>/config.yaml; throws naming run_dir when it does not exist or holds no config.yaml
std::string run_config_path(const std::string& run_dir);

}  // namespace caerl::train

// The training loop: warm-up -> act -> step -> store -> update -> evaluate -> checkpoint, with a run
// directory a researcher can leave running for hours and trust (train/run_dir.h: its files;
// train/evaluator.h: the evaluations). Torch-free.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "algos/algorithm.h"
#include "config/schema.h"
#include "train/evaluator.h"
#include "train/run_dir.h"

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

// throws caerl::Error on bad input, incompatible checkpoints and non-finite losses (after writing
// checkpoints/failed_step_<t>.ckpt); progress goes to the console and run_dir/log.txt
TrainResult train(const config::RunConfig& cfg, const TrainOptions& opts);

}  // namespace caerl::train

// One process per run directory: the trainer holds an flock(2) on <run>/.lock for its lifetime
// (released by the kernel however the process ends, kill -9 included), so two sweeps, or a sweep
// and a hand-started resume, can never write one run at once. Torch-free.
#pragma once

#include <string>

namespace caerl::train {

class RunDirLock {
 public:
  RunDirLock() = default;
  // takes the lock or throws caerl::Error naming the process that holds it
  explicit RunDirLock(const std::string& run_dir);
  ~RunDirLock();
  RunDirLock(RunDirLock&& o) noexcept;
  RunDirLock& operator=(RunDirLock&& o) noexcept;
  RunDirLock(const RunDirLock&) = delete;
  RunDirLock& operator=(const RunDirLock&) = delete;

 private:
  int fd_ = -1;
};

// true when a live process holds the lock of `run_dir`; its pid (as it wrote it) in *pid
bool run_dir_locked(const std::string& run_dir, long* pid = nullptr);

}  // namespace caerl::train

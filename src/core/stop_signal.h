// SIGINT, SIGTERM and SIGHUP as a stop flag, without running a signal handler on a computing
// thread.
//
// A handler that ran while oneDNN's sgemm computed corrupted memory on this machine (4 crashes
// in 13 SIGTERMs of an RMF run, none in 14 with CAERL_GEMM=blas): its frame, written below the
// interrupted stack pointer, overwrote data oneDNN keeps there (none in 13 with the handler on a
// sigaltstack; docs/training.md). So the signals are blocked in the constructing thread (and in every
// thread it creates afterwards) and taken by one thread of ours that waits for them with
// sigtimedwait. The first signal sets the flag; the second one ends the process by that signal
// at once (a second Ctrl-C kills). A handler doing the same is installed too, for threads that
// existed before the constructor and do not block the signals (the kernel may deliver a signal
// there); a signal the parent ignores (nohup's SIGHUP) stays ignored.
#pragma once

#include <atomic>
#include <memory>

namespace caerl {

class StopSignal {
 public:
  // construct before any computing thread starts: threads created earlier keep their own mask
  explicit StopSignal(std::atomic<bool>* flag);
  ~StopSignal();  // stops the waiting thread and restores the caller's signal mask
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  // the signal that set the flag (SIGINT or SIGTERM), 0 before any
  int received() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace caerl

#include "core/stop_signal.h"

#include <pthread.h>
#include <signal.h>
#include <time.h>

#include <cerrno>
#include <cstring>
#include <thread>

#include "core/error.h"

namespace caerl {

struct StopSignal::Impl {
  std::atomic<bool>* flag = nullptr;
  std::atomic<bool> quit{false};
  std::atomic<int> received{0};
  sigset_t stop_set{};
  sigset_t old_mask{};
  struct sigaction old_action[2]{};
  std::thread waiter;

  void wait_loop() {
    const timespec poll{0, 100 * 1000 * 1000};  // notice `quit` within 0.1 s
    int seen = 0;
    while (!quit.load()) {
      const int sig = sigtimedwait(&stop_set, nullptr, &poll);
      if (sig < 0) continue;  // timeout or EINTR
      if (++seen == 1) {
        received.store(sig);
        flag->store(true);
        continue;
      }
      // the second signal: die by it, as if no handler had been installed
      ::signal(sig, SIG_DFL);
      sigset_t one;
      sigemptyset(&one);
      sigaddset(&one, sig);
      pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
      ::raise(sig);
    }
  }
};

StopSignal::StopSignal(std::atomic<bool>* flag) : impl_(std::make_unique<Impl>()) {
  CAERL_CHECK(flag != nullptr, "StopSignal: no flag");
  impl_->flag = flag;
  sigemptyset(&impl_->stop_set);
  sigaddset(&impl_->stop_set, SIGINT);
  sigaddset(&impl_->stop_set, SIGTERM);
  const int rc = pthread_sigmask(SIG_BLOCK, &impl_->stop_set, &impl_->old_mask);
  CAERL_CHECK(rc == 0, "pthread_sigmask: ", std::strerror(rc));
  // a signal ignored by the parent (nohup, `&` in a non-interactive shell) stays ignored
  // in sigtimedwait's eyes too; restore the default disposition so it is queued
  const int sigs[2] = {SIGINT, SIGTERM};
  for (int i = 0; i < 2; ++i) {
    struct sigaction sa {};
    sa.sa_handler = SIG_DFL;
    sigemptyset(&sa.sa_mask);
    sigaction(sigs[i], &sa, &impl_->old_action[i]);
  }
  impl_->waiter = std::thread([this] { impl_->wait_loop(); });
}

StopSignal::~StopSignal() {
  impl_->quit.store(true);
  impl_->waiter.join();
  sigaction(SIGINT, &impl_->old_action[0], nullptr);
  sigaction(SIGTERM, &impl_->old_action[1], nullptr);
  pthread_sigmask(SIG_SETMASK, &impl_->old_mask, nullptr);
}

int StopSignal::received() const { return impl_->received.load(); }

}  // namespace caerl

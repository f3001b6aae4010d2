#include "core/stop_signal.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <pthread.h>
#include <signal.h>
#include <thread>
#include <time.h>

#include <spdlog/spdlog.h>

#include "core/error.h"

namespace caerl {

namespace {

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
constexpr int kCount = static_cast<int>(std::size(kSignals));

// one StopSignal at a time; the state a signal handler may touch (lock-free atomics only)
std::atomic<bool> g_active{false};
std::atomic<std::atomic<bool>*> g_flag{nullptr};
std::atomic<int> g_seen{0};
std::atomic<int> g_received{0};

// the first stop signal sets the flag; the second ends the process by that signal, as if no
// handler were installed. Async-signal-safe: called from the waiting thread and from the handler
void note_signal(int sig) {
  if (g_seen.fetch_add(1) == 0) {
    g_received.store(sig);
    if (std::atomic<bool>* f = g_flag.load()) f->store(true);
    return;
  }
  ::signal(sig, SIG_DFL);
  sigset_t one;
  sigemptyset(&one);
  sigaddset(&one, sig);
  pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
  ::raise(sig);
}

// the fallback for a thread that existed before the constructor and so does not block the
// signals (a BLAS started its workers in a library constructor, say): the kernel may deliver
// the signal there; it must still mean "stop", not the default action (death, no checkpoint)
extern "C" void stop_signal_handler(int sig) { note_signal(sig); }

int thread_count() {
  std::error_code ec;
  int n = 0;
  for (auto it = std::filesystem::directory_iterator("/proc/self/task", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    ++n;
  }
  return n;
}

}  // namespace

struct StopSignal::Impl {
  std::atomic<bool> quit{false};
  sigset_t stop_set{};
  sigset_t old_mask{};
  struct sigaction old_action[kCount] {};
  bool taken[kCount] = {};
  std::thread waiter;

  void wait_loop() {
    const timespec poll{0, 100 * 1000 * 1000};  // notice `quit` within 0.1 s
    while (!quit.load()) {
      const int sig = sigtimedwait(&stop_set, nullptr, &poll);
      if (sig > 0) note_signal(sig);  // else a timeout or EINTR
    }
  }
};

StopSignal::StopSignal(std::atomic<bool>* flag) : impl_(std::make_unique<Impl>()) {
  CAERL_CHECK(flag != nullptr, "StopSignal: no flag");
  CAERL_CHECK(!g_active.exchange(true), "StopSignal: one at a time");
  g_flag.store(flag);
  g_seen.store(0);
  g_received.store(0);
  const int threads = thread_count();
  if (threads > 1) {
    spdlog::warn(
        "{} threads exist before the stop-signal thread: a stop signal may run its handler on "
        "one of them (the computation keeps going; the stop still happens)",
        threads);
  }
  sigemptyset(&impl_->stop_set);
  for (int i = 0; i < kCount; ++i) {
    struct sigaction now {};
    sigaction(kSignals[i], nullptr, &now);
    // a signal the parent chose to ignore (nohup: SIGHUP) stays ignored
    if (now.sa_handler == SIG_IGN) continue;
    impl_->taken[i] = true;
    sigaddset(&impl_->stop_set, kSignals[i]);
    struct sigaction sa {};
    sa.sa_handler = stop_signal_handler;
    sigemptyset(&sa.sa_mask);
    sigaction(kSignals[i], &sa, &impl_->old_action[i]);
  }
  const int rc = pthread_sigmask(SIG_BLOCK, &impl_->stop_set, &impl_->old_mask);
  CAERL_CHECK(rc == 0, "pthread_sigmask: ", std::strerror(rc));
  impl_->waiter = std::thread([this] { impl_->wait_loop(); });
}

StopSignal::~StopSignal() {
  impl_->quit.store(true);
  impl_->waiter.join();
  for (int i = 0; i < kCount; ++i) {
    if (impl_->taken[i]) sigaction(kSignals[i], &impl_->old_action[i], nullptr);
  }
  pthread_sigmask(SIG_SETMASK, &impl_->old_mask, nullptr);
  g_flag.store(nullptr);
  g_active.store(false);
}

int StopSignal::received() const { return g_received.load(); }

}  // namespace caerl

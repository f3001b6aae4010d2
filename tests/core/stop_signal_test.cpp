#include "core/stop_signal.h"

#include <atomic>
#include <chrono>
#include <pthread.h>
#include <signal.h>
#include <thread>
#include <unistd.h>

#include <catch2/catch.hpp>

namespace {

bool blocked_here(int sig) {
  sigset_t now;
  pthread_sigmask(SIG_BLOCK, nullptr, &now);
  return sigismember(&now, sig) == 1;
}

bool wait_for(const std::atomic<bool>& flag) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!flag.load() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return flag.load();
}

}  // namespace

// A broken StopSignal lets SIGTERM reach its default action: the test binary dies, and fails.
TEST_CASE("StopSignal turns SIGTERM, SIGINT and SIGHUP into a flag, off the computing thread", "[unit][core]") {
  for (int sig : {SIGTERM, SIGINT, SIGHUP}) {
    CAPTURE(sig);
    const bool was_blocked = blocked_here(sig);
    struct sigaction before {};
    sigaction(sig, nullptr, &before);
    std::atomic<bool> stop{false};
    {
      caerl::StopSignal s(&stop);
      // blocked in this thread and in the threads it starts from now on: no handler can run there
      CHECK(blocked_here(SIGINT));
      CHECK(blocked_here(SIGTERM));
      bool child_blocked = false;
      std::thread([&] { child_blocked = blocked_here(sig); }).join();
      CHECK(child_blocked);
      CHECK(s.received() == 0);
      REQUIRE(::kill(::getpid(), sig) == 0);  // process-directed, as from a shell or a sweep
      REQUIRE(wait_for(stop));
      CHECK(s.received() == sig);
    }
    // the caller's mask and disposition come back
    CHECK(blocked_here(sig) == was_blocked);
    struct sigaction after {};
    sigaction(sig, nullptr, &after);
    CHECK(after.sa_handler == before.sa_handler);
  }
}

TEST_CASE("StopSignal leaves the flag alone without a signal", "[unit][core]") {
  std::atomic<bool> stop{false};
  {
    caerl::StopSignal s(&stop);
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  CHECK_FALSE(stop.load());
}

TEST_CASE("StopSignal: a thread started before it may take the signal, which still means stop", "[unit][core]") {
  // this thread does not block the signals (it predates the StopSignal): the kernel may deliver
  // a process-directed SIGTERM to it; without the fallback handler that would be the default
  // action, and the test binary would die
  std::atomic<bool> done{false};
  std::thread early([&] {
    while (!done.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  std::atomic<bool> stop{false};
  {
    caerl::StopSignal s(&stop);
    for (int i = 0; i < 20 && !stop.load(); ++i) {
      if (i == 0) REQUIRE(::kill(::getpid(), SIGTERM) == 0);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    CHECK(wait_for(stop));
    CHECK(s.received() == SIGTERM);
  }
  done.store(true);
  early.join();
}

TEST_CASE("StopSignal leaves a signal the parent ignores ignored (nohup's SIGHUP)", "[unit][core]") {
  struct sigaction ign {
  }, before{};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  sigaction(SIGHUP, &ign, &before);
  std::atomic<bool> stop{false};
  {
    caerl::StopSignal s(&stop);
    REQUIRE(::kill(::getpid(), SIGHUP) == 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    CHECK_FALSE(stop.load());
  }
  struct sigaction after {};
  sigaction(SIGHUP, nullptr, &after);
  CHECK(after.sa_handler == SIG_IGN);
  sigaction(SIGHUP, &before, nullptr);
}

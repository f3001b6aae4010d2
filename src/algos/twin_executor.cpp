// The twin critics' executors (algos/twin_executor.h).
#include "algos/twin_executor.h"

#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <tuple>

#include <ATen/Parallel.h>
#include <ATen/ThreadLocalState.h>
#include <ATen/ops/mse_loss.h>
#include <torch/autograd.h>
#include <torch/utils.h>

namespace caerl::algos {

namespace {

// one critic's term of the critic loss, the same in both executors
torch::Tensor critic_loss_term(const torch::Tensor& q, const torch::Tensor& y) { return at::mse_loss(q, y); }

// A second thread for the twin critics: both(a, b) runs a on the calling thread and b on the
// second one, and returns when both are done (rethrowing a's exception, else b's). b runs under
// the caller's thread-local state (grad mode, profiler callbacks), with the caller's intra-op
// thread count (at::get_num_threads() at the call; so both threads split their work alike). The
// thread lives as long as the agent: its own memory pools (the CAE encoder's reused buffers are
// per thread) stay warm from update to update.
class SecondThread {
 public:
  SecondThread() : thread_([this] { loop(); }) {}
  SecondThread(const SecondThread&) = delete;
  SecondThread& operator=(const SecondThread&) = delete;
  ~SecondThread() {
    {
      std::lock_guard<std::mutex> lock(m_);
      quit_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

  void both(const std::function<void()>& a, const std::function<void()>& b) {
    {
      std::lock_guard<std::mutex> lock(m_);
      job_ = &b;
      state_ = at::ThreadLocalState();
      num_threads_ = at::get_num_threads();
      error_ = nullptr;
    }
    wake_.notify_all();
    std::exception_ptr error_a;
    try {
      a();
    } catch (...) {
      error_a = std::current_exception();
    }
    std::unique_lock<std::mutex> lock(m_);
    done_.wait(lock, [this] { return job_ == nullptr; });
    if (error_a) std::rethrow_exception(error_a);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void loop() {
    at::init_num_threads();
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      wake_.wait(lock, [this] { return quit_ || job_ != nullptr; });
      if (quit_) return;
      const std::function<void()>* job = job_;
      const at::ThreadLocalState state = state_;
      const int num_threads = num_threads_;
      lock.unlock();
      std::exception_ptr error;
      try {
        if (at::get_num_threads() != num_threads) at::set_num_threads(num_threads);
        at::ThreadLocalStateGuard guard(state);
        (*job)();
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      error_ = error;
      job_ = nullptr;
      done_.notify_all();
    }
  }

  std::mutex m_;
  std::condition_variable wake_, done_;
  const std::function<void()>* job_ = nullptr;
  at::ThreadLocalState state_;
  int num_threads_ = 1;
  std::exception_ptr error_;
  bool quit_ = false;
  std::thread thread_;  // last: started once the members it reads exist
};

// one thread: both critics in one call each (one fused node for the pair where the critic has one)
class FusedTwins final : public TwinExecutor {
 public:
  TwinCriticResult critic_step(const TwinCriticInputs& in) override {
    const auto na = in.next_act();
    torch::Tensor y;
    {
      torch::NoGradGuard no_grad;
      const auto [q1t, q2t] = in.critic_target.forward(in.next_obs, na, in.next_mask);
      y = in.target(q1t, q2t);
    }
    const auto [q1, q2] = in.critic.forward(in.obs, in.act, in.mask);
    auto loss = critic_loss_term(q1, y) + critic_loss_term(q2, y);
    loss.backward();
    return {q1, loss};
  }
  void both(const std::function<void()>& a, const std::function<void()>& b) override {
    a();
    b();
  }
};

// two threads, in three balanced rounds: (pi' and Q1' | Q2), (Q1 | Q2'), then each critic's loss
// term and its backward
class ThreadedTwins final : public TwinExecutor {
 public:
  TwinCriticResult critic_step(const TwinCriticInputs& in) override {
    torch::Tensor na, q1t, q2t, q1, q2, l1, l2;
    second_.both(
        [&] {
          na = in.next_act();
          torch::NoGradGuard no_grad;
          q1t = in.critic_target.q(0, in.next_obs, na, in.next_mask);
        },
        [&] { q2 = in.critic.q(1, in.obs, in.act, in.mask); });
    second_.both([&] { q1 = in.critic.q(0, in.obs, in.act, in.mask); },
                 [&] {
                   torch::NoGradGuard no_grad;
                   q2t = in.critic_target.q(1, in.next_obs, na, in.next_mask);
                 });
    const auto y = in.target(q1t, q2t);
    second_.both(
        [&] {
          l1 = critic_loss_term(q1, y);
          l1.backward();
        },
        [&] {
          l2 = critic_loss_term(q2, y);
          l2.backward();
        });
    torch::NoGradGuard no_grad;
    return {q1, l1 + l2};
  }
  void both(const std::function<void()>& a, const std::function<void()>& b) override { second_.both(a, b); }

 private:
  SecondThread second_;
};

}  // namespace

std::unique_ptr<TwinExecutor> make_twin_executor(int threads) {
  if (threads > 1) return std::make_unique<ThreadedTwins>();
  return std::make_unique<FusedTwins>();
}

}  // namespace caerl::algos

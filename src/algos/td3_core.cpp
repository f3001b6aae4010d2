// The TD3 update. Equation numbers refer to the CAE-TD3 paper (Sec. IV, eqs. (3) and (4)):
// (3) the critic target y = r + gamma * min_i Q'_i(s̄_{t+1}, [a_{t-N+1..t}, pi'(s̄_{t+1}) + eps]),
// (4) the actor loss -Q1(s̄_t, [a_{t-N..t-1}, pi(s̄_t)]). With N = 0 this is plain TD3.
#include "algos/td3_core.h"

#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <istream>
#include <limits>
#include <mutex>
#include <ostream>
#include <thread>
#include <tuple>

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/Parallel.h>
#include <ATen/ThreadLocalState.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/from_blob.h>
#include <ATen/ops/min.h>
#include <ATen/ops/mse_loss.h>
#include <ATen/ops/randn.h>
#include <torch/autograd.h>
#include <torch/optim/adam.h>
#include <torch/serialize/input-archive.h>
#include <torch/serialize/output-archive.h>
#include <torch/utils.h>

#include "algos/td3_learner.h"
#include "config/schema.h"
#include "core/error.h"
#include "nets/cae.h"
#include "nets/mlp.h"

namespace caerl::algos {

Td3Options td3_options(const config::RunConfig& cfg) {
  Td3Options o;
  o.gamma = cfg.algo.gamma;
  o.tau = cfg.algo.tau;
  o.actor_lr = cfg.algo.actor_lr;
  o.critic_lr = cfg.algo.critic_lr;
  o.policy_noise = cfg.algo.policy_noise;
  o.noise_clip = cfg.algo.noise_clip;
  o.policy_delay = static_cast<int>(cfg.algo.policy_delay);
  o.critic_threads = static_cast<int>(cfg.train.critic_threads);
  o.policy_pre_activation_weight = cfg.algo.policy_pre_activation_weight;
  return o;
}

namespace {

torch::Tensor view(const std::vector<float>& v, at::IntArrayRef shape) {
  return at::from_blob(const_cast<float*>(v.data()), shape, at::kFloat);
}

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

class Td3Agent final : public Algorithm {
 public:
  Td3Agent(std::string name, int history, AlgoSpec spec, const ActorFactory& make_actor,
           const CriticFactory& make_critic, const Td3Options& o, std::uint64_t seed)
      : history_(history), spec_(spec), learner_(std::move(name), o, seed, make_actor, make_critic) {
    learner_.actor().set_pre_activation_weight(o.policy_pre_activation_weight);  // the target is never trained
    if (o.critic_threads > 1) {
      CAERL_CHECK(learner_.critic().independent(), learner_.algo(),
                  ": train.critic_threads 2 needs two critics that share nothing; this one's share parts");
    }
  }

  std::string name() const override { return learner_.algo(); }
  int history() const override { return history_; }
  int obs_dim() const override { return spec_.obs_dim; }
  int act_dim() const override { return spec_.act_dim; }
  std::int64_t updates() const override { return learner_.updates(); }

  void act(const ActInput& in, float* action, ActContext /*ctx*/) override {
    torch::NoGradGuard no_grad;
    const int W = history_ + 1;
    const auto obs = at::from_blob(const_cast<float*>(in.obs), {1, W, spec_.obs_dim}, at::kFloat);
    const auto past = at::from_blob(const_cast<float*>(in.past_act), {1, W - 1, spec_.act_dim}, at::kFloat);
    const auto mask = at::from_blob(const_cast<float*>(in.mask), {1, W}, at::kFloat);
    const auto a = learner_.actor().forward(obs, past, mask).contiguous();  // [1, A]
    std::copy(a.data_ptr<float>(), a.data_ptr<float>() + spec_.act_dim, action);
    if (attention_sink_ != nullptr && !attention_weights_.empty()) {
      // [1, H, L, L] -> the mean over the heads [L, L]; each row still sums to 1
      const auto w = attention_weights_.back().mean(1).contiguous();
      attention_sink_->insert(attention_sink_->end(), w.data_ptr<float>(), w.data_ptr<float>() + w.numel());
      attention_weights_.clear();
    }
  }

  AttentionLayout attention_layout() const override {
    auto* enc = learner_.actor().observation_encoder();
    if (enc == nullptr) return {};
    const auto& o = enc->options();
    AttentionLayout l;
    l.steps = static_cast<int>(o.steps);
    l.features = static_cast<int>(o.features);
    l.grid = o.grid_tokens;
    l.tokens = static_cast<int>(o.grid_tokens ? o.steps * o.features : o.steps);
    l.heads = static_cast<int>(o.heads);
    return l;
  }

  void record_attention(std::vector<float>* sink) override {
    auto* enc = learner_.actor().observation_encoder();
    if (enc == nullptr) {
      Algorithm::record_attention(sink);  // throws, naming the algorithms that have attention
      return;
    }
    attention_sink_ = sink;
    attention_weights_.clear();
    enc->record_attention(sink != nullptr ? &attention_weights_ : nullptr);
  }

  UpdateStats update(const buffer::TrainingBatch& batch) override {
    const std::string& name = learner_.algo();
    const Td3Options& o = learner_.options();
    CAERL_CHECK(batch.windows != nullptr, name, ": trains on windows, not subsequences");
    const buffer::Batch& b = *batch.windows;
    const std::int64_t B = b.batch, W = b.window, D = b.obs_dim, A = b.act_dim;
    CAERL_CHECK(W == history_ + 1 && D == spec_.obs_dim && A == spec_.act_dim, name,
                ": batch shape does not match the algorithm (window ", W, ", obs ", D, ", act ", A, ")");
    const auto obs = view(b.obs, {B, W, D});
    const auto act = view(b.act, {B, W, A});
    const auto mask = view(b.mask, {B, W});
    const auto next_obs = view(b.next_obs, {B, W, D});
    const auto next_mask = view(b.next_mask, {B, W});
    const auto reward = view(b.reward, {B, 1});
    const auto done = view(b.done, {B, 1});

    // the target smoothing noise, then ā_t (the stored window; CAE-TD3 variant 2 has the actor
    // generate its history part)
    nets::ActorBase& actor = learner_.actor();
    nets::ActorBase& actor_target = learner_.actor_target();
    nets::TwinCriticBase& critic = learner_.critic();
    nets::TwinCriticBase& critic_target = learner_.critic_target();
    torch::Tensor noise, replay_act;
    {
      torch::NoGradGuard no_grad;
      noise = (at::randn({B, A}, learner_.noise_generator(), at::kFloat) * o.policy_noise)
                  .clamp(-o.noise_clip, o.noise_clip);
      replay_act = actor.replay_window(obs, act, mask);  // [B, W, A]
    }
    // critic target, eq. (3): next window's past actions are a_{t-N+1..t}, then
    // [a_{t-N+1..t}, pi'(s̄_{t+1}) + eps]: [B, W, A]
    const auto next_past = act.slice(1, 1, W);  // [B, W-1, A]
    auto next_act = [&] {
      torch::NoGradGuard no_grad;
      return actor_target.policy_window(next_obs, next_past, next_mask, noise);
    };
    auto target = [&](const torch::Tensor& q1t, const torch::Tensor& q2t) {
      torch::NoGradGuard no_grad;
      return reward + o.gamma * (1.0 - done) * at::min(q1t, q2t);  // [B, 1]
    };
    if (o.critic_threads > 1 && !second_) second_ = std::make_unique<SecondThread>();  // first update
    learner_.zero_critic_grad();
    torch::Tensor q1, q2, critic_loss;
    if (!second_) {
      const auto na = next_act();
      torch::Tensor y;
      {
        torch::NoGradGuard no_grad;
        const auto [q1t, q2t] = critic_target.forward(next_obs, na, next_mask);
        y = target(q1t, q2t);
      }
      std::tie(q1, q2) = critic.forward(obs, replay_act, mask);
      critic_loss = at::mse_loss(q1, y) + at::mse_loss(q2, y);
      critic_loss.backward();
    } else {
      // the same arithmetic on two threads, in three balanced rounds: (pi' and Q1' | Q2),
      // (Q1 | Q2'), then each critic's loss and backward. The loss is a sum of one term per
      // critic and the critics share nothing, so each term's backward alone gives its critic's
      // gradients, the same values as the sum's backward.
      torch::Tensor na, q1t, q2t, l1, l2;
      second_->both(
          [&] {
            na = next_act();
            torch::NoGradGuard no_grad;
            q1t = critic_target.q(0, next_obs, na, next_mask);
          },
          [&] { q2 = critic.q(1, obs, replay_act, mask); });
      second_->both([&] { q1 = critic.q(0, obs, replay_act, mask); },
                    [&] {
                      torch::NoGradGuard no_grad;
                      q2t = critic_target.q(1, next_obs, na, next_mask);
                    });
      const auto y = target(q1t, q2t);
      second_->both(
          [&] {
            l1 = at::mse_loss(q1, y);
            l1.backward();
          },
          [&] {
            l2 = at::mse_loss(q2, y);
            l2.backward();
          });
      torch::NoGradGuard no_grad;
      critic_loss = l1 + l2;
    }
    UpdateStats s;
    s.critic_loss = critic_loss.item<double>();
    s.q_mean = q1.mean().item<double>();
    s.actor_loss = std::numeric_limits<double>::quiet_NaN();
    if (!learner_.step_critic(s.critic_loss)) return s;  // not finite: no step
    if (learner_.actor_due()) {
      torch::Tensor actor_loss;
      auto actor_step = [&] {
        // actor loss, eq. (4): the past actions stay, the current one comes from the policy
        const auto past = act.slice(1, 0, W - 1);
        const auto act_pi = actor.policy_window(obs, past, mask, torch::Tensor());  // [B, W, A]
        const torch::Tensor q = critic.q1(obs, act_pi, mask);
        actor_loss = -q.mean();
        learner_.zero_actor_grad();
        // gradients for the actor's parameters only: the critic's would be discarded (its next
        // zero_grad), and parts of the critic that do not see pi(s̄_t) (an observation encoder)
        // are then skipped by the backward altogether
        actor_loss.backward({}, c10::nullopt, false, actor.parameters());
        learner_.step_actor(actor_loss.item<double>());  // and its target; neither when not finite
      };
      // the critic's targets follow the critic updated above; the actor step only reads the critic
      auto critic_polyak = [&] { learner_.polyak_critic(); };
      if (second_) {
        second_->both(actor_step, critic_polyak);
      } else {
        actor_step();
        critic_polyak();
      }
      s.actor_loss = actor_loss.item<double>();
      s.actor_updated = true;
    }
    return s;
  }

  void save(std::ostream& os) const override {
    torch::serialize::OutputArchive ar;
    learner_.save(ar);
    ar.save_to(os);
  }

  void load(std::istream& is) override {
    read_agent_archive(is, learner_.algo(), [this](torch::serialize::InputArchive& ar) { learner_.load(ar); });
  }

  ParamCount params() const override { return learner_.params(); }

 private:
  int history_;
  AlgoSpec spec_;
  Td3Learner<nets::ActorBase, nets::TwinCriticBase> learner_;
  std::unique_ptr<SecondThread> second_;          // train.critic_threads 2, from the first update on
  std::vector<float>* attention_sink_ = nullptr;  // record_attention()
  std::vector<torch::Tensor> attention_weights_;
};

}  // namespace

std::unique_ptr<Algorithm> make_td3_agent(std::string name, int history, AlgoSpec spec, ActorFactory make_actor,
                                          CriticFactory make_critic, const Td3Options& options, std::uint64_t seed) {
  return std::make_unique<Td3Agent>(std::move(name), history, spec, make_actor, make_critic, options, seed);
}

}  // namespace caerl::algos

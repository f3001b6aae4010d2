// The TD3 update. Equation numbers refer to the CAE-TD3 paper (Sec. IV, eqs. (3) and (4)):
// (3) the critic target y = r + gamma * min_i Q'_i(s̄_{t+1}, [a_{t-N+1..t}, pi'(s̄_{t+1}) + eps]),
// (4) the actor loss -Q1(s̄_t, [a_{t-N..t-1}, pi(s̄_t)]). With N = 0 this is plain TD3.
#include "algos/td3_core.h"

#include <cmath>
#include <functional>
#include <istream>
#include <limits>
#include <ostream>

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/from_blob.h>
#include <ATen/ops/min.h>
#include <ATen/ops/randn.h>
#include <torch/autograd.h>
#include <torch/optim/adam.h>
#include <torch/serialize/input-archive.h>
#include <torch/serialize/output-archive.h>
#include <torch/utils.h>

#include "algos/td3_learner.h"
#include "algos/twin_executor.h"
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

  // One update of eqs. (3)-(4) on a batch of windows (Fujimoto et al. 2018's TD3 on histories).
  UpdateStats update(const buffer::TrainingBatch& batch) override {
    const Td3Options& o = learner_.options();
    CAERL_CHECK(batch.windows != nullptr, learner_.algo(), ": trains on windows, not subsequences");
    const buffer::Batch& b = *batch.windows;
    const std::int64_t B = b.batch, W = b.window, D = b.obs_dim, A = b.act_dim;
    CAERL_CHECK(W == history_ + 1 && D == spec_.obs_dim && A == spec_.act_dim, learner_.algo(),
                ": batch shape does not match the algorithm (window ", W, ", obs ", D, ", act ", A, ")");
    const auto obs = view(b.obs, {B, W, D}), act = view(b.act, {B, W, A}), mask = view(b.mask, {B, W});
    const auto next_obs = view(b.next_obs, {B, W, D}), next_mask = view(b.next_mask, {B, W});
    const auto reward = view(b.reward, {B, 1}), done = view(b.done, {B, 1});
    nets::ActorBase& actor = learner_.actor();
    if (!executor_) executor_ = make_twin_executor(o.critic_threads);  // its thread, from the first update on

    // eps = clip(N(0, sigma), -c, c), and the replayed window ā_t (the stored one; CAE-TD3
    // variant 2 has the actor generate its history part)
    torch::Tensor noise, replay_act;
    {
      torch::NoGradGuard no_grad;
      noise = (at::randn({B, A}, learner_.noise_generator(), at::kFloat) * o.policy_noise)
                  .clamp(-o.noise_clip, o.noise_clip);
      replay_act = actor.replay_window(obs, act, mask);
    }
    // the critics, eq. (3): y = r + gamma (1 - d) min_i Q'_i(s̄_{t+1}, ā_{t+1}) with ā_{t+1} =
    // [a_{t-N+1..t}, pi'(s̄_{t+1}) + eps], and the loss sum_i (Q_i(s̄_t, ā_t) - y)^2
    learner_.zero_critic_grad();
    const TwinCriticResult c = executor_->critic_step(
        {learner_.critic(), learner_.critic_target(), obs, replay_act, mask, next_obs, next_mask,
         [&] {
           torch::NoGradGuard no_grad;
           return learner_.actor_target().policy_window(next_obs, act.slice(1, 1, W), next_mask, noise);
         },
         [&](const torch::Tensor& q1t, const torch::Tensor& q2t) {
           torch::NoGradGuard no_grad;
           return reward + o.gamma * (1.0 - done) * at::min(q1t, q2t);
         }});
    UpdateStats s;
    s.critic_loss = c.loss.item<double>();
    s.q_mean = c.q1.mean().item<double>();
    s.actor_loss = std::numeric_limits<double>::quiet_NaN();
    // no step when the loss is not finite; the actor's turn every policy_delay-th update
    if (!learner_.step_critic(s.critic_loss) || !learner_.actor_due()) return s;

    // every policy_delay-th update, the actor, eq. (4): -Q1(s̄_t, [a_{t-N..t-1}, pi(s̄_t)]), plus
    // w * mean_b sum_k u_bk^2 over its tanh pre-activations u when algo.policy_pre_activation_weight
    // w > 0 (nets/policy.h). Gradients for the actor's parameters only (the critic's would be
    // discarded, and parts of the critic that do not see pi(s̄_t) are skipped); the critics'
    // targets follow the critics meanwhile (the actor step only reads the critic). Logged: the
    // Q term.
    torch::Tensor q_term;
    executor_->both(
        [&] {
          torch::Tensor penalty;
          {
            const nets::PreActivationRecording recording(actor);
            const auto act_pi = actor.policy_window(obs, act.slice(1, 0, W - 1), mask, torch::Tensor());
            q_term = -learner_.critic().q1(obs, act_pi, mask).mean();
            penalty = actor.take_pre_activation_penalty();
          }
          CAERL_CHECK(penalty.defined() || actor.pre_activation_weight() == 0.0, learner_.algo(),
                      ": algo.policy_pre_activation_weight > 0, but the actor's forward recorded no tanh "
                      "pre-activations (its actions must come from ActorBase::squash)");
          const auto actor_loss = penalty.defined() ? q_term + penalty : q_term;
          learner_.zero_actor_grad();
          actor_loss.backward({}, c10::nullopt, false, actor.parameters());
          learner_.step_actor(actor_loss.item<double>());  // and its target; neither when not finite
        },
        [&] { learner_.polyak_critic(); });
    s.actor_loss = q_term.item<double>();
    s.actor_updated = true;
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
  std::unique_ptr<TwinExecutor> executor_;        // train.critic_threads, from the first update on
  std::vector<float>* attention_sink_ = nullptr;  // record_attention()
  std::vector<torch::Tensor> attention_weights_;
};

}  // namespace

std::unique_ptr<Algorithm> make_td3_agent(std::string name, int history, AlgoSpec spec, ActorFactory make_actor,
                                          CriticFactory make_critic, const Td3Options& options, std::uint64_t seed) {
  return std::make_unique<Td3Agent>(std::move(name), history, spec, make_actor, make_critic, options, seed);
}

}  // namespace caerl::algos

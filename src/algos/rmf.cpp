// rmf: the recurrent model-free TD3 of Ni, Eysenbach, Salakhutdinov 2022 (pomdp-baselines,
// "separate" actor and critic RNNs; docs/algorithms/rmf.md), trained on subsequences (Algorithm::sequence_length()).
//
// The update is the TD3 update of algos/td3_core.cpp applied at every position k of a sampled
// subsequence, with the history summarised by the RNN hidden state h_k instead of a window.
// Equation numbers refer to the CAE-TD3 paper, as in td3_core.cpp:
// (3) y_k = r_k + gamma (1 - done_k) min_i Q'_i(h'_{k+1}, pi'(h'_{k+1}) + eps),
// (4) actor loss -min(Q1, Q2)(h_k, pi(h_k)) (pomdp-baselines; -Q1 with actor_loss_min_q: false),
// both averaged over the valid (mask 1) positions.
#include "nets/rmf.h"

#include <algorithm>
#include <cmath>
#include <istream>
#include <limits>
#include <memory>
#include <ostream>

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/from_blob.h>
#include <ATen/ops/full.h>
#include <ATen/ops/min.h>
#include <ATen/ops/randn.h>
#include <ATen/ops/tensor.h>
#include <ATen/ops/zeros.h>
#include <torch/autograd.h>
#include <torch/optim/adam.h>
#include <torch/serialize/input-archive.h>
#include <torch/serialize/output-archive.h>
#include <torch/utils.h>

#include "algos/descriptor.h"
#include "algos/td3_core.h"
#include "algos/td3_learner.h"
#include "config/schema.h"
#include "core/error.h"
#include "nets/mlp.h"

namespace caerl::algos {

namespace {

using torch::Tensor;

Tensor view(const std::vector<float>& v, at::IntArrayRef shape) {
  return at::from_blob(const_cast<float*>(v.data()), shape, at::kFloat);
}

nets::RmfOptions rmf_options(const config::RunConfig& cfg, const AlgoSpec& spec) {
  const auto& r = cfg.algo.rmf;
  nets::RmfOptions o;
  o.obs_dim = spec.obs_dim;
  o.act_dim = spec.act_dim;
  o.cell = nets::parse_rnn_cell(r.rnn);
  o.hidden = r.hidden;
  o.obs_embed = r.obs_embed;
  o.action_embed = r.action_embed;
  o.reward_embed = r.reward_embed;
  o.shortcut = r.shortcut;
  o.heads = r.heads;
  CAERL_CHECK(!o.heads.empty(), "algo.rmf.heads: at least one hidden layer");
  return o;
}

class RmfAgent final : public Algorithm {
 public:
  RmfAgent(const nets::RmfOptions& net, const Td3Options& o, int seq_len, std::uint64_t seed)
      : spec_{static_cast<int>(net.obs_dim), static_cast<int>(net.act_dim)},
        seq_len_(seq_len),
        learner_(
            "rmf", o, seed, [&net] { return nets::RmfActor(net).ptr(); },
            [&net] { return nets::RmfCritic(net).ptr(); }) {
    for (auto& st : state_) st = learner_.actor().initial_state(1);
  }

  std::string name() const override { return learner_.algo(); }
  int history() const override { return 0; }  // the acting window is the current observation
  int obs_dim() const override { return spec_.obs_dim; }
  int act_dim() const override { return spec_.act_dim; }
  int sequence_length() const override { return seq_len_; }
  std::int64_t updates() const override { return learner_.updates(); }

  void begin_episode(ActContext ctx) override { state(ctx) = learner_.actor().initial_state(1); }

  void act(const ActInput& in, float* action, ActContext ctx) override {
    torch::NoGradGuard no_grad;
    const auto [obs, prev_act, prev_reward] = step_input(in);
    const Tensor a = learner_.actor().step(obs, prev_act, prev_reward, state(ctx)).contiguous();  // [1, A]
    std::copy(a.data_ptr<float>(), a.data_ptr<float>() + spec_.act_dim, action);
  }

  void observe(const ActInput& in, const float* /*action_taken*/, ActContext ctx) override {
    torch::NoGradGuard no_grad;
    const auto [obs, prev_act, prev_reward] = step_input(in);
    learner_.actor().advance(obs, prev_act, prev_reward, state(ctx));
  }

  UpdateStats update(const buffer::TrainingBatch& batch) override {
    CAERL_CHECK(batch.sequences != nullptr, "rmf trains on subsequences (of algo.rmf.seq_len steps), not on windows");
    const buffer::SequenceBatch& b = *batch.sequences;
    const std::int64_t B = b.batch, L = b.length, D = b.obs_dim, A = b.act_dim;
    CAERL_CHECK(D == spec_.obs_dim && A == spec_.act_dim && L > 0 && B > 0,
                "rmf: sequence batch shape does not match the algorithm (obs ", D, ", act ", A, ")");
    const Tensor obs = view(b.obs, {B, L, D});
    const Tensor next_obs = view(b.next_obs, {B, L, D});
    const Tensor act = view(b.act, {B, L, A});
    const Tensor prev_act = view(b.prev_act, {B, L, A});
    const Tensor reward = view(b.reward, {B, L, 1});
    const Tensor prev_reward = view(b.prev_reward, {B, L, 1});
    const Tensor done = view(b.done, {B, L, 1});
    const Tensor mask = view(b.mask, {B, L, 1});
    const Tensor valid = mask.sum().clamp_min(1.0);  // number of valid positions
    const Td3Options& o = learner_.options();
    nets::RmfActorImpl& actor = learner_.actor();
    nets::RmfCriticImpl& critic = learner_.critic();

    // critic target, eq. (3), at every position k. As in pomdp-baselines (policy_rnn.py), the
    // target networks run once over the L + 1 steps o_0, o_1..o_L (the next observations) with
    // previous actions a_{-1}, a_0..a_{L-1} and rewards r_{-1}, r_0..r_{L-1}, so h'_{k+1} has
    // seen the whole subsequence up to o_{k+1}; position k + 1 gives the target of step k
    Tensor y;
    {
      torch::NoGradGuard no_grad;
      const Tensor obs_ext = at::cat({obs.slice(1, 0, 1), next_obs}, 1);        // [B, L+1, D]
      const Tensor act_ext = at::cat({prev_act.slice(1, 0, 1), act}, 1);        // [B, L+1, A]
      const Tensor rew_ext = at::cat({prev_reward.slice(1, 0, 1), reward}, 1);  // [B, L+1, 1]
      const Tensor noise = (at::randn({B, L, A}, learner_.noise_generator(), at::kFloat) * o.policy_noise)
                               .clamp(-o.noise_clip, o.noise_clip);
      const Tensor a_next = (learner_.actor_target().forward(obs_ext, act_ext, rew_ext, 1) + noise).clamp(-1.0, 1.0);
      const auto [q1t, q2t] = learner_.critic_target().forward(obs_ext, act_ext, rew_ext, a_next, 1);
      y = reward + o.gamma * (1.0 - done) * at::min(q1t, q2t);  // [B, L, 1]
    }

    // critic loss: both heads' squared errors, summed over valid positions, / number of them
    const auto [q1, q2] = critic.forward(obs, prev_act, prev_reward, act);  // [B, L, 1]
    const Tensor critic_loss = ((q1 - y).square() * mask).sum() / valid + ((q2 - y).square() * mask).sum() / valid;
    learner_.zero_critic_grad();
    critic_loss.backward();
    UpdateStats s;
    s.critic_loss = critic_loss.item<double>();
    s.q_mean = ((q1.detach() * mask).sum() / valid).item<double>();
    s.actor_loss = std::numeric_limits<double>::quiet_NaN();
    if (!learner_.step_critic(s.critic_loss)) return s;  // not finite: no step
    if (learner_.actor_due()) {
      // actor loss, eq. (4), with the critic just updated (pomdp-baselines' order). The critic's
      // RNN input is the stored history, so only its action shortcut sees pi(h_k): frozen_q
      // differentiates through that path alone (the same gradient, without the critic's)
      const Tensor a_pi = actor.forward(obs, prev_act, prev_reward);  // [B, L, A]
      const Tensor q = critic.frozen_q(obs, prev_act, prev_reward, a_pi, o.actor_loss_min_q);
      const Tensor actor_loss = -(q * mask).sum() / valid;
      learner_.zero_actor_grad();
      actor_loss.backward();
      s.actor_loss = actor_loss.item<double>();
      s.actor_updated = true;
      // the critic's targets follow the critic stepped above (the actor step does not touch it)
      learner_.polyak_critic();
      learner_.step_actor(s.actor_loss);  // and its target; neither when not finite
    }
    return s;
  }

  void save(std::ostream& os) const override {
    torch::serialize::OutputArchive ar;
    learner_.save(ar);
    // the acting hidden states (checkpoints happen mid-episode)
    for (int c = 0; c < 2; ++c) {
      ar.write(state_key(c, "h"), state_[c].h);
      if (state_[c].c.defined()) ar.write(state_key(c, "c"), state_[c].c);
    }
    ar.save_to(os);
  }

  void load(std::istream& is) override {
    read_agent_archive(is, learner_.algo(), [this](torch::serialize::InputArchive& ar) {
      learner_.load(ar);
      for (int c = 0; c < 2; ++c) {
        nets::RnnState s = learner_.actor().initial_state(1);
        ar.read(state_key(c, "h"), s.h);
        if (s.c.defined()) ar.read(state_key(c, "c"), s.c);
        state_[c] = s;
      }
    });
  }

  ParamCount params() const override { return learner_.params(); }

 private:
  struct StepTensors {
    Tensor obs, prev_act, prev_reward;
  };
  // the current observation (window position W - 1 = 0), a_{t-1}, r_{t-1}: [1, D], [1, A], [1, 1]
  StepTensors step_input(const ActInput& in) const {
    StepTensors t;
    t.obs = at::from_blob(const_cast<float*>(in.obs), {1, spec_.obs_dim}, at::kFloat);
    t.prev_act = in.prev_act ? at::from_blob(const_cast<float*>(in.prev_act), {1, spec_.act_dim}, at::kFloat)
                             : at::zeros({1, spec_.act_dim});
    t.prev_reward = at::full({1, 1}, in.prev_reward);
    return t;
  }
  nets::RnnState& state(ActContext ctx) { return state_[ctx == ActContext::kTrain ? 0 : 1]; }
  static std::string state_key(int c, const char* part) {
    return std::string(c == 0 ? "state_train_" : "state_eval_") + part;
  }
  AlgoSpec spec_;
  int seq_len_;
  Td3Learner<nets::RmfActorImpl, nets::RmfCriticImpl> learner_;
  nets::RnnState state_[2];  // acting hidden state per context: train, eval
};

}  // namespace

// the history is 0 (its descriptor's rule, checked by the registry)
std::unique_ptr<Algorithm> make_rmf(const config::RunConfig& cfg, const AlgoSpec& spec, int /*history*/) {
  Td3Options o = td3_options(cfg);
  o.actor_loss_min_q = cfg.algo.rmf.actor_loss_min_q;
  return std::make_unique<RmfAgent>(rmf_options(cfg, spec), o, static_cast<int>(cfg.algo.rmf.seq_len),
                                    static_cast<std::uint64_t>(cfg.seed));
}

Descriptor rmf_descriptor() {
  Descriptor d;
  d.traits.id = "rmf";
  d.traits.summary = "recurrent model-free TD3: RNN actor and critics on subsequences (Ni et al. 2022)";
  d.traits.default_history = 0;  // the RNN state holds the past; acting sees o_t only
  // pomdp-baselines' recurrent TD3: no delayed policy update, batch of 64 subsequences of 64 steps
  d.traits.preset = "algo: {policy_delay: 1}\ntrain: {batch_size: 64}\n";
  d.traits.independent_critics = false;  // the two critics share their RNN
  d.traits.td3_core = false;             // its own sequence update (below)
  d.traits.sequences = true;
  d.traits.history_problem = [](long long h) {
    return h > 0 ? "rmf summarises the past in its RNN state (history 0; its training subsequences are "
                   "algo.rmf.seq_len steps)"
                 : "";
  };
  // pomdp-baselines: 10 random-action rollouts' worth of steps at the time limit before the
  // first update (num_init_rollouts_pool 10: 10 x 1000 on its MuJoCo tasks; Pendulum-v1's
  // episodes are 200 steps)
  d.traits.start_steps = [](const std::string& env) -> long long { return env == "Pendulum-v1" ? 2'000 : 10'000; };
  // a subsequence must fit in the buffer, or sampling fails at the first update
  d.traits.cross_checks = [](const config::RunConfig& c, std::vector<config::ConfigProblem>& out) {
    if (c.algo.rmf.seq_len > c.buffer.capacity) {
      out.push_back({"algo.rmf.seq_len", "buffer.capacity",
                     "longer than buffer.capacity (" + std::to_string(c.buffer.capacity) + "), got " +
                         std::to_string(c.algo.rmf.seq_len)});
    }
  };
  d.make = make_rmf;
  // pomdp-baselines' recurrent TD3 (scripts/bench/rmf_update.py) on subsequences of L steps
  d.python = {"rmf_update.py", "rmf", [](const PythonReferenceInput& in, std::string*) {
                return "--obs-dim " + std::to_string(in.obs_dim) + " --act-dim " + std::to_string(in.act_dim) +
                       " --batch " + std::to_string(in.batch) + " --seq-len " + std::to_string(in.sequence_length);
              }};
  return d;
}

}  // namespace caerl::algos

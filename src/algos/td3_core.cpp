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

#include "algos/param_block.h"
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
      : name_(std::move(name)), history_(history), spec_(spec), o_(o) {
    torch::manual_seed(seed);
    actor_ = make_actor();
    actor_target_ = make_actor();
    actor_->set_pre_activation_weight(o.policy_pre_activation_weight);  // the target is never trained
    critic_ = make_critic();
    critic_target_ = make_critic();
    nets::polyak(*actor_target_, *actor_, 1.0);
    nets::polyak(*critic_target_, *critic_, 1.0);
    for (auto& p : actor_target_->parameters()) p.set_requires_grad(false);
    for (auto& p : critic_target_->parameters()) p.set_requires_grad(false);
    // each network's parameters in one buffer: Adam, Polyak and zero_grad are a few ops each
    actor_block_ = std::make_unique<ParamBlock>(*actor_, true);
    critic_block_ = std::make_unique<ParamBlock>(*critic_, true);
    actor_target_block_ = std::make_unique<ParamBlock>(*actor_target_, false);
    critic_target_block_ = std::make_unique<ParamBlock>(*critic_target_, false);
    actor_opt_ = std::make_unique<BlockAdam>(*actor_block_, o.actor_lr);
    critic_opt_ = std::make_unique<BlockAdam>(*critic_block_, o.critic_lr);
    gen_ = at::make_generator<at::CPUGeneratorImpl>(seed ^ 0x5DEECE66DULL);
    if (o.critic_threads > 1) {
      CAERL_CHECK(critic_->independent(), name_,
                  ": train.critic_threads 2 needs two critics that share nothing; this one's share parts");
    }
  }

  std::string name() const override { return name_; }
  int history() const override { return history_; }
  int obs_dim() const override { return spec_.obs_dim; }
  int act_dim() const override { return spec_.act_dim; }
  std::int64_t updates() const override { return updates_; }

  void act(const ActInput& in, float* action, ActContext /*ctx*/) override {
    torch::NoGradGuard no_grad;
    const int W = history_ + 1;
    const auto obs = at::from_blob(const_cast<float*>(in.obs), {1, W, spec_.obs_dim}, at::kFloat);
    const auto past = at::from_blob(const_cast<float*>(in.past_act), {1, W - 1, spec_.act_dim}, at::kFloat);
    const auto mask = at::from_blob(const_cast<float*>(in.mask), {1, W}, at::kFloat);
    const auto a = actor_->forward(obs, past, mask).contiguous();  // [1, A]
    std::copy(a.data_ptr<float>(), a.data_ptr<float>() + spec_.act_dim, action);
    if (attention_sink_ != nullptr && !attention_weights_.empty()) {
      // [1, H, L, L] -> the mean over the heads [L, L]; each row still sums to 1
      const auto w = attention_weights_.back().mean(1).contiguous();
      attention_sink_->insert(attention_sink_->end(), w.data_ptr<float>(), w.data_ptr<float>() + w.numel());
      attention_weights_.clear();
    }
  }

  AttentionLayout attention_layout() const override {
    auto* enc = actor_->observation_encoder();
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
    auto* enc = actor_->observation_encoder();
    if (enc == nullptr) {
      Algorithm::record_attention(sink);  // throws, naming the algorithms that have attention
      return;
    }
    attention_sink_ = sink;
    attention_weights_.clear();
    enc->record_attention(sink != nullptr ? &attention_weights_ : nullptr);
  }

  UpdateStats update(const buffer::TrainingBatch& batch) override {
    CAERL_CHECK(batch.windows != nullptr, name_, ": trains on windows, not subsequences");
    const buffer::Batch& b = *batch.windows;
    const std::int64_t B = b.batch, W = b.window, D = b.obs_dim, A = b.act_dim;
    CAERL_CHECK(W == history_ + 1 && D == spec_.obs_dim && A == spec_.act_dim, name_,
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
    torch::Tensor noise, replay_act;
    {
      torch::NoGradGuard no_grad;
      noise = (at::randn({B, A}, gen_, at::kFloat) * o_.policy_noise).clamp(-o_.noise_clip, o_.noise_clip);
      replay_act = actor_->replay_window(obs, act, mask);  // [B, W, A]
    }
    // critic target, eq. (3): next window's past actions are a_{t-N+1..t}, then
    // [a_{t-N+1..t}, pi'(s̄_{t+1}) + eps]: [B, W, A]
    const auto next_past = act.slice(1, 1, W);  // [B, W-1, A]
    auto next_act = [&] {
      torch::NoGradGuard no_grad;
      return actor_target_->policy_window(next_obs, next_past, next_mask, noise);
    };
    auto target = [&](const torch::Tensor& q1t, const torch::Tensor& q2t) {
      torch::NoGradGuard no_grad;
      return reward + o_.gamma * (1.0 - done) * at::min(q1t, q2t);  // [B, 1]
    };
    if (o_.critic_threads > 1 && !second_) second_ = std::make_unique<SecondThread>();  // first update
    critic_opt_->zero_grad();
    torch::Tensor q1, q2, critic_loss;
    if (!second_) {
      const auto na = next_act();
      torch::Tensor y;
      {
        torch::NoGradGuard no_grad;
        const auto [q1t, q2t] = critic_target_->forward(next_obs, na, next_mask);
        y = target(q1t, q2t);
      }
      std::tie(q1, q2) = critic_->forward(obs, replay_act, mask);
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
            q1t = critic_target_->q(0, next_obs, na, next_mask);
          },
          [&] { q2 = critic_->q(1, obs, replay_act, mask); });
      second_->both([&] { q1 = critic_->q(0, obs, replay_act, mask); },
                    [&] {
                      torch::NoGradGuard no_grad;
                      q2t = critic_target_->q(1, next_obs, na, next_mask);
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
    // a non-finite loss takes no step: the networks stay those that gave it (the trainer stops
    // the run and checkpoints them for inspection)
    if (!std::isfinite(s.critic_loss)) return s;
    critic_opt_->step();
    ++updates_;
    if (updates_ % o_.policy_delay == 0) {
      torch::Tensor actor_loss;
      auto actor_step = [&] {
        // actor loss, eq. (4): the past actions stay, the current one comes from the policy
        const auto past = act.slice(1, 0, W - 1);
        const auto act_pi = actor_->policy_window(obs, past, mask, torch::Tensor());  // [B, W, A]
        const torch::Tensor q = critic_->q1(obs, act_pi, mask);
        actor_loss = -q.mean();
        actor_opt_->zero_grad();
        // gradients for the actor's parameters only: the critic's would be discarded (its next
        // zero_grad), and parts of the critic that do not see pi(s̄_t) (an observation encoder)
        // are then skipped by the backward altogether
        actor_loss.backward({}, c10::nullopt, false, actor_->parameters());
        if (!std::isfinite(actor_loss.item<double>())) return;  // no step, as for the critic
        actor_opt_->step();
        polyak(*actor_target_block_, *actor_block_, o_.tau);
      };
      // the critic's targets follow the critic updated above; the actor step only reads the critic
      auto critic_polyak = [&] { polyak(*critic_target_block_, *critic_block_, o_.tau); };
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
    save_td3_state(ar, state());
    ar.save_to(os);
  }

  void load(std::istream& is) override {
    read_agent_archive(is, name_, [this](torch::serialize::InputArchive& ar) { load_td3_state(ar, state()); });
    // the loaded tensors replaced the buffers' views: back into the buffers
    for (auto* b : {actor_block_.get(), critic_block_.get(), actor_target_block_.get(), critic_target_block_.get()}) {
      b->adopt();
    }
    actor_opt_->adopt();
    critic_opt_->adopt();
  }

  ParamCount params() const override {
    ParamCount c;
    c.total = nets::count_params(*actor_) + nets::count_params(*critic_);
    c.paper_rule = nets::count_params(*actor_) + critic_->single_critic_params();
    return c;
  }

 private:
  Td3State state() const {
    // the archive functions read through these pointers; load() writes through them
    auto* self = const_cast<Td3Agent*>(this);
    return {name_,
            self->actor_.get(),
            self->actor_target_.get(),
            self->critic_.get(),
            self->critic_target_.get(),
            &self->actor_opt_->optimizer(),
            &self->critic_opt_->optimizer(),
            &self->gen_,
            &self->updates_};
  }

  std::string name_;
  int history_;
  AlgoSpec spec_;
  Td3Options o_;
  std::shared_ptr<nets::ActorBase> actor_, actor_target_;
  std::shared_ptr<nets::TwinCriticBase> critic_, critic_target_;
  std::unique_ptr<ParamBlock> actor_block_, critic_block_, actor_target_block_, critic_target_block_;
  std::unique_ptr<BlockAdam> actor_opt_, critic_opt_;
  at::Generator gen_;
  std::int64_t updates_ = 0;
  std::unique_ptr<SecondThread> second_;          // train.critic_threads 2, from the first update on
  std::vector<float>* attention_sink_ = nullptr;  // record_attention()
  std::vector<torch::Tensor> attention_weights_;
};

}  // namespace

std::unique_ptr<Algorithm> make_td3_agent(std::string name, int history, AlgoSpec spec, ActorFactory make_actor,
                                          CriticFactory make_critic, const Td3Options& options, std::uint64_t seed) {
  return std::make_unique<Td3Agent>(std::move(name), history, spec, make_actor, make_critic, options, seed);
}

namespace {
void save_module(torch::serialize::OutputArchive& ar, const std::string& key, const torch::nn::Module& m) {
  torch::serialize::OutputArchive sub;
  m.save(sub);
  ar.write(key, sub);
}

std::string shape_text(c10::IntArrayRef shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

std::string unfit(const std::string& algo) { return "checkpoint does not fit this " + algo + " agent: "; }

// a LibTorch error's message without its backtrace, first line only
std::string first_line(const c10::Error& e) {
  const std::string what = e.what_without_backtrace();
  return what.substr(0, what.find('\n'));
}

// Module::load, refusing a checkpoint that does not fit: LibTorch reads a tensor by set_(), which
// takes the checkpoint's shape, so td3's actor would load into fw_td3's (a wider input) unnoticed
void load_module(torch::serialize::InputArchive& ar, const std::string& algo, const std::string& key,
                 torch::nn::Module& m) {
  using Shapes = std::vector<std::pair<std::string, std::vector<std::int64_t>>>;
  const auto shapes = [](const torch::OrderedDict<std::string, torch::Tensor>& tensors) {
    Shapes v;
    for (const auto& t : tensors) v.emplace_back(t.key(), t.value().sizes().vec());
    return v;
  };
  const Shapes params = shapes(m.named_parameters(true)), buffers = shapes(m.named_buffers(true));
  torch::serialize::InputArchive sub;
  try {
    ar.read(key, sub);
    m.load(sub);  // throws for a tensor the checkpoint lacks
  } catch (const c10::Error& e) {
    throw Error(unfit(algo) + key + ": " + first_line(e));
  }
  const auto check = [&](const Shapes& before, const torch::OrderedDict<std::string, torch::Tensor>& after) {
    for (const auto& [name, shape] : before) {
      const auto loaded = after[name].sizes();
      CAERL_CHECK(loaded.vec() == shape, unfit(algo), key, ".", name, " is ", shape_text(loaded),
                  " in the checkpoint, ", shape_text(shape), " here");
    }
  };
  check(params, m.named_parameters(true));
  check(buffers, m.named_buffers(true));
}
}  // namespace

void save_td3_state(torch::serialize::OutputArchive& ar, const Td3State& s) {
  if (!s.algo.empty()) ar.write("algo", c10::IValue(s.algo));
  save_module(ar, "actor", *s.actor);
  save_module(ar, "actor_target", *s.actor_target);
  save_module(ar, "critic", *s.critic);
  save_module(ar, "critic_target", *s.critic_target);
  torch::serialize::OutputArchive aopt, copt;
  s.actor_opt->save(aopt);
  s.critic_opt->save(copt);
  ar.write("actor_opt", aopt);
  ar.write("critic_opt", copt);
  ar.write("noise_rng", s.noise_gen->get_state());
  ar.write("updates", torch::tensor(*s.updates));
}

void load_td3_state(torch::serialize::InputArchive& ar, const Td3State& s) {
  c10::IValue algo;
  if (ar.try_read("algo", algo)) {
    const std::string id = algo.isString() ? algo.toStringRef() : std::string("?");
    CAERL_CHECK(id == s.algo, "checkpoint of algorithm '", id, "' does not fit this ", s.algo, " agent");
  }
  load_module(ar, s.algo, "actor", *s.actor);
  load_module(ar, s.algo, "actor_target", *s.actor_target);
  load_module(ar, s.algo, "critic", *s.critic);
  load_module(ar, s.algo, "critic_target", *s.critic_target);
  torch::serialize::InputArchive aopt, copt;
  ar.read("actor_opt", aopt);
  ar.read("critic_opt", copt);
  s.actor_opt->load(aopt);
  s.critic_opt->load(copt);
  torch::Tensor rng, updates;
  ar.read("noise_rng", rng);
  s.noise_gen->set_state(rng);
  ar.read("updates", updates);
  *s.updates = updates.item<std::int64_t>();
}

void read_agent_archive(std::istream& is, const std::string& algo,
                        const std::function<void(torch::serialize::InputArchive&)>& read) {
  try {
    torch::serialize::InputArchive ar;
    ar.load_from(is);
    read(ar);
  } catch (const c10::Error& e) {
    throw Error(unfit(algo) + first_line(e));
  }
}

}  // namespace caerl::algos

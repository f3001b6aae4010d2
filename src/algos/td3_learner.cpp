#include "algos/td3_learner.h"

#include <cmath>
#include <istream>

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/core/ivalue.h>
#include <ATen/ops/tensor.h>
#include <torch/serialize/input-archive.h>
#include <torch/serialize/output-archive.h>

#include "core/error.h"
#include "nets/mlp.h"

namespace caerl::algos {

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

Td3LearnerCore::Td3LearnerCore(std::string algo, const Td3Options& o, std::uint64_t seed)
    : algo_(std::move(algo)), o_(o), gen_(at::make_generator<at::CPUGeneratorImpl>(seed ^ 0x5DEECE66DULL)) {
  torch::manual_seed(seed);
}

void Td3LearnerCore::adopt_networks(torch::nn::Module& actor, torch::nn::Module& actor_target,
                                    torch::nn::Module& critic, torch::nn::Module& critic_target) {
  nets::polyak(actor_target, actor, 1.0);
  nets::polyak(critic_target, critic, 1.0);
  for (auto& p : actor_target.parameters()) p.set_requires_grad(false);
  for (auto& p : critic_target.parameters()) p.set_requires_grad(false);
  // each network's parameters in one buffer: Adam, Polyak and zero_grad are a few ops each
  actor_block_ = std::make_unique<ParamBlock>(actor, true);
  critic_block_ = std::make_unique<ParamBlock>(critic, true);
  actor_target_block_ = std::make_unique<ParamBlock>(actor_target, false);
  critic_target_block_ = std::make_unique<ParamBlock>(critic_target, false);
  actor_opt_ = std::make_unique<BlockAdam>(*actor_block_, o_.actor_lr);
  critic_opt_ = std::make_unique<BlockAdam>(*critic_block_, o_.critic_lr);
}

bool Td3LearnerCore::step_critic(double loss) {
  if (!std::isfinite(loss)) return false;
  critic_opt_->step();
  ++updates_;
  return true;
}

void Td3LearnerCore::step_actor(double loss) {
  if (!std::isfinite(loss)) return;  // no step, as for the critic
  actor_opt_->step();
  polyak(*actor_target_block_, *actor_block_, o_.tau);
}

void Td3LearnerCore::polyak_critic() { polyak(*critic_target_block_, *critic_block_, o_.tau); }

void Td3LearnerCore::save(torch::serialize::OutputArchive& ar) const {
  if (!algo_.empty()) ar.write("algo", c10::IValue(algo_));  // (an agent built without an id writes none)
  save_module(ar, "actor", actor_block_->module());
  save_module(ar, "actor_target", actor_target_block_->module());
  save_module(ar, "critic", critic_block_->module());
  save_module(ar, "critic_target", critic_target_block_->module());
  torch::serialize::OutputArchive aopt, copt;
  actor_opt_->optimizer().save(aopt);
  critic_opt_->optimizer().save(copt);
  ar.write("actor_opt", aopt);
  ar.write("critic_opt", copt);
  ar.write("noise_rng", gen_.get_state());
  ar.write("updates", torch::tensor(updates_));
}

void Td3LearnerCore::load(torch::serialize::InputArchive& ar) {
  c10::IValue algo;
  if (ar.try_read("algo", algo)) {
    const std::string id = algo.isString() ? algo.toStringRef() : std::string("?");
    CAERL_CHECK(id == algo_, "checkpoint of algorithm '", id, "' does not fit this ", algo_, " agent");
  }
  load_module(ar, algo_, "actor", actor_block_->module());
  load_module(ar, algo_, "actor_target", actor_target_block_->module());
  load_module(ar, algo_, "critic", critic_block_->module());
  load_module(ar, algo_, "critic_target", critic_target_block_->module());
  torch::serialize::InputArchive aopt, copt;
  ar.read("actor_opt", aopt);
  ar.read("critic_opt", copt);
  actor_opt_->optimizer().load(aopt);
  critic_opt_->optimizer().load(copt);
  torch::Tensor rng, updates;
  ar.read("noise_rng", rng);
  gen_.set_state(rng);
  ar.read("updates", updates);
  updates_ = updates.item<std::int64_t>();
  // the loaded tensors replaced the blocks' views: back into the blocks
  for (auto* b : {actor_block_.get(), critic_block_.get(), actor_target_block_.get(), critic_target_block_.get()}) {
    b->adopt();
  }
  actor_opt_->adopt();
  critic_opt_->adopt();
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

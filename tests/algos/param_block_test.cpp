// A network's parameters in one buffer: Adam and Polyak over it are torch::optim::Adam and
// nets::polyak over the separate tensors, bit for bit, and the state survives save/load.
#include "algos/param_block.h"

#include <sstream>

#include <ATen/ops/randn.h>
#include <catch2/catch.hpp>
#include <torch/nn/modules/linear.h>
#include <torch/serialize/input-archive.h>
#include <torch/serialize/output-archive.h>

#include "nets/mlp.h"

using namespace caerl;

namespace {
bool same_params(torch::nn::Module& a, torch::nn::Module& b) {
  const auto pa = a.parameters(), pb = b.parameters();
  if (pa.size() != pb.size()) return false;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    if (!pa[i].equal(pb[i])) return false;
  }
  return true;
}

void copy_params(torch::nn::Module& to, const torch::nn::Module& from) { nets::polyak(to, from, 1.0); }

// a loss that gives every parameter a gradient (odd sizes: vector-loop tails everywhere)
torch::Tensor loss_of(nets::MlpImpl& m, const torch::Tensor& x) { return m.forward(x).pow(2).mean(); }
}  // namespace

TEST_CASE("BlockAdam and block polyak are torch's Adam and nets::polyak, bit for bit", "[unit][algos][td3]") {
  torch::manual_seed(7);
  const nets::MlpOptions o{11, {37, 19}, 3};
  nets::Mlp ref(o), net(o), ref_target(o), target(o);
  copy_params(*net, *ref);
  copy_params(*ref_target, *ref);
  copy_params(*target, *ref);
  torch::optim::Adam ref_opt(ref->parameters(), torch::optim::AdamOptions(3e-3));
  algos::ParamBlock block(*net, true), target_block(*target, false);
  algos::BlockAdam opt(block, 3e-3);
  REQUIRE(same_params(*net, *ref));
  for (int step = 0; step < 25; ++step) {
    const auto x = at::randn({17, 11});
    ref_opt.zero_grad();
    loss_of(*ref, x).backward();
    ref_opt.step();
    opt.zero_grad();
    loss_of(*net, x).backward();
    opt.step();
    nets::polyak(*ref_target, *ref, 0.005);
    algos::polyak(target_block, block, 0.005);
  }
  CHECK(same_params(*net, *ref));
  CHECK(same_params(*target, *ref_target));
  CHECK_FALSE(same_params(*target, *net));

  // the archive is torch's Adam's: written by torch's, it loads into the block's, and the next
  // steps agree; the parameters, reloaded, are the buffer's views again
  torch::serialize::OutputArchive net_ar, opt_ar;
  ref->save(net_ar);
  ref_opt.save(opt_ar);
  std::stringstream net_bytes, opt_bytes;
  net_ar.save_to(net_bytes);
  opt_ar.save_to(opt_bytes);
  nets::Mlp fresh(o);
  algos::ParamBlock fresh_block(*fresh, true);
  algos::BlockAdam fresh_opt(fresh_block, 3e-3);
  torch::serialize::InputArchive net_in, opt_in;
  net_in.load_from(net_bytes);
  opt_in.load_from(opt_bytes);
  fresh->load(net_in);
  fresh_opt.optimizer().load(opt_in);
  fresh_block.adopt();
  fresh_opt.adopt();
  for (const auto& p : fresh->parameters()) {
    const auto* base = fresh_block.data().data_ptr<float>();
    const auto* at = p.data_ptr<float>();
    CHECK((at >= base && at < base + fresh_block.data().numel()));
  }
  for (int step = 0; step < 5; ++step) {
    const auto x = at::randn({17, 11});
    ref_opt.zero_grad();
    loss_of(*ref, x).backward();
    ref_opt.step();
    fresh_opt.zero_grad();
    loss_of(*fresh, x).backward();
    fresh_opt.step();
  }
  CHECK(same_params(*fresh, *ref));
}

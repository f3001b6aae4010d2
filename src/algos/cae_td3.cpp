// cae_td3 (and the appendix variants, algo.cae.variant) on the one TD3 core: the CAE-TD3
// paper's eqs. (1)-(4) and Algorithm 1 (the random prefix is the trainer's
// buffer.episode_start: random_prefix, set by the algorithm's preset). make_cae_td3 also builds
// cae_td3_fo (algos/cae_td3_fo.cpp).
#include <memory>
#include <string>
#include <utility>

#include "algos/descriptor.h"
#include "algos/td3_core.h"
#include "config/schema.h"
#include "nets/cae.h"

namespace caerl::algos {

nets::CaeNetOptions cae_net_options(const config::RunConfig& cfg, const AlgoSpec& spec, int history) {
  const auto& c = cfg.algo.cae;
  nets::CaeNetOptions o;
  o.obs_dim = spec.obs_dim;
  o.act_dim = spec.act_dim;
  o.history = history;
  o.hidden = cfg.algo.hidden;
  o.encoder.channels = c.channels;
  o.encoder.kernel_time = c.kernel_time;
  o.encoder.kernel_feature = c.kernel_feature;
  o.encoder.heads = c.heads;
  o.encoder.attention_layers = c.attention_layers;
  o.encoder.grid_tokens = c.tokens == "grid";
  o.encoder.positional = c.positional == "learned";
  o.encoder.max_pooling = c.pooling == "max";
  o.encoder.out = c.feature_dim;
  o.action_history = c.action_history;
  o.variant = static_cast<int>(c.variant);
  return o;
}

std::unique_ptr<Algorithm> make_cae_td3(const config::RunConfig& cfg, const AlgoSpec& spec, int history) {
  const nets::CaeNetOptions o = cae_net_options(cfg, spec, history);
  return make_td3_agent(
      cfg.algo.name, history, spec, [o] { return std::make_shared<nets::CaeActor>(o); },
      [o] { return std::make_shared<nets::CaeTwinCritic>(o); }, td3_options(cfg), static_cast<std::uint64_t>(cfg.seed));
}

// the encoder's own rule, for cae_td3 and cae_td3_fo: the heads split the channels
void check_cae_encoder(const config::RunConfig& c, std::vector<config::ConfigProblem>& out) {
  const auto& cae = c.algo.cae;
  if (cae.heads > 0 && cae.channels % cae.heads != 0) {
    out.push_back(
        {"algo.cae.heads", "algo.cae.channels",
         "must divide algo.cae.channels (" + std::to_string(cae.channels) + "), got " + std::to_string(cae.heads)});
  }
}

// scripts/bench/cae_td3_update.py: the main design (variant 0) on windows of N + 1 steps
PythonReference cae_python_reference() {
  return {"cae_td3_update.py", "cae_td3", [](const PythonReferenceInput& in, std::string* why) -> std::string {
            const auto& cae = in.cfg->algo.cae;
            if (cae.variant != 0) {
              *why = "python: the reference is the main design (variant 0), not algo.cae.variant " +
                     std::to_string(cae.variant) + ": skipped";
              return "";
            }
            return "--obs-dim " + std::to_string(in.obs_dim) + " --act-dim " + std::to_string(in.act_dim) +
                   " --batch " + std::to_string(in.batch) + " --history " + std::to_string(in.history) +
                   (cae.action_history ? "" : " --no-action-history");
          }};
}

// what cae_td3 and cae_td3_fo share: the encoder's networks and factory, the default history,
// the preset (`cae_entry`: ", cae: {...}" inside its algo: map, or "") and the traits; each adds
// its own checks beside check_cae_encoder
Descriptor cae_family_descriptor(std::string id, std::string summary, const std::string& cae_entry) {
  constexpr int kHistory = 3;  // our default N (docs/algorithms/cae_td3.md: the paper's best on Ant-v4)
  Descriptor d;
  d.traits.id = std::move(id);
  d.traits.summary = std::move(summary);
  d.traits.default_history = kHistory;
  // the paper: N = 3, the first N steps of an episode random (Algorithm 1); TD3 hyperparameters
  // otherwise, plus rlkit's actor pre-activation penalty 1e-3: without it the actor's tanh
  // saturates for good (zero gradient) on most Pendulum-v1 seeds within ~1,500 actor updates at
  // TD3's rates (docs/algorithms/cae_td3.md, "A saturated actor")
  d.traits.preset = "algo: {history: " + std::to_string(kHistory) + ", policy_pre_activation_weight: 0.001" +
                    cae_entry + "}\nbuffer: {episode_start: random_prefix}\n";
  d.traits.cae_encoder = true;
  d.traits.independent_critics = true;
  d.traits.td3_core = true;
  d.make = make_cae_td3;
  d.python = cae_python_reference();
  return d;
}

Descriptor cae_td3_descriptor() {
  Descriptor d = cae_family_descriptor(
      "cae_td3", "TD3 with the convolution and attention history encoder (the CAE-TD3 paper, eqs. (1)-(4))", "");
  d.traits.cross_checks = [](const config::RunConfig& c, std::vector<config::ConfigProblem>& out) {
    check_cae_encoder(c, out);
    const auto& cae = c.algo.cae;
    if ((cae.variant == 1 || cae.variant == 2) && !cae.action_history) {
      out.push_back({"algo.cae.action_history", "algo.cae.variant",
                     "false applies to variant 0 (variant " + std::to_string(cae.variant) +
                         " fixes the critic's action inputs itself), got false"});
    }
  };
  return d;
}

}  // namespace caerl::algos

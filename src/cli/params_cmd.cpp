// `caerl params` and `caerl algos`: parameter counts under the CAE-TD3 paper's Table 3 rule.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "algos/algorithm.h"
#include "algos/ids.h"
#include "cli/commands.h"
#include "config/yaml_reader.h"
#include "envs/observation.h"
#include "envs/registry.h"

namespace caerl::cli {

namespace {

struct ParamsArgs {
  std::string env = "Hopper-v4";
  std::string obs = "position";
  std::string algo;
  std::vector<std::string> sets;
};

// the paper's Table 3 (Hopper-v4 position-only); 0 where it gives none
long paper_count(const std::string& algo) {
  if (algo == "cae_td3") return 200231;
  if (algo == "rmf") return 199104;
  if (algo == "lstm_td3") return 150658;
  return 0;
}

void run_params(const ParamsArgs& a) {
  const auto& spec = envs::env_spec(a.env);
  const auto model = envs::ObsModel::parse(a.obs, spec);
  std::printf("%s, observation '%s' (%d dims), action %d dims\n", a.env.c_str(), a.obs.c_str(),
              model.dim(), spec.act_dim);
  std::printf("%-12s %8s %14s %14s %12s\n", "algorithm", "history", "paper rule", "actor+critics",
              "paper (T3)");
  const std::vector<std::string> ids = a.algo.empty() ? algos::algo_ids() : std::vector{a.algo};
  for (const auto& id : ids) {
    std::vector<std::string> sets = {"algo.name=" + id, "env.id=" + a.env, "env.obs=" + a.obs};
    sets.insert(sets.end(), a.sets.begin(), a.sets.end());
    const auto cfg = config::parse_run_config_string("", "params", sets);
    const auto algo = algos::make_algorithm(cfg, {model.dim(), spec.act_dim});
    const auto p = algo->params();
    const long paper = paper_count(id);
    char paper_text[32] = "-";
    if (paper > 0 && a.env == "Hopper-v4" && a.obs == "position") {
      std::snprintf(paper_text, sizeof paper_text, "%ld (%+.1f%%)", paper,
                    100.0 * (static_cast<double>(p.paper_rule) - static_cast<double>(paper)) / static_cast<double>(paper));
    }
    std::printf("%-12s %8d %14lld %14lld %12s\n", id.c_str(), algo->history(),
                static_cast<long long>(p.paper_rule), static_cast<long long>(p.total), paper_text);
  }
  std::printf("paper rule: actor + one critic (their encoders, MLPs and normalisation layers), "
              "as in the CAE-TD3 paper's Table 3; actor+critics: actor and both critics (targets not counted)\n");
}

}  // namespace

void add_params_command(CLI::App& app) {
  auto a = std::make_shared<ParamsArgs>();
  auto* cmd = app.add_subcommand("params", "Parameter counts per algorithm (CAE-TD3 paper Table 3 rule and total)");
  cmd->add_option("--env", a->env, "Environment id")->capture_default_str();
  cmd->add_option("--obs", a->obs, "Observation model")->capture_default_str();
  cmd->add_option("--algo", a->algo, "One algorithm (default: all)");
  cmd->add_option("--set", a->sets, "Config override, e.g. --set algo.cae.channels=16");
  cmd->callback([a] { run_params(*a); });

  auto* list = app.add_subcommand("algos", "List the algorithm ids");
  list->callback([] {
    for (const auto& id : algos::algo_ids()) std::printf("%s\n", id.c_str());
  });
}

}  // namespace caerl::cli

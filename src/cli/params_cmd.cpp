// `caerl params` and `caerl algos`: parameter counts under the CAE-TD3 paper's Table 3 rule.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "algos/algorithm.h"
#include "cli/commands.h"
#include "cli/option_checks.h"
#include "config/algo_traits.h"
#include "config/yaml_reader.h"
#include "core/error.h"
#include "core/strings.h"
#include "envs/observation.h"
#include "envs/registry.h"
#include "report/paper.h"

namespace caerl::cli {

namespace {

struct ParamsArgs {
  std::string env = "Hopper-v4";
  std::string obs = "position";
  std::string algo;
  std::vector<std::string> sets;
  bool env_given = false, obs_given = false;  // on the command line, not the defaults
};

// the paper's Table 3 parameter count (Hopper-v4 position-only); 0 where it gives none
long paper_count(const std::string& algo) {
  long params = 0;
  double hours = 0.0;
  return report::paper_table3(algo, params, hours) ? params : 0;
}

// the user's --set arguments that write `key` ("algo.name"), itself or through its section
// ("algo={name: rmf}"); "--set" when none is recognisable
std::string sets_writing(const std::vector<std::string>& sets, const std::string& key) {
  std::vector<std::string> hits;
  for (const auto& s : sets) {
    const std::string k = trim(s.substr(0, s.find('=')));
    if (k == key || k == key.substr(0, key.find('.'))) hits.push_back("--set " + s);
  }
  return hits.empty() ? "--set" : join(hits, ", ");
}

// the config of one row: --algo (or each id), --env and --obs, then the user's --set on top. A
// --set may tune the algorithm but not change what the row is labelled with: a different
// algo.name, env.id or env.obs is an error naming both.
config::RunConfig row_config(const ParamsArgs& a, const std::string& id) {
  std::vector<std::string> sets = {"algo.name=" + id, "env.id=" + a.env, "env.obs=" + a.obs};
  sets.insert(sets.end(), a.sets.begin(), a.sets.end());
  const auto cfg = config::parse_run_config_string("", "params", sets);
  if (cfg.algo.name != id) {
    throw Error(sets_writing(a.sets, "algo.name"),
                a.algo.empty() ? "algo.name " + cfg.algo.name + ": choose the algorithm with --algo " + cfg.algo.name +
                                     " (without --algo, params lists every algorithm)"
                               : "algo.name " + cfg.algo.name + " conflicts with --algo " + id +
                                     "; choose the algorithm with --algo only");
  }
  const auto check = [&](const std::string& key, const std::string& got, const std::string& option,
                         const std::string& want, bool given) {
    if (got == want) return;
    throw Error(sets_writing(a.sets, key), key + " " + got + " conflicts with " + option + " " + want +
                                               (given ? "" : " (the default)") + "; choose it with " + option + " " +
                                               got + " instead");
  };
  check("env.id", cfg.env.id, "--env", a.env, a.env_given);
  check("env.obs", cfg.env.obs, "--obs", a.obs, a.obs_given);
  return cfg;
}

void run_params(const ParamsArgs& a) {
  const auto& spec = envs::env_spec(a.env);
  const auto model = envs::ObsModel::parse(a.obs, spec);
  // every row is built before anything is printed: an error comes alone
  std::vector<std::string> rows;
  const std::vector<std::string> ids = a.algo.empty() ? config::algo_ids() : std::vector{a.algo};
  for (const auto& id : ids) {
    const auto cfg = row_config(a, id);
    const auto algo = algos::make_algorithm(cfg, {model.dim(), spec.act_dim});
    const auto p = algo->params();
    const long paper = paper_count(id);
    char paper_text[32] = "-";
    if (paper > 0 && a.env == "Hopper-v4" && a.obs == "position") {
      std::snprintf(
          paper_text, sizeof paper_text, "%ld (%+.1f%%)", paper,
          100.0 * (static_cast<double>(p.paper_rule) - static_cast<double>(paper)) / static_cast<double>(paper));
    }
    char row[160];
    std::snprintf(row, sizeof row, "%-12s %8d %14lld %14lld %12s\n", id.c_str(), algo->history(),
                  static_cast<long long>(p.paper_rule), static_cast<long long>(p.total), paper_text);
    rows.push_back(row);
  }
  std::printf("%s, observation '%s' (%d dims), action %d dims\n", a.env.c_str(), a.obs.c_str(), model.dim(),
              spec.act_dim);
  std::printf("%-12s %8s %14s %14s %12s\n", "algorithm", "history", "paper rule", "actor+critics", "paper (T3)");
  for (const auto& row : rows) std::fputs(row.c_str(), stdout);
  std::printf(
      "paper rule: actor + one critic (their encoders, MLPs and normalisation layers), "
      "as in the CAE-TD3 paper's Table 3; actor+critics: actor and both critics (targets not counted)\n");
}

}  // namespace

void add_params_command(CLI::App& app) {
  auto a = std::make_shared<ParamsArgs>();
  auto* cmd = app.add_subcommand("params", "Parameter counts per algorithm (CAE-TD3 paper Table 3 rule and total)");
  auto* env = cmd->add_option("--env", a->env, "Environment id")->capture_default_str()->check(one_of(envs::env_ids()));
  auto* obs = cmd->add_option("--obs", a->obs, "Observation model")->capture_default_str()->check(observation_model());
  cmd->add_option("--algo", a->algo, "One algorithm (default: all)")->check(one_of(config::algo_ids()));
  cmd->add_option("--set", a->sets,
                  "Config override, e.g. --set algo.cae.channels=16 (the algorithm, env and observation: "
                  "--algo, --env, --obs)")
      ->allow_extra_args(false);
  cmd->callback([a, env, obs] {
    a->env_given = env->count() > 0;
    a->obs_given = obs->count() > 0;
    run_params(*a);
  });

  auto* list = app.add_subcommand("algos", "List the algorithm ids");
  auto traits = std::make_shared<bool>(false);
  list->add_flag("--traits", *traits, "One line per algorithm: default history, what it trains on, its critics");
  list->callback([traits] {
    if (!*traits) {
      for (const auto& id : config::algo_ids()) std::printf("%s\n", id.c_str());
      return;
    }
    std::printf("%-12s %7s %-12s %-11s %-7s %s\n", "algorithm", "history", "trains on", "critics", "update",
                "what it is");
    for (const auto& t : config::algorithm_list()) {
      std::printf("%-12s %7d %-12s %-11s %-7s %s\n", t.id.c_str(), t.default_history,
                  t.sequences ? "subsequences" : "windows", t.independent_critics ? "independent" : "shared",
                  t.td3_core ? "td3" : "own", t.summary.c_str());
    }
  });
}

}  // namespace caerl::cli

// `caerl print-config [CONFIG.yaml] [--set k=v]... [--no-docs]`: the resolved config as YAML.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "config/yaml_reader.h"

namespace caerl::cli {

namespace {

struct PrintConfigArgs {
  std::string config;
  std::vector<std::string> sets;
  bool no_docs = false;
};

void print_config(const PrintConfigArgs& a) {
  const config::RunConfig c = a.config.empty() ? config::parse_run_config_string("", "<defaults>", a.sets)
                                               : config::load_run_config(a.config, a.sets);
  const std::string text = config::to_yaml(c, !a.no_docs);
  std::fwrite(text.data(), 1, text.size(), stdout);
}

}  // namespace

void add_config_commands(CLI::App& app) {
  auto a = std::make_shared<PrintConfigArgs>();
  auto* cmd =
      app.add_subcommand("print-config",
                         "Print the resolved run config as YAML: CONFIG.yaml with its includes and --set overrides "
                         "(the defaults without CONFIG.yaml), every field with its doc and range");
  cmd->add_option("config", a->config, "Config file (YAML; include: and keys as in docs/config.md)");
  cmd->add_option("--set", a->sets,
                  "Override one key after the files, e.g. --set algo.tau=0.01 "
                  "or --set algo.hidden=[64,64] (repeatable)")
      ->allow_extra_args(false);
  cmd->add_flag("--no-docs", a->no_docs, "Leave out the # comments");
  cmd->callback([a] { print_config(*a); });
}

}  // namespace caerl::cli

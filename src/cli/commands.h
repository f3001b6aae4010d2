// The `caerl` subcommands; each registers itself on the app and returns the process exit code
// through the callback it installs.
#pragma once

namespace CLI {
class App;
}

namespace caerl::cli {

void add_envs_command(CLI::App& app);
void add_rollout_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_config_commands(CLI::App& app);
void add_train_commands(CLI::App& app);
void add_params_command(CLI::App& app);
void add_sweep_commands(CLI::App& app);
void add_report_command(CLI::App& app);

}  // namespace caerl::cli

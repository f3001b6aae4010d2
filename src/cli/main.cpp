// caerl: the command line. Subcommands live in cli/*.cpp; errors become one line on stderr.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "core/error.h"
#include "core/gemm.h"
#include "core/process_setup.h"
#include "core/strings.h"
#include "core/version.h"

int main(int argc, char** argv) {
  caerl::keep_freed_memory();

  CLI::App app{"caerl: reinforcement learning under partial observability (CAE-TD3 and baselines)"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Show help for every subcommand");
  app.set_version_flag("--version", std::string("caerl ") + caerl::build_commit(),
                       "Print the source commit this binary was built from and exit");
  app.footer(
      "Environment:\n"
      "  CAERL_GEMM=onednn|blas  the library behind every float matrix product (default onednn,\n"
      "                          oneDNN's dnnl_sgemm; blas: the BLAS libtorch links; docs/performance.md)\n"
      "  CAERL_ASSETS=DIR        the directory holding the MJCF models (default: the installed or source copy)");
  caerl::cli::add_envs_command(app);
  caerl::cli::add_rollout_command(app);
  caerl::cli::add_bench_command(app);
  caerl::cli::add_config_commands(app);
  caerl::cli::add_train_commands(app);
  caerl::cli::add_params_command(app);
  caerl::cli::add_sweep_commands(app);
  caerl::cli::add_report_command(app);

  constexpr const char* kOutOfMemory =
      "caerl: error: out of memory (%s): the run's sizes (algo.hidden and the encoders' sizes, "
      "algo.history, buffer.capacity, train.batch_size) need more than this machine has\n";
  try {
    caerl::gemm::check_environment();  // an unknown CAERL_GEMM is an error before anything runs
    // a misspelled subcommand: CLI11 would only say that one is required
    if (argc > 1 && argv[1][0] != '-') {
      std::vector<std::string> names;
      for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
        names.push_back(sub->get_name());
      }
      if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
        std::fprintf(stderr, "caerl: error: unknown command '%s'; %s\n", argv[1],
                     caerl::did_you_mean(argv[1], names).c_str());
        return 2;
      }
    }
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    // a subcommand's own exit status (caerl sweep: 1 when a run failed, 130 when interrupted),
    // its reasons already printed
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    // --help and --help-all (exit 0) as CLI11 prints them; a usage error as every other error,
    // with the command line's conventional exit status 2
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "caerl: error: %s (--help lists the options)\n", e.what());
    return 2;
  } catch (const caerl::Error& e) {
    std::fprintf(stderr, "caerl: error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc& e) {
    std::fprintf(stderr, kOutOfMemory, e.what());
    return 1;
  } catch (const std::exception& e) {
    // LibTorch's errors (c10::Error) carry a stack trace of its frames: keep the message
    std::string what = e.what();
    for (const char* marker : {"\nException raised from", "\nframe #"}) {
      const auto cut = what.find(marker);
      if (cut != std::string::npos) what.resize(cut);
    }
    if (what.find("can't allocate memory") != std::string::npos) {
      std::fprintf(stderr, kOutOfMemory, what.c_str());
      return 1;
    }
    std::fprintf(stderr, "caerl: internal error: %s\n", what.c_str());
    return 1;
  }
  return 0;
}

// `caerl report RUNS_DIR [--out DIR]`: tables (Markdown, LaTeX), CSV and learning-curve figures.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "algos/torch_runtime.h"
#include "cli/commands.h"
#include "cli/option_checks.h"
#include "report/report.h"

namespace caerl::cli {

namespace {

// the plotter: next to the source tree when run from a build, else the install prefix's copy
std::string default_plot_script() {
  const std::string in_source = std::string(CAERL_SOURCE_DIR) + "/scripts/report/plot_curves.py";
  if (std::filesystem::exists(in_source)) return in_source;
  return std::string(CAERL_INSTALL_DATADIR) + "/caerl/scripts/plot_curves.py";
}

}  // namespace

void add_report_command(CLI::App& app) {
  auto o = std::make_shared<report::ReportOptions>();
  o->plot_script = default_plot_script();
  auto* cmd = app.add_subcommand("report",
                                 "Paper-style results from run directories: results.md/.tex (mean +- std over seeds "
                                 "of the final-20% evaluation return, the paper's values beside), cost table, "
                                 "learning-curve PNGs");
  cmd->add_option("runs_dir", o->runs_dir, "Directory holding run directories (searched recursively)")->required();
  cmd->add_option("--out", o->out_dir, "Where the report goes (default: RUNS_DIR/report)")->check(non_empty_path());
  cmd->add_option("--final-fraction", o->final_fraction, "Share of the training steps at the end that scores a run")
      ->check(number_in(0.01, 1.0))
      ->capture_default_str();
  cmd->add_option("--score", o->score,
                  "What scores a run over the final window: eval (its deterministic evaluation returns) or train "
                  "(its training episodes' returns, episodes.csv)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, report::Score>{{"eval", report::Score::kEval}, {"train", report::Score::kTrain}}))
      ->default_str("eval");
  cmd->add_option("--smooth", o->smooth, "Moving average over this many evaluations in the plots")
      ->check(positive_integer())
      ->capture_default_str();
  cmd->add_flag(
      "--no-plots", [o](std::int64_t) { o->plots = false; }, "Write the tables and CSV only");
  cmd->add_flag("--strict", o->strict,
                "Exit with status 1 when a run cannot be read (the report of the readable runs is still written; "
                "default: such runs are listed, on stderr and in results.md, and the exit status is 0)");
  cmd->add_option("--python", o->python, "Python with matplotlib")->capture_default_str();
  cmd->add_option("--plot-script", o->plot_script,
                  "The plotter (default: scripts/report/plot_curves.py of the source tree, or the installed copy)");
  cmd->callback([o] {
    algos::set_torch_threads(1);
    const auto files = report::write_report(*o);
    for (const auto& f : files) std::printf("wrote %s\n", f.c_str());
    // the summary (results.txt) on the terminal
    for (const auto& f : files) {
      if (f.size() < 12 || f.compare(f.size() - 12, 12, "/results.txt") != 0) continue;
      std::ifstream in(f);
      std::printf("\n%s", std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()).c_str());
    }
  });
}

}  // namespace caerl::cli

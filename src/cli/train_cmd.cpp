// `caerl train` and `caerl eval`.
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "algos/torch_runtime.h"
#include "cli/commands.h"
#include "cli/option_checks.h"
#include "cli/video_options.h"
#include "config/yaml_reader.h"
#include "core/error.h"
#include "core/gemm.h"
#include "core/stop_signal.h"
#include "core/strings.h"
#include "sweep/runner.h"
#include "train/run_lock.h"
#include "train/trainer.h"

namespace caerl::cli {

namespace {

std::atomic<bool> g_stop{false};

void check_blas() {
  const std::string lib = algos::blas_library();
  if (gemm::backend() == gemm::Backend::kBlas && algos::blas_is_reference()) {
    spdlog::warn(
        "BLAS in use is '{}', the reference implementation: training will be ~40x slower. "
        "Install libopenblas0-openmp (./scripts/setup.sh does) and select it with "
        "update-alternatives --set libblas.so.3-x86_64-linux-gnu "
        "/usr/lib/x86_64-linux-gnu/openblas-openmp/libblas.so.3",
        lib);
  }
}

struct TrainArgs {
  std::string config;
  std::vector<std::string> sets;
  std::string out;
  std::string resume;
  bool quiet = false;
  std::string plan;  // --plan: sweep::plan_id the config must have
};

void run_train(const TrainArgs& a) {
  // Ctrl-C / SIGTERM / SIGHUP stop the run with a checkpoint (a second one kills); taken by a
  // thread of their own, first thing (before torch starts any thread, and so that a signal during
  // the set-up already means "stop"), so no handler interrupts the computation
  const StopSignal stop_signal(&g_stop);
  // usage errors (exit 2, as CLI11's own)
  if (a.config.empty() && a.resume.empty())
    throw CLI::ValidationError("train", "give CONFIG.yaml, or --resume RUN_DIR");
  config::RunConfig cfg;
  train::TrainOptions opts;
  train::RunDirLock run_lock;  // held from the checks below to the end of training
  if (!a.resume.empty()) {
    const std::string cfg_path = train::run_config_path(a.resume);
    if (!a.config.empty() && a.config != cfg_path) {
      throw CLI::ValidationError("train", "--resume uses the run's own config.yaml; do not pass CONFIG.yaml too");
    }
    cfg = config::load_saved_run_config(cfg_path, a.sets);
    opts.run_dir = a.resume;
    opts.resume = true;
  } else {
    cfg = config::load_run_config(a.config, a.sets);
    CAERL_CHECK(a.plan.empty() || sweep::plan_id(cfg) == a.plan, a.config,
                ": no longer holds the settings its sweep planned (another `caerl sweep` invocation rewrote it "
                "while this run was queued or its Slurm task pending, or a rebuilt caerl reads it otherwise); "
                "not started: the invocation that rewrote it runs it (or re-run the sweep command whose "
                "settings you want)");
    opts.run_dir = a.out.empty() ? train::default_run_dir(cfg) : a.out;
    train::OpenedRunDir opened = train::open_run_dir(opts.run_dir, cfg);
    run_lock = std::move(opened.lock);
    opts.lock_held = true;
    opts.resume = opened.resume;
  }
  opts.quiet = a.quiet;
  opts.stop = &g_stop;
  algos::set_torch_threads(static_cast<int>(cfg.train.threads));
  check_blas();
  const train::TrainResult r = train::train(cfg, opts);
  if (r.interrupted)
    throw Error("train: interrupted at step " + std::to_string(r.steps) +
                " (checkpoint written; resume with `caerl train --resume " + opts.run_dir + "`)");
}

struct EvalArgs {
  std::string run_dir;
  int episodes = 0;
  std::string checkpoint;
  std::string trajectory;
  std::string attention;  // --attention FILE.png
  std::string python = "/usr/bin/python3";
  VideoArgs video;  // --video FILE.mp4 and its options
};

std::string script_path(const std::string& name) {
  const std::string in_source = std::string(CAERL_SOURCE_DIR) + "/scripts/report/" + name;
  if (std::filesystem::exists(in_source)) return in_source;
  return std::string(CAERL_INSTALL_DATADIR) + "/caerl/scripts/" + name;
}

// FILE.png -> FILE<suffix> (FILE.csv, FILE.steps.csv)
std::string beside(const std::string& png, const std::string& suffix) {
  const std::filesystem::path p(png);
  return (p.parent_path() / (p.stem().string() + suffix)).string();
}

// `caerl eval --attention FILE.png`: one deterministic evaluation episode, the actor's attention
// at every step into FILE.csv (step, query token, its weights over the key tokens), the episode's
// observations into FILE.steps.csv, and the figure drawn from them
void write_attention(const EvalArgs& a) {
  namespace fs = std::filesystem;
  const std::string csv = beside(a.attention, ".csv"), steps = beside(a.attention, ".steps.csv");
  for (const auto& f : {a.attention, csv, steps}) {
    std::error_code ec;
    CAERL_CHECK(!fs::exists(f, ec) || fs::is_regular_file(f, ec), f, ": exists and is not a file");
  }
  train::AttentionRecord rec;
  const std::string tmp_steps = steps + ".tmp";
  train::EvalResult e;
  try {
    e = train::evaluate_run(a.run_dir, 1, a.checkpoint, tmp_steps, &rec);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp_steps, ec);
    throw;
  }
  const auto& l = rec.layout;
  const auto L = static_cast<std::size_t>(l.tokens);
  const std::size_t n_steps = rec.weights.size() / (L * L);
  // the policy acts from the step after the episode's random prefix (buffer.episode_start
  // random_prefix: the first N steps), so the recorded steps are the episode's last n_steps
  const std::size_t first_step =
      static_cast<std::size_t>(e.length_mean) > n_steps ? static_cast<std::size_t>(e.length_mean) - n_steps : 0;
  // key (and query) names: "t-3:obs_0" (grid tokens) or "t-3" (time tokens); variant 1 encodes
  // the observation and the action together
  const int obs_features = l.features;
  std::vector<std::string> names;
  for (int t = 0; t < l.steps; ++t) {
    const std::string offset = t + 1 == l.steps ? "t" : "t-" + std::to_string(l.steps - 1 - t);
    if (!l.grid) {
      names.push_back(offset);
      continue;
    }
    for (int d = 0; d < obs_features; ++d) names.push_back(offset + ":f" + std::to_string(d));
  }
  {
    std::ofstream out(csv + ".tmp");
    out << "step,query";
    for (const auto& n : names) out << "," << n;
    out << "\n";
    char buf[32];
    for (std::size_t s = 0; s < n_steps; ++s) {
      for (std::size_t q = 0; q < L; ++q) {
        out << first_step + s << "," << names[q];
        for (std::size_t k = 0; k < L; ++k) {
          std::snprintf(buf, sizeof buf, ",%.6g", static_cast<double>(rec.weights[(s * L + q) * L + k]));
          out << buf;
        }
        out << "\n";
      }
    }
    out.close();
    CAERL_CHECK(!out.fail(), csv, ": write failed (disk full?)");
  }
  fs::rename(csv + ".tmp", csv);
  fs::rename(tmp_steps, steps);
  std::printf("checkpoint step %lld: one episode, return %.2f (length %.0f); attention of %zu steps -> %s, %s\n",
              static_cast<long long>(e.checkpoint_step), e.return_mean, e.length_mean, n_steps, csv.c_str(),
              steps.c_str());
  const std::string cmd =
      shell_quote(a.python) + " " + shell_quote(script_path("plot_attention.py")) + " " + shell_quote(csv) + " " +
      shell_quote(steps) + " --out " + shell_quote(a.attention) + " --steps " + std::to_string(l.steps) +
      " --features " + std::to_string(l.grid ? obs_features : 1) + " --title " +
      shell_quote(rec.algo + ", checkpoint step " + std::to_string(e.checkpoint_step)) + " >/dev/null";
  const int rc = std::system(cmd.c_str());
  CAERL_CHECK(rc == 0, "the plotter failed (", rc, "); the data is in ", csv, " and ", steps, " (draw it with: ", cmd,
              "; ./scripts/setup.sh installs python3-matplotlib)");
  std::printf("wrote %s\n", a.attention.c_str());
}

// the caption of an evaluation frame: two columns, labels and values
void eval_caption(const train::EvalStep& s, std::string& labels, std::string& values) {
  char ret[32];
  std::snprintf(ret, sizeof ret, "%.1f", s.episode_return);
  labels = "env\nalgorithm\nseed\ncheckpoint\nepisode\nstep\nreturn";
  values = s.env->env().id() + "\n" + s.algo + "\n" + std::to_string(s.seed) + "\n" +
           std::to_string(s.checkpoint_step) + "\n" + std::to_string(s.episode + 1) + "\n" + std::to_string(s.t) +
           "\n" + ret;
}

void run_eval(const EvalArgs& a) {
  std::unique_ptr<VideoSession> video;
  if (!a.video.path.empty()) video = std::make_unique<VideoSession>(a.video);  // before any thread starts
  algos::set_torch_threads(1);
  if (!a.attention.empty()) {
    write_attention(a);
    return;
  }
  train::EvalObserver observer;
  std::string labels, values;
  if (video) {
    observer = [&](const train::EvalStep& s) {
      eval_caption(s, labels, values);
      video->frame(s.env->env(), labels, values);
    };
  }
  // a video shows one episode unless --episodes says more
  const int episodes = video && a.episodes == 0 ? 1 : a.episodes;
  const auto e = train::evaluate_run(a.run_dir, episodes, a.checkpoint, a.trajectory, nullptr, observer);
  std::printf("checkpoint step %lld: return %.2f +- %.2f over %d episodes (mean length %.1f)\n",
              static_cast<long long>(e.checkpoint_step), e.return_mean, e.return_std, e.episodes, e.length_mean);
  std::fflush(stdout);
  if (video) video->finish();
}

}  // namespace

void add_train_commands(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  auto* cmd = app.add_subcommand("train", "Train one run from a YAML config (or resume one)");
  cmd->add_option("config", a->config, "Experiment config (YAML)");
  cmd->add_option("--set", a->sets, "Override a config key: --set train.total_steps=20000 (repeatable)")
      ->allow_extra_args(false);  // one value per --set: a later CONFIG.yaml stays positional
  auto* out = cmd->add_option("--out", a->out, "Run directory (default: runs/<experiment>/<env>__<algo>__s<seed>)")
                  ->check(non_empty_path());
  cmd->add_option("--resume", a->resume, "Continue the run in RUN_DIR from its last checkpoint (in RUN_DIR)")
      ->excludes(out)
      ->check(non_empty_path());
  cmd->add_flag("--quiet", a->quiet, "Progress to log.txt only");
  cmd->add_option("--plan", a->plan, "For caerl sweep: start only if CONFIG still holds the settings with this plan id")
      ->excludes("--resume");
  cmd->callback([a] { run_train(*a); });

  auto e = std::make_shared<EvalArgs>();
  auto* ev = app.add_subcommand("eval", "Evaluate the policy of a run's checkpoint (deterministic)");
  ev->add_option("run_dir", e->run_dir, "Run directory")->required();
  ev->add_option("--episodes", e->episodes, "Episodes (default: the run's eval.episodes; with --video, 1)")
      ->check(positive_integer());
  ev->add_option("--checkpoint", e->checkpoint, "Checkpoint file (default: checkpoints/latest.ckpt)")
      ->check(non_empty_path());
  ev->add_option("--trajectory", e->trajectory,
                 "Write every step (episode,t,obs_*,action_*,reward) to this CSV file (a new file, or one "
                 "outside the run directory)")
      ->check(non_empty_path());
  ev->add_option("--attention", e->attention,
                 "CAE-TD3 family: plot the actor's attention over one deterministic episode to this PNG "
                 "(the data beside it: FILE.csv, FILE.steps.csv)")
      ->check(non_empty_path())
      ->excludes("--trajectory")
      ->excludes("--episodes");
  ev->add_option("--python", e->python, "Python with matplotlib, for --attention")->capture_default_str();
  add_video_options(ev, e->video,
                    "Render the evaluation episodes into this MP4 (H.264): one frame per reset and step, at the "
                    "env's real-time rate; one episode unless --episodes says more");
  ev->get_option("--video")->excludes("--attention");
  ev->callback([e] { run_eval(*e); });
}

}  // namespace caerl::cli

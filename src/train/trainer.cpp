#include "train/trainer.h"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <sys/resource.h>
#include <unistd.h>
#include <vector>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "algos/algorithm.h"
#include "algos/torch_runtime.h"
#include "buffer/history.h"
#include "buffer/replay_buffer.h"
#include "config/yaml_reader.h"
#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/error.h"
#include "core/gemm.h"
#include "core/rng.h"
#include "core/strings.h"
#include "core/version.h"
#include "envs/agent_env.h"
#include "envs/registry.h"
#include "train/checkpoint.h"
#include "train/evaluator.h"
#include "train/run_dir.h"
#include "train/run_lock.h"

namespace caerl::train {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// user + system CPU seconds of this process so far, all its threads
double process_cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  auto sec = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return sec(u.ru_utime) + sec(u.ru_stime);
}

void uniform_action(Rng& rng, std::vector<float>& a) {
  for (float& v : a) v = static_cast<float>(rng.uniform(-1.0, 1.0));
}

std::shared_ptr<spdlog::logger> make_logger(const std::string& run_dir, bool quiet) {
  std::vector<spdlog::sink_ptr> sinks;
  if (!quiet) sinks.push_back(std::make_shared<spdlog::sinks::stdout_sink_mt>());
  sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(run_dir + "/log.txt", false));
  auto log = std::make_shared<spdlog::logger>("train", sinks.begin(), sinks.end());
  log->set_pattern("[%Y-%m-%d %H:%M:%S] %v");
  log->flush_on(spdlog::level::info);
  return log;
}

class Run {
 public:
  Run(const config::RunConfig& cfg, const TrainOptions& opts)
      : cfg_(cfg),
        opts_(opts),
        dir_(opts.run_dir),
        seed_(static_cast<std::uint64_t>(cfg.seed)),
        env_(make_agent_env(cfg, seed_)),
        eval_env_(make_agent_env(cfg, seed_)),
        mode_(buffer::parse_episode_start(cfg.buffer.episode_start)),
        explore_rng_(derive_seed(seed_, "explore")),
        random_rng_(derive_seed(seed_, "random-actions")),
        sample_rng_(derive_seed(seed_, "sample")) {
    algos::AlgoSpec spec{env_->obs_dim(), env_->act_dim()};
    algo_ = algos::make_algorithm(cfg, spec);
    N_ = algo_->history();
    buffer_ = std::make_unique<buffer::ReplayBuffer>(spec.obs_dim, spec.act_dim, cfg.buffer.capacity);
    hist_ = std::make_unique<buffer::HistoryWindow>(N_, spec.obs_dim, spec.act_dim);
    action_.resize(static_cast<std::size_t>(spec.act_dim));
    prev_action_.resize(action_.size());
    obs_f_.resize(static_cast<std::size_t>(spec.obs_dim));
    start_steps_ = cfg.train.start_steps.value_or(0);
    hash_ = config::config_hash(cfg);
  }

  TrainResult run() {
    std::error_code ec;
    fs::create_directories(fs::path(dir_) / "checkpoints", ec);
    CAERL_CHECK(!ec, dir_, ": cannot create the run directory (", ec.message(), ")");
    // before anything is written: one process per run directory
    if (!opts_.lock_held) lock_ = RunDirLock(dir_);
    log_ = make_logger(dir_, opts_.quiet);
    const std::string ckpt_path = latest_checkpoint_path(dir_);
    // resuming needs the checkpoint: without it the run would start over and overwrite its results
    CAERL_CHECK(!opts_.resume || fs::exists(ckpt_path), dir_, ": nothing to resume (no ", ckpt_path,
                "); a run stopped before its first checkpoint starts again with `caerl train ", dir_,
                "/config.yaml --out ", dir_, "` (a finished run is never restarted that way)");
    const bool resuming = opts_.resume;
    if (resuming) {
      // a truncated or corrupt checkpoint is refused like another config's: the run directory
      // keeps its state (a finished run stays finished)
      const Checkpoint c = read_checkpoint(ckpt_path);
      const std::string diff = checkpoint_difference(c, cfg_);
      CAERL_CHECK(diff.empty(), "checkpoint ", ckpt_path, " was written by a different config (", diff,
                  "); refusing to resume. Start a new run directory or restore the original config.");
      CAERL_CHECK(c.step <= cfg_.train.total_steps, "checkpoint ", ckpt_path, " is at step ", c.step,
                  ", beyond train.total_steps (", cfg_.train.total_steps, "): raise train.total_steps to ",
                  "continue the run, or evaluate it with `caerl eval ", dir_, "`");
      restore(c);
      log_->info("resumed from {} at step {}", ckpt_path, t_);
    }
    // the resolved config, also on resume: a resume may extend train.total_steps or change
    // another setting the config hash leaves out, and config.yaml must say what the run is
    // trained for (reports read it); temp file + rename, so a kill never leaves half a config
    // (after the CSV files are checked against the checkpoint, so that a refused resume leaves
    // config.yaml as it was)
    metrics_ = std::make_unique<CsvFile>(dir_ + "/metrics.csv", metrics_header(), resuming, metrics_off_);
    episodes_ = std::make_unique<CsvFile>(dir_ + "/episodes.csv", episodes_header(), resuming, episodes_off_);
    write_file_atomically(dir_ + "/config.yaml", config::to_yaml(cfg_, true));
    const auto p = algo_->params();
    write_meta(dir_, {p.paper_rule, p.total});

    log_->info(
        "run {}: {} on {} (obs '{}', {} -> {} dims), seed {}, {} steps, history N = {}, "
        "{} parameters (actor + twin critic)",
        dir_, cfg_.algo.name, cfg_.env.id, cfg_.env.obs, env_->env().spec().obs_dim, env_->obs_dim(), cfg_.seed,
        cfg_.train.total_steps, N_, p.total);
    // what the timings (and the last bits of the results) depend on, for the record
    auto env_var = [](const char* name) {
      const char* v = std::getenv(name);
      return v != nullptr ? std::string(v) : std::string("(unset)");
    };
    log_->info("caerl {}; GEMM {}; BLAS {}, OPENBLAS_CORETYPE={}, OPENBLAS_L2_SIZE={}, {} torch thread(s)",
               build_commit(), gemm::describe(), algos::blas_library(), env_var("OPENBLAS_CORETYPE"),
               env_var("OPENBLAS_L2_SIZE"), algos::torch_threads());
    // legal, and handy for a quick look, but degenerate: say so where the user will look
    if (cfg_.eval.every > cfg_.train.total_steps) {
      log_->warn(
          "warning: eval.every ({}) > train.total_steps ({}): the run is evaluated at step 0 only, and "
          "`caerl report` cannot score it",
          cfg_.eval.every, cfg_.train.total_steps);
    }
    // the first update comes after step max(start_steps, batch_size) (step_once)
    if (std::max(start_steps_, cfg_.train.batch_size) > cfg_.train.total_steps) {
      log_->warn(
          "warning: no update within train.total_steps ({}): updates start after train.start_steps "
          "({}) and train.batch_size ({}) steps; every action is random",
          cfg_.train.total_steps, start_steps_, cfg_.train.batch_size);
    }

    if (!resuming) {
      try {
        begin_episode();
        evaluate_and_record();  // the untrained policy at step 0
      } catch (const std::exception& e) {
        mark_failed(e.what());
        throw;
      }
    }
    write_status("running");
    const auto t_start = Clock::now();
    const double cpu_start = process_cpu_seconds();
    const std::int64_t t_begin = t_;
    last_log_time_ = Clock::now();
    last_log_step_ = t_;

    TrainResult res;
    try {
      while (t_ < cfg_.train.total_steps) {
        if (opts_.stop && opts_.stop->load()) {
          save_checkpoint(ckpt_path);
          log_->info("stopped at step {}: checkpoint written, resume with `caerl train --resume {}`", t_, dir_);
          write_status("interrupted");
          res.interrupted = true;
          break;
        }
        step_once();
        if (t_ % cfg_.eval.every == 0) evaluate_and_record();
        if (t_ % cfg_.train.log_every == 0) progress();
        if (t_ % cfg_.train.checkpoint_every == 0 || t_ == cfg_.train.total_steps) save_checkpoint(ckpt_path);
      }
    } catch (const std::exception& e) {
      mark_failed(e.what());
      throw;
    }
    res.steps = t_;
    res.completed = t_ >= cfg_.train.total_steps;
    res.last_eval_return = last_eval_;
    if (res.completed && t_ == t_begin) {
      log_->info("already finished at step {} (nothing to do; timing.yaml keeps the training session's figures)", t_);
      write_status("finished");
    } else if (res.completed) {
      const double wall = since(t_start);
      log_->info("done: {} steps in {} ({:.0f} steps/s this session); last eval return {:.2f}", t_,
                 format_duration(wall), static_cast<double>(t_ - t_begin) / std::max(wall, 1e-9), last_eval_);
      log_->info(
          "time: env {:.1f}s, act {:.1f}s, sampling {:.1f}s, update {:.1f}s, eval {:.1f}s, "
          "checkpoints {:.1f}s",
          time_env_, time_act_, time_sample_, time_update_, time_eval_, time_ckpt_);
      write_timing(wall, process_cpu_seconds() - cpu_start, t_ - t_begin);
      write_status("finished");
    }
    return res;
  }

 private:
  void begin_episode() {
    const auto& o = env_->reset();
    to_float(o);
    buffer_->start_episode(obs_f_.data());
    hist_->reset(obs_f_.data());
    algo_->begin_episode(algos::ActContext::kTrain);
    std::fill(prev_action_.begin(), prev_action_.end(), 0.0f);
    prev_reward_ = 0.0f;
    ep_return_ = 0.0;
    ep_length_ = 0;
  }

  void to_float(const std::vector<double>& o) {
    for (std::size_t i = 0; i < o.size(); ++i) obs_f_[i] = static_cast<float>(o[i]);
  }

  void step_once() {
    // act: uniform random during warm-up and (random_prefix) for the first N steps of an episode
    auto t0 = Clock::now();
    const bool random = t_ < start_steps_ || (mode_ == buffer::EpisodeStart::kRandomPrefix && ep_length_ < N_);
    const algos::ActInput in{hist_->obs(), hist_->past_act(), hist_->mask(), prev_action_.data(), prev_reward_};
    if (random) {
      uniform_action(random_rng_, action_);
      algo_->observe(in, action_.data());
    } else {
      algo_->act(in, action_.data());
      for (float& v : action_) {
        v = static_cast<float>(std::clamp(v + cfg_.algo.exploration_noise * explore_rng_.normal(), -1.0, 1.0));
      }
    }
    time_act_ += since(t0);

    t0 = Clock::now();
    std::vector<double> ad(action_.begin(), action_.end());
    const envs::StepResult r = env_->step(ad);
    to_float(env_->observation());
    check_env_output(r);
    buffer_->add_step(action_.data(), static_cast<float>(r.reward), r.terminated, r.truncated, obs_f_.data());
    hist_->push(action_.data(), obs_f_.data());
    prev_action_ = action_;
    prev_reward_ = static_cast<float>(r.reward);
    time_env_ += since(t0);
    ++t_;
    ep_return_ += r.reward;
    ++ep_length_;

    if (t_ >= start_steps_ && t_ >= cfg_.train.batch_size) update();

    if (r.terminated || r.truncated) {
      ++episode_;
      write_episode_row(episodes_->get(), {t_, episode_, ep_return_, ep_length_, r.terminated});
      acc_ep_return_ += ep_return_;
      ++acc_episodes_;
      last_ep_return_ = ep_return_;
      begin_episode();
    }
  }

  // a diverged simulation (or an observation model whose noise overflows float). Gymnasium's envs
  // end the episode on a non-finite state (Ant-v4 and InvertedPendulum-v4 by their health rule,
  // Hopper-v4 and Walker2d-v4 through their ranges), so its last observation may hold NaN or inf
  // (InvertedPendulum-v4's reward stays 1; Ant-v4's, from the torso's position, is NaN then and
  // stops the run below): a terminal next state is never bootstrapped, but the critic still
  // evaluates it, so those entries are stored as 0 (logged). A non-finite reward,
  // or a non-finite observation the episode goes on from, cannot be learned from: the run stops
  // before storing it (checkpoints/latest.ckpt stays the last good state)
  void check_env_output(const envs::StepResult& r) {
    const long long t = static_cast<long long>(t_) + 1;
    CAERL_CHECK(std::isfinite(r.reward), env_->env().id(), ": step ", t,
                ": the environment returned a non-finite reward (", r.reward,
                "): the simulation diverged; stopped before storing it");
    int bad = 0;
    for (float& v : obs_f_) {
      if (!std::isfinite(v)) {
        ++bad;
        v = 0.0f;
      }
    }
    if (bad == 0) return;
    CAERL_CHECK(r.terminated, env_->env().id(), ": step ", t, ": the environment returned ", bad,
                " non-finite observation entries without ending the episode: the simulation diverged (or the "
                "observation model's noise overflowed float); stopped before storing them");
    log_->warn(
        "step {}: the terminal observation had {} non-finite entries (the simulation diverged; the env "
        "ended the episode); stored as 0, which a terminal transition never bootstraps from",
        t, bad);
  }

  void update() {
    auto t0 = Clock::now();
    const int B = static_cast<int>(cfg_.train.batch_size);
    const buffer::TrainingBatch batch =
        buffer_->sample_training(B, N_, algo_->sequence_length(), mode_, sample_rng_, samples_);
    time_sample_ += since(t0);
    t0 = Clock::now();
    const algos::UpdateStats s = algo_->update(batch);
    time_update_ += since(t0);
    if (!std::isfinite(s.critic_loss) || (s.actor_updated && !std::isfinite(s.actor_loss))) {
      const std::string path = dir_ + "/checkpoints/failed_step_" + std::to_string(t_) + ".ckpt";
      save_checkpoint(path);
      throw Error(dir_, "non-finite loss at step " + std::to_string(t_) + " (critic " + std::to_string(s.critic_loss) +
                            ", actor " + std::to_string(s.actor_loss) +
                            "); stopped. The state, no optimiser step taken on that loss, is in " + path +
                            (fs::exists(latest_checkpoint_path(dir_))
                                 ? "; checkpoints/latest.ckpt is the last good one"
                                 : "; there is no earlier checkpoint (checkpoints/latest.ckpt)"));
    }
    acc_critic_ += s.critic_loss;
    acc_q_ += s.q_mean;
    ++acc_updates_;
    if (s.actor_updated) {
      acc_actor_ += s.actor_loss;
      ++acc_actor_updates_;
    }
  }

  void evaluate_and_record() {
    const auto t0 = Clock::now();
    const EvalResult e = run_evaluation(*algo_, *eval_env_, static_cast<int>(cfg_.eval.episodes), seed_, mode_);
    time_eval_ += since(t0);
    last_eval_ = e.return_mean;
    last_eval_step_ = t_;
    const double nan = std::nan("");
    MetricsRow row;
    row.step = t_;
    row.eval_return_mean = e.return_mean;
    row.eval_return_std = e.return_std;
    row.eval_length_mean = e.length_mean;
    row.episodes = episode_;
    row.episode_return_mean = acc_episodes_ ? acc_ep_return_ / static_cast<double>(acc_episodes_) : nan;
    row.critic_loss = acc_updates_ ? acc_critic_ / static_cast<double>(acc_updates_) : nan;
    row.actor_loss = acc_actor_updates_ ? acc_actor_ / static_cast<double>(acc_actor_updates_) : nan;
    row.q_mean = acc_updates_ ? acc_q_ / static_cast<double>(acc_updates_) : nan;
    row.updates = algo_->updates();
    write_metrics_row(metrics_->get(), row);
    std::fflush(metrics_->get());
    acc_ep_return_ = acc_critic_ = acc_actor_ = acc_q_ = 0.0;
    acc_episodes_ = acc_updates_ = acc_actor_updates_ = 0;
    log_->info("eval at step {}: return {:.2f} +- {:.2f} over {} episodes (length {:.0f})", t_, e.return_mean,
               e.return_std, e.episodes, e.length_mean);
  }

  void progress() {
    const double dt = since(last_log_time_);
    const double sps = static_cast<double>(t_ - last_log_step_) / std::max(dt, 1e-9);
    last_log_time_ = Clock::now();
    last_log_step_ = t_;
    sps_ = sps;
    const double eta = static_cast<double>(cfg_.train.total_steps - t_) / std::max(sps, 1e-9);
    log_->info(
        "step {}/{} ({:.1f}%) | {:.0f} steps/s | ETA {} | last eval {:.2f} (step {}) | "
        "last episode return {:.2f}",
        t_, cfg_.train.total_steps, 100.0 * static_cast<double>(t_) / static_cast<double>(cfg_.train.total_steps), sps,
        format_duration(eta), last_eval_, last_eval_step_, last_ep_return_);
    write_status("running");
  }

  // whatever stopped the run in its step-0 evaluation or its loop (a non-finite loss or action,
  // a failed write, ...): it is failed, not merely stopped (a resume would meet the same error),
  // and the log says why; checkpoints/latest.ckpt stays the last good state. Refusals (another
  // config, a lowered budget, an unreadable checkpoint) are not failures and do not come here
  void mark_failed(const char* what) {
    log_->error("failed at step {}: {}", t_, what);
    try {
      write_status("failed");
    } catch (const std::exception& e) {
      log_->error("could not write status.yaml: {}", e.what());
    }
  }

  void write_status(const std::string& state) {
    train::write_status(dir_, {state, t_, cfg_.train.total_steps, sps_, last_eval_, last_eval_step_});
  }

  void write_timing(double wall, double cpu, std::int64_t steps) {
    try {
      train::write_timing(dir_,
                          {steps, wall, cpu, time_env_, time_act_, time_sample_, time_update_, time_eval_, time_ckpt_});
    } catch (const std::exception& e) {  // a record of the session, not a result: the run stands
      log_->warn("could not write timing.yaml: {}", e.what());
    }
  }

  // The trainer's own part of a checkpoint (section "trainer"): one list, in its byte order,
  // that save_checkpoint writes and restore reads (StateWriter, StateReader below)
  template <class V>
  void visit_state(V& v) {
    v(t_);
    v(episode_);
    v(ep_return_);
    v(ep_length_);
    v(last_eval_);
    v(last_eval_step_);
    v(last_ep_return_);
    v(acc_ep_return_);
    v(acc_critic_);
    v(acc_actor_);
    v(acc_q_);
    v(acc_episodes_);
    v(acc_updates_);
    v(acc_actor_updates_);
    v(explore_rng_);
    v(random_rng_);
    v(sample_rng_);
    v(metrics_off_);  // the CSV files' lengths at the checkpoint
    v(episodes_off_);
    v(*hist_);
    v(prev_action_);
    v(prev_reward_);
    v(*env_);
  }

  struct StateWriter {
    BinaryWriter w;
    template <class T>
    void operator()(const T& x) {
      w.put(x);
    }
    void operator()(const Rng& rng) { w.put(rng.state()); }
    void operator()(const buffer::HistoryWindow& h) { w.put_string(h.save()); }
    void operator()(const std::vector<float>& v) {
      w.put_string(std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float)));
    }
    void operator()(const envs::AgentEnv& e) { w.put_string(e.save_state()); }
  };

  struct StateReader {
    BinaryReader r;
    template <class T>
    void operator()(T& x) {
      x = r.get<T>();
    }
    void operator()(Rng& rng) { rng.set_state(r.get<Rng::State>()); }
    void operator()(buffer::HistoryWindow& h) {
      CAERL_CHECK(h.load(r.get_string()), "checkpoint: history window has another shape");
    }
    void operator()(std::vector<float>& v) {  // the previous action: its size is the env's
      const std::string bytes = r.get_string();
      CAERL_CHECK(bytes.size() == v.size() * sizeof(float), "checkpoint: action size differs");
      std::memcpy(v.data(), bytes.data(), bytes.size());
    }
    void operator()(envs::AgentEnv& e) { e.load_state(r.get_string()); }
  };

  void save_checkpoint(const std::string& path) {
    const auto t0 = Clock::now();
    Checkpoint c;
    c.config_hash = hash_;
    c.step = t_;
    metrics_off_ = metrics_->flush_offset();
    episodes_off_ = episodes_->flush_offset();
    StateWriter w;
    visit_state(w);
    c.sections["trainer"] = w.w.take();
    std::ostringstream buf, algo;
    buffer_->save(buf);
    algo_->save(algo);
    c.sections["buffer"] = buf.str();
    c.sections["algo"] = algo.str();
    c.sections["config"] = config::to_yaml(cfg_, false);  // to say what differs on a refusal
    write_checkpoint(path, c);
    time_ckpt_ += since(t0);
  }

  // sets metrics_off_ and episodes_off_: where the CSV files are cut back to
  void restore(const Checkpoint& c) {
    for (const char* s : {"trainer", "buffer", "algo"}) {
      CAERL_CHECK(c.sections.count(s), "checkpoint: section '", s, "' missing");
    }
    StateReader r{BinaryReader(c.sections.at("trainer"), "checkpoint trainer state")};
    visit_state(r);
    std::istringstream buf(c.sections.at("buffer")), algo(c.sections.at("algo"));
    buffer_->load(buf);
    algo_->load(algo);
  }

  config::RunConfig cfg_;
  TrainOptions opts_;
  std::string dir_;
  std::uint64_t seed_;
  std::unique_ptr<envs::AgentEnv> env_, eval_env_;
  buffer::EpisodeStart mode_;
  Rng explore_rng_, random_rng_, sample_rng_;
  std::unique_ptr<algos::Algorithm> algo_;
  std::unique_ptr<buffer::ReplayBuffer> buffer_;
  std::unique_ptr<buffer::HistoryWindow> hist_;
  buffer::TrainingSamples samples_;
  std::vector<float> action_, obs_f_, prev_action_;
  float prev_reward_ = 0.0f;
  int N_ = 0;
  std::int64_t start_steps_ = 0;
  std::uint64_t hash_ = 0;
  RunDirLock lock_;
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<CsvFile> metrics_, episodes_;

  std::int64_t t_ = 0, episode_ = 0;
  double ep_return_ = 0.0;
  int ep_length_ = 0;
  double last_eval_ = std::nan(""), last_ep_return_ = std::nan("");
  std::int64_t last_eval_step_ = 0;
  std::int64_t metrics_off_ = 0, episodes_off_ = 0;
  double acc_ep_return_ = 0, acc_critic_ = 0, acc_actor_ = 0, acc_q_ = 0;
  std::int64_t acc_episodes_ = 0, acc_updates_ = 0, acc_actor_updates_ = 0;
  double time_env_ = 0, time_act_ = 0, time_sample_ = 0, time_update_ = 0, time_eval_ = 0, time_ckpt_ = 0;
  double sps_ = 0;
  Clock::time_point last_log_time_;
  std::int64_t last_log_step_ = 0;
};

}  // namespace

TrainResult train(const config::RunConfig& cfg, const TrainOptions& opts) {
  Run run(cfg, opts);
  return run.run();
}

}  // namespace caerl::train

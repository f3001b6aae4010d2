// `caerl envs` and `caerl rollout`.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "cli/option_checks.h"
#include "cli/video_options.h"
#include "core/error.h"
#include "core/read_file.h"
#include "core/rng.h"
#include "core/strings.h"
#include "envs/agent_env.h"
#include "envs/observation.h"
#include "envs/registry.h"

namespace caerl::cli {

namespace {

std::string bounds_text(const envs::EnvSpec& s) {
  // all our envs have identical bounds on every actuator
  char buf[64];
  std::snprintf(buf, sizeof buf, "[%g, %g]", s.act_low[0], s.act_high[0]);
  return buf;
}

void print_envs() {
  std::printf("%-20s %5s %9s %9s %4s %10s %8s %6s\n", "id", "full", "position", "velocity", "act", "act bounds",
              "dt (s)", "limit");
  for (const auto& id : envs::env_ids()) {
    const envs::EnvSpec& s = envs::env_spec(id);
    std::printf("%-20s %5d %9d %9d %4d %10s %8g %6d\n", id.c_str(), s.obs_dim, s.position.size, s.velocity.size,
                s.act_dim, bounds_text(s).c_str(), s.dt, s.max_episode_steps);
  }
}

// rows of comma-separated actions in [-1, 1], row k driving step k; '#' lines are comments.
// Errors name file:line; a cell is echoed with its non-printable bytes escaped
std::vector<std::vector<double>> read_actions(const std::string& path, int act_dim) {
  std::istringstream in(read_file(path, "actions file", 1ull << 30));
  std::vector<std::vector<double>> rows;
  std::string line;
  int lineno = 0, blank = 0;  // blank: the first blank line since the last row (0: none)
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty()) {
      if (blank == 0) blank = lineno;
      continue;
    }
    if (t[0] == '#') continue;
    // a blank line between rows would make row k drive another step than k: refused (blank
    // lines at the end are fine)
    CAERL_CHECK(blank == 0, path, ":", blank, ": a blank line between actions (each line is one step's action; ",
                "'#' starts a comment line)");
    const auto fields = split(t, ',');
    const std::string where = path + ":" + std::to_string(lineno);
    CAERL_CHECK(static_cast<int>(fields.size()) == act_dim, where, ": expected ", act_dim,
                " comma-separated actions, got ", fields.size());
    std::vector<double> row;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const std::string f = trim(fields[i]);
      double v = 0.0;
      // the number grammar of every caerl input: decimal, no hex floats (nan and inf are read
      // to be named by the range check)
      CAERL_CHECK(parse_double(f, v), where, ": column ", i + 1, ": '", printable(f), "' is not a decimal number");
      CAERL_CHECK(std::isfinite(v) && v >= -1.0 && v <= 1.0, where, ": column ", i + 1, ": action ", f,
                  " is outside [-1, 1]");
      row.push_back(v);
    }
    rows.push_back(std::move(row));
  }
  CAERL_CHECK(!rows.empty(), path, ": no actions in file");
  return rows;
}

struct RolloutArgs {
  std::string env_id;
  std::string obs = "full";
  std::uint64_t seed = 0;
  bool no_reset_noise = false;
  std::string actions_file;
  std::string policy;
  long steps = -1;
  int episodes = 0;
  std::string out;
  std::string assets;
  VideoArgs video;
};

// the caption of a rollout frame: two columns, labels and values
void rollout_caption(const RolloutArgs& a, long t, double ret, std::string& labels, std::string& values) {
  char r[32];
  std::snprintf(r, sizeof r, "%.1f", ret);
  labels = "env\npolicy\nseed\nstep\nreturn";
  values = a.env_id + "\n" + (a.actions_file.empty() ? a.policy : "actions file") + "\n" + std::to_string(a.seed) +
           "\n" + std::to_string(t) + "\n" + r;
}

void run_rollout(const RolloutArgs& a) {
  std::unique_ptr<VideoSession> video;
  if (!a.video.path.empty()) video = std::make_unique<VideoSession>(a.video);
  envs::EnvOptions opts;
  opts.asset_dir = a.assets;
  auto env = envs::make_env(a.env_id, opts);
  env->set_reset_noise(!a.no_reset_noise);
  auto model = envs::ObsModel::parse(a.obs, env->spec());
  envs::AgentEnv agent(std::move(env), std::move(model), a.seed);
  const int na = agent.act_dim();

  std::vector<std::vector<double>> file_actions;
  if (!a.actions_file.empty()) file_actions = read_actions(a.actions_file, na);
  long steps = a.steps;
  if (steps < 0) {
    steps = file_actions.empty() ? static_cast<long>(agent.env().spec().max_episode_steps) * std::max(1, a.episodes)
                                 : static_cast<long>(file_actions.size());
  }
  CAERL_CHECK(file_actions.empty() || steps <= static_cast<long>(file_actions.size()), a.actions_file, ": --steps ",
              steps, " but the file has only ", file_actions.size(), " action rows");

  std::error_code same_ec;
  CAERL_CHECK(a.actions_file.empty() || !std::filesystem::equivalent(a.actions_file, a.out, same_ec), a.out,
              ": is the --actions file; give --out another file");
  // --out may be left out when --video is given: the steps then go nowhere
  std::FILE* out = std::fopen(a.out.empty() ? "/dev/null" : a.out.c_str(), "w");
  CAERL_CHECK(out, a.out, ": cannot open for writing");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> guard(out, std::fclose);
  std::fprintf(out, "t,reward,terminated,truncated");
  for (int i = 0; i < agent.obs_dim(); ++i) std::fprintf(out, ",obs_%d", i);
  std::fprintf(out, "\n");
  std::string labels, values;
  double ret = 0.0;
  long episode_t = 0;
  const auto record = [&] {
    if (!video) return;
    rollout_caption(a, episode_t, ret, labels, values);
    video->frame(agent.env(), labels, values);
  };

  Rng policy_rng(derive_seed(a.seed, "policy"));
  std::vector<double> action(static_cast<std::size_t>(na), 0.0);
  agent.reset();
  record();
  int ended = 0;
  for (long t = 0; t < steps; ++t) {
    if (!file_actions.empty()) {
      action = file_actions[static_cast<std::size_t>(t)];
    } else if (a.policy == "random") {
      for (double& v : action) v = policy_rng.uniform(-1.0, 1.0);
    }
    const envs::StepResult r = agent.step(action);
    ret += r.reward;
    ++episode_t;
    record();
    std::fprintf(out, "%ld,%.17g,%d,%d", t, r.reward, r.terminated ? 1 : 0, r.truncated ? 1 : 0);
    for (double v : agent.observation()) std::fprintf(out, ",%.17g", v);
    std::fprintf(out, "\n");
    if (r.terminated || r.truncated) {
      ++ended;
      if (ended >= std::max(1, a.episodes)) break;
      agent.reset();
      ret = 0.0;
      episode_t = 0;
      record();
    }
  }
  CAERL_CHECK(std::ferror(out) == 0, a.out, ": write failed");
  if (video) video->finish();
}

}  // namespace

void add_envs_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("envs", "List the environments: observation and action sizes");
  cmd->callback(print_envs);
}

void add_rollout_command(CLI::App& app) {
  auto a = std::make_shared<RolloutArgs>();
  auto* cmd = app.add_subcommand("rollout",
                                 "Step one environment and write t,reward,terminated,truncated,obs_* per step (CSV)");
  cmd->add_option("--env", a->env_id, "Environment id (see `caerl envs`)")->required();
  cmd->add_option("--obs", a->obs, "Observation model: full|position|velocity[+flicker:P][+noise:S][+missing:P]")
      ->capture_default_str()
      ->check(observation_model());
  cmd->add_option("--seed", a->seed, "Seed of reset noise, observation noise and random policy")
      ->capture_default_str()
      ->check(seed_integer());
  cmd->add_flag("--no-reset-noise", a->no_reset_noise, "Start from the exact initial state");
  auto* act = cmd->add_option("--actions", a->actions_file, "CSV file: row k holds the action at step k, in [-1, 1]");
  auto* pol = cmd->add_option("--policy", a->policy, "Built-in policy instead of --actions")
                  ->check(CLI::IsMember({"random", "zero"}));
  act->excludes(pol);
  pol->excludes(act);
  cmd->add_option("--steps", a->steps, "Steps to take (default: the rows of --actions, or the time limit)")
      ->check(positive_integer());
  cmd->add_option("--episodes", a->episodes,
                  "Keep stepping across episode ends until this many episodes ended (default: stop at the first)")
      ->check(positive_integer());
  cmd->add_option("--assets", a->assets, "Directory of the MJCF assets (default: $CAERL_ASSETS or built-in)");
  auto* out = cmd->add_option("--out", a->out, "Output CSV file (optional with --video)")->check(non_empty_path());
  add_video_options(cmd, a->video,
                    "Render the rollout into this MP4 (H.264): one frame per reset and step, at the env's "
                    "real-time rate");
  cmd->callback([a, act, pol, out] {
    if (act->count() == 0 && pol->count() == 0) {
      throw CLI::RequiredError("rollout: one of --actions FILE or --policy random|zero");
    }
    if (out->count() == 0 && a->video.path.empty()) throw CLI::RequiredError("rollout: --out FILE.csv or --video");
    run_rollout(*a);
  });
}

}  // namespace caerl::cli

// Sweep expansion (product, order, names, errors), run status from run directories, and the
// report's scoring.
#include "sweep/sweep.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <sys/stat.h>
#include <vector>

#include <catch2/catch.hpp>

#include "config/checks.h"
#include "config/yaml_reader.h"
#include "report/report.h"
#include "support/temp_dir.h"
#include "sweep/runner.h"
#include "train/run_lock.h"

using namespace caerl;
using caerl::test::TempDir;

namespace {

std::vector<std::string> names(const sweep::Sweep& s) {
  std::vector<std::string> out;
  for (const auto& r : s.runs) out.push_back(r.name);
  return out;
}

std::string errors_of_sweep(const std::string& path) {
  try {
    sweep::load_sweep(path);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  FAIL("no ConfigError thrown");
  return {};
}

}  // namespace

TEST_CASE("a sweep expands to the product of its axes, seeds innermost, in the order written", "[unit]") {
  TempDir dir("sweep_test");
  const auto p = dir.write("s.yaml", R"(experiment: demo
env: {id: Pendulum-v1, obs: position}
train: {total_steps: 5000}
sweep:
  seeds: 2
  axes:
    env.id: [Pendulum-v1, Hopper-v4]
    algo.name: [cae_td3, fw_td3]
)");
  const auto s = sweep::load_sweep(p);
  CHECK(s.experiment == "demo");
  CHECK(names(s) == std::vector<std::string>{"Pendulum-v1__cae_td3__s0", "Pendulum-v1__cae_td3__s1",
                                             "Pendulum-v1__fw_td3__s0", "Pendulum-v1__fw_td3__s1",
                                             "Hopper-v4__cae_td3__s0", "Hopper-v4__cae_td3__s1",
                                             "Hopper-v4__fw_td3__s0", "Hopper-v4__fw_td3__s1"});
  const auto& r = s.runs[5];
  CHECK(r.seed == 1);
  CHECK(r.config.seed == 1);
  CHECK(r.config.env.id == "Hopper-v4");
  CHECK(r.config.env.obs == "position");
  CHECK(r.config.algo.name == "cae_td3");
  CHECK(r.config.algo.history == 3);           // the cae_td3 preset still applies
  CHECK(r.config.train.start_steps == 25000);  // resolved per run: Hopper's default
  CHECK(s.runs[0].config.train.start_steps == 1000);
  CHECK(r.assignments == std::vector<std::string>{"env.id=Hopper-v4", "algo.name=cae_td3"});
  CHECK(r.group == "cae_td3");
  CHECK(sweep::default_root(s) == "runs/demo");

  sweep::ExpandOptions only;
  only.only = {"Hopper-v4__*__s1", "*fw_td3__s0"};
  CHECK(names(sweep::load_sweep(p, only)) == std::vector<std::string>{"Pendulum-v1__fw_td3__s0",
                                                                      "Hopper-v4__cae_td3__s1", "Hopper-v4__fw_td3__s0",
                                                                      "Hopper-v4__fw_td3__s1"});
  only.only = {"Ant-v4__*"};
  CHECK_THROWS_WITH(sweep::load_sweep(p, only), Catch::Contains("--only 'Ant-v4__*' matches none of the 8 runs"));
  // the example name survives the first pattern's matches being taken out
  only.only = {"Pendulum-v1__*", "Ant-v4__*"};
  CHECK_THROWS_WITH(sweep::load_sweep(p, only),
                    Catch::Contains("matches none of the 8 runs (names look like Pendulum-v1__cae_td3__s0)"));
}

TEST_CASE("axes that env and algorithm do not tell apart get labels; bundles set several keys", "[unit]") {
  TempDir dir("sweep_test");
  const auto p = dir.write("s.yaml", R"(experiment: fig5
algo: {name: cae_td3}
env: {obs: position}
sweep:
  seeds: [3]
  axes:
    task:
      - {env.id: Ant-v4}
      - {env.id: Pendulum-v1, train.total_steps: 100000}
    algo.history: [1, 5]
    variant:
      - {label: v1, algo.cae.variant: 1}
      - {algo.cae.variant: 2}
)");
  const auto s = sweep::load_sweep(p);
  REQUIRE(s.runs.size() == 8);
  CHECK(s.runs[0].name == "Ant-v4__cae_td3__history-1__v1__s3");
  CHECK(s.runs[1].name == "Ant-v4__cae_td3__history-1__variant-2__s3");
  CHECK(s.runs[7].name == "Pendulum-v1__cae_td3__history-5__variant-2__s3");
  CHECK(s.runs[7].group == "cae_td3__history-5__variant-2");
  CHECK(s.runs[0].config.train.total_steps == 1000000);
  CHECK(s.runs[7].config.train.total_steps == 100000);
  CHECK(s.runs[7].config.algo.history == 5);
  CHECK(s.runs[7].config.algo.cae.variant == 2);
}

TEST_CASE("--set applies to every run after the axes; --budget scales the step counts", "[unit]") {
  TempDir dir("sweep_test");
  const auto p = dir.write("s.yaml", R"(env: {id: Hopper-v4}
train: {total_steps: 1000000, checkpoint_every: 50000}
eval: {every: 5000}
sweep:
  seeds: [0]
  axes:
    algo.name: [td3]
)");
  sweep::ExpandOptions o;
  o.sets = {"algo.tau=0.01"};
  o.budget = 0.01;
  const auto s = sweep::load_sweep(p, o);
  const auto& c = s.runs.at(0).config;
  CHECK(c.algo.tau == 0.01);
  CHECK(c.train.total_steps == 10000);
  CHECK(c.train.start_steps == 250);
  CHECK(c.train.checkpoint_every == 500);
  CHECK(c.eval.every == 50);
  CHECK(c.train.log_every == 10);
}

TEST_CASE("sweep errors name the file, line and key, all at once", "[unit]") {
  TempDir dir("sweep_test");
  const auto p = dir.write("bad.yaml", R"(env: {id: Hopper-v4, obs: positon}
sweep:
  seeds: [0, 0]
  axes:
    algo.name: [td3, fw_td4]
    algo.histroy: [1]
    seed: [1, 2]
  slurm: {cpu: 2}
  extra: 1
)");
  const std::string e = errors_of_sweep(p);
  const std::string f = dir.path() + "/bad.yaml";
  CHECK_THAT(e, Catch::Contains(f + ":1:27: env.obs: unknown base 'positon'; did you mean 'position'?"));
  CHECK_THAT(e, Catch::Contains(f + ":3:14: sweep.seeds[1]: seed 0 is listed twice"));
  CHECK_THAT(e, Catch::Contains(f + ":5:22: algo.name: unknown value 'fw_td4'; did you mean 'fw_td3'?"));
  CHECK_THAT(e, Catch::Contains(f + ":6:5: algo.histroy: unknown key 'histroy'; did you mean 'history'?"));
  CHECK_THAT(e, Catch::Contains(f + ":7:5: sweep.axes.seed: seeds are not an axis"));
  CHECK_THAT(e, Catch::Contains(f + ":8:11: sweep.slurm.cpu: unknown key 'cpu'; did you mean 'cpus'?"));
  CHECK_THAT(e, Catch::Contains(f + ":9:3: sweep.extra: unknown key 'extra'"));

  // a product too large to expand is refused at once
  const auto big = dir.write("big.yaml", "sweep:\n  seeds: 5000\n  axes:\n    algo.name: [td3, fw_td3, cae_td3]\n");
  CHECK(errors_of_sweep(big) == dir.path() +
                                    "/big.yaml:2:3: sweep: expands to 5000 seeds x 3 (algo.name) = 15000 runs, "
                                    "more than 10000: split it into several sweep files");

  // what goes into #SBATCH lines: one word each (a space would end it, a line break add a line)
  const auto g = dir.write("sbatch.yaml",
                           "sweep:\n  seeds: [0]\n  slurm:\n    mem: \"\"\n    time: \"1 day\"\n"
                           "    partition: \"a b\"\n    extra: [--qos=x, \"--a\\n#SBATCH --b\", qos]\n");
  const std::string eg = errors_of_sweep(g);
  const std::string fg = dir.path() + "/sbatch.yaml";
  CHECK_THAT(eg,
             Catch::Contains(fg + ":4:10: sweep.slurm.mem: expected a non-empty value without spaces or line breaks, "
                                  "got an empty string"));
  CHECK_THAT(eg, Catch::Contains(fg + ":5:11: sweep.slurm.time: expected a non-empty value without spaces or line "
                                      "breaks, got '1 day'"));
  CHECK_THAT(eg, Catch::Contains(fg + ":6:16: sweep.slurm.partition: expected a value without spaces or line breaks, "
                                      "got 'a b'"));
  CHECK_THAT(eg, Catch::Contains(fg + ":7:22: sweep.slurm.extra[1]: expected an sbatch option ('--qos=long') without "
                                      "line breaks, got '--a\n#SBATCH --b'"));
  // ... and none of the options the script sets itself (sbatch would take the later line)
  const auto own = dir.write("own.yaml",
                             "sweep:\n  seeds: [0]\n  slurm:\n    extra: [--qos=x, --job-name=mine, -Jmine, "
                             "--job=mine, --mem-per-cpu=2G, -o, --time 1:00]\n");
  const std::string eo = errors_of_sweep(own);
  const std::string fo = dir.path() + "/own.yaml";
  CHECK_THAT(eo, Catch::Contains(fo + ":4:22: sweep.slurm.extra[1]: '--job-name=mine' sets --job-name, which the job "
                                      "script sets itself: the jobs are named caerl-<experiment>, by which a re-run "
                                      "finds its queued tasks"));
  const auto line = config::sbatch_line();  // (a list reports its first bad element)
  CHECK_THAT(line("-Jmine"), Catch::StartsWith("'-Jmine' sets --job-name"));
  CHECK_THAT(line("--job=mine"), Catch::StartsWith("'--job=mine' sets --job-name"));  // sbatch takes a unique prefix
  CHECK(line("--mem-per-cpu=2G").empty());                                            // not --mem
  CHECK(line("--qos=x").empty());
  CHECK_THAT(line("-o"), Catch::StartsWith("'-o' sets --output"));
  CHECK(line("--time 1:00") == "'--time 1:00' sets --time, which the job script sets itself: use sweep.slurm.time");

  const auto q = dir.write("dup.yaml", R"(sweep:
  seeds: [0]
  axes:
    task:
      - {env.id: Ant-v4, label: a}
      - {env.id: Ant-v4, algo.tau: 0.01, label: a}
)");
  CHECK_THAT(errors_of_sweep(q), Catch::Contains("two runs get the name 'Ant-v4__td3__a__s0'"));
  // a key set twice (two axes, an axis and --set) and two runs with one config are refused
  const std::string history_axis = R"(env: {id: Pendulum-v1}
algo: {name: cae_td3}
sweep:
  seeds: [0]
  axes:
    algo.history: [1, 3]
)";
  const auto twice = dir.write("twice.yaml", history_axis + R"(    task:
      - {algo.history: 5, label: x}
    algo.tau: [0.01, 0.010]
)");
  const std::string t = errors_of_sweep(twice);
  const std::string tf = dir.path() + "/twice.yaml";
  CHECK_THAT(t, Catch::Contains(tf + ":8:10: sweep.axes.task: 'algo.history' is also set by the axis 'algo.history'"));
  CHECK_THAT(t, Catch::Contains("the runs 'Pendulum-v1__cae_td3__history-1__x__tau-0.01__s0' and "
                                "'Pendulum-v1__cae_td3__history-1__x__tau-0.010__s0' resolve to the same config"));
  const auto axis = dir.write("axis.yaml", history_axis);
  sweep::ExpandOptions o;
  o.sets = {"algo.history=5"};
  CHECK_THROWS_WITH(sweep::load_sweep(axis, o),
                    Catch::Contains("--set algo.history=5: algo.history: overrides the axis 'algo.history'"));
  // over an axis of many values and seeds: the cause first, then one line for all the runs it
  // made alike (not a line per run)
  const auto wide = dir.write("wide.yaml", R"(env: {id: Pendulum-v1}
algo: {name: cae_td3}
sweep:
  seeds: [0, 1, 2]
  axes:
    algo.history: [1, 3, 5, 7]
)");
  std::string w;
  try {
    sweep::load_sweep(wide, o);
  } catch (const std::exception& ex) {
    w = ex.what();
  }
  CHECK_THAT(w, Catch::StartsWith("--set algo.history=5: algo.history: overrides the axis 'algo.history'"));
  CHECK_THAT(w, Catch::Contains("resolve to the same config (") && Catch::Contains("; so do 8 more pairs of runs"));
  CHECK(std::count(w.begin(), w.end(), '\n') == 1);  // two lines
  o.sets = {"seed=1"};
  CHECK_THROWS_WITH(sweep::load_sweep(axis, o), Catch::Contains("--set seed=1: seed: a sweep's seeds are sweep.seeds"));
  o.sets = {"algo.tau=0.01"};
  CHECK(sweep::load_sweep(axis, o).runs.size() == 2);
  const auto section = dir.write("section.yaml", R"(sweep:
  seeds: [0]
  axes:
    algo: [{tau: 0.01}, {tau: 0.02}]
)");
  CHECK_THAT(errors_of_sweep(section),
             Catch::Contains(dir.path() + "/section.yaml:4:13: sweep.axes.algo[0].tau: a list of maps is a bundle "
                                          "axis, whose keys are full key paths: did you mean 'algo.tau'"));
  const auto r = dir.write("none.yaml", "env: {id: Ant-v4}\n");
  CHECK_THAT(errors_of_sweep(r), Catch::Contains("a sweep file needs a `sweep:` map"));
}

TEST_CASE("resolved configs written by a sweep read back to the same config", "[unit]") {
  TempDir dir("sweep_test");
  const auto p = dir.write("s.yaml", R"(experiment: rt
sweep:
  seeds: [0, 1]
  axes:
    algo.name: [lstm_td3, rmf]
)");
  const auto s = sweep::load_sweep(p);
  sweep::write_configs(s, dir.path() + "/root");
  for (const auto& r : s.runs) {
    CHECK(config::load_run_config(sweep::config_path(dir.path() + "/root", r)) == r.config);
  }
  CHECK(std::filesystem::exists(dir.path() + "/root/sweep.yaml"));
}

TEST_CASE("run status: pending, running (lock held), done, partial, stopped", "[unit]") {
  TempDir dir("sweep_test");
  const std::string run = dir.path() + "/run";
  std::filesystem::create_directories(run);
  CHECK(sweep::read_status(run, 100).state == "pending");
  auto status =
      [&](const std::string& state, int step) {
        std::ofstream(run + "/status.yaml")
            << "state: " << state << "\nstep: " << step
            << "\ntotal_steps: 100\nsteps_per_s: 50\nlast_eval_return: -3.5\nlast_eval_step: 80\n";
      };
  status("finished", 100);
  auto s = sweep::read_status(run, 100);
  CHECK(s.state == "done");
  CHECK(s.step == 100);
  CHECK(s.last_eval_return == -3.5);
  CHECK(s.last_eval_step == 80);
  CHECK(sweep::read_status(run, 200).state == "partial");  // the budget grew: it resumes
  status("running", 40);
  CHECK(sweep::read_status(run, 100).state == "stopped");  // nobody holds the lock: killed
  {
    train::RunDirLock lock(run);
    CHECK(sweep::read_status(run, 100).state == "running");
    CHECK_THROWS_WITH(train::RunDirLock(run), Catch::Contains("in use by another caerl process (pid"));
  }
  CHECK(sweep::read_status(run, 100).state == "stopped");
  status("interrupted", 40);
  CHECK(sweep::read_status(run, 100).state == "interrupted");
  // a value the trainer never writes makes the run unreadable, saying where
  status("finishd", 100);
  s = sweep::read_status(run, 100);
  CHECK(s.state == "unreadable");
  CHECK(s.problem == run + "/status.yaml:1: state: expected running, finished, interrupted or failed, got 'finishd'");
  std::ofstream(run + "/status.yaml") << "state: finished\nstep: lots\n";
  s = sweep::read_status(run, 100);
  CHECK(s.state == "unreadable");
  CHECK(s.problem == run + "/status.yaml:2: step: expected a step count, got 'lots'");
  CHECK_FALSE(s.finished());
  // a status.yaml that is there but is not the trainer's: unreadable, never pending
  const std::vector<std::pair<std::string, std::string>> broken = {
      {"", "/status.yaml: empty file (expected state: running, finished, interrupted or failed)"},
      {std::string("\x7f\x45\x4c\x46\x01\x02", 6), "/status.yaml:1: expected 'key: value', got '\\x7fELF\\x01\\x02'"},
      {"finished\n", "/status.yaml:1: expected 'key: value', got 'finished'"},
      {std::string(64, '\0'), "/status.yaml: holds NUL bytes: not a status file"},
      {"step: 100\n", "/status.yaml:1: state: missing (expected state: running, finished, interrupted or failed)"},
  };
  for (const auto& [text, message] : broken) {
    CAPTURE(text.size());
    std::ofstream(run + "/status.yaml", std::ios::binary | std::ios::trunc) << text;
    s = sweep::read_status(run, 100);
    CHECK(s.state == "unreadable");
    CHECK(s.problem == run + message);
  }
  // ... and a status.yaml that is no regular file is refused without being opened for reading
  std::filesystem::remove(run + "/status.yaml");
  REQUIRE(::mkfifo((run + "/status.yaml").c_str(), 0644) == 0);
  s = sweep::read_status(run, 100);
  CHECK(s.state == "unreadable");
  CHECK_THAT(s.problem, Catch::Contains("not a regular file"));
}

TEST_CASE("report: final-20% scores per seed, mean +- std over finished seeds, partial runs shown apart", "[unit]") {
  TempDir dir("sweep_test");
  const std::string root = dir.path() + "/runs";
  // three seeds of fw_td3 on Pendulum-v1 position-only (two finished, one stopped at 600/1000)
  auto make_run = [&](int seed, int steps_done, const std::string& state, double base) {
    const std::string d = root + "/Pendulum-v1__fw_td3__s" + std::to_string(seed);
    std::filesystem::create_directories(d);
    const auto cfg = config::parse_run_config_string(
        "", "t", {"algo.name=fw_td3", "env.obs=position", "train.total_steps=1000", "seed=" + std::to_string(seed)});
    std::ofstream(d + "/config.yaml") << config::to_yaml(cfg);
    std::ofstream m(d + "/metrics.csv");
    m << "step,eval/return_mean,eval/return_std\n";
    for (int t = 0; t <= steps_done; t += 100) m << t << "," << base + t << ",1\n";
    std::ofstream(d + "/status.yaml") << "state: " << state << "\nstep: " << steps_done << "\n";
    // 1000 steps in 4 s of wall clock and 2 CPU seconds (the seed waited for a core half the
    // time): 1.11 h and 0.56 CPU-h per 1M steps; a timing.yaml from before cpu_s existed for seed 1
    std::ofstream(d + "/timing.yaml") << "steps: 1000\nwall_s: 4\nsteps_per_s: 250\n"
                                      << (seed == 0 ? "cpu_s: 2\n" : "");
  };
  make_run(0, 1000, "finished", -1000.0);  // final 20%: steps 800, 900, 1000 -> -100
  make_run(1, 1000, "finished", -1200.0);  // -> -300
  make_run(2, 600, "interrupted", 0.0);
  // a finished seed whose final evaluations are identical (a policy that stopped changing)
  {
    const std::string d = root + "/Pendulum-v1__td3__s0";
    std::filesystem::create_directories(d);
    std::ofstream(d + "/config.yaml") << config::to_yaml(config::parse_run_config_string(
        "", "t", {"algo.name=td3", "env.obs=position", "train.total_steps=1000", "seed=0"}));
    std::ofstream m(d + "/metrics.csv");
    m << "step,eval/return_mean,eval/return_std\n";
    for (int t = 0; t <= 1000; t += 100) m << t << "," << (t < 700 ? -900.0 + t : -1414.411714) << ",1\n";
    std::ofstream(d + "/status.yaml") << "state: finished\nstep: 1000\n";
  }
  // a run the sweep configured but never started
  std::filesystem::create_directories(root + "/configs");
  std::ofstream(root + "/configs/Pendulum-v1__fw_td3__s3.yaml") << config::to_yaml(config::parse_run_config_string(
      "", "t", {"algo.name=fw_td3", "env.obs=position", "train.total_steps=1000", "seed=3"}));
  const auto runs = report::collect_runs(root, 0.2);
  REQUIRE(runs.size() == 5);
  CHECK(runs[3].state == "done");
  CHECK(runs[3].constant_final);
  CHECK(runs[3].final_score == Approx(-1414.411714));
  CHECK_FALSE(runs[0].constant_final);
  CHECK(runs[4].state == "not started");
  CHECK(runs[0].final_evals == 3);
  CHECK(runs[0].final_score == Approx(-100.0));
  CHECK(runs[1].final_score == Approx(-300.0));
  CHECK(runs[2].state == "interrupted");
  CHECK(runs[2].steps_done == 600);
  CHECK(runs[0].group == "fw_td3");

  report::ReportOptions o;
  o.runs_dir = root;
  o.out_dir = dir.path() + "/report";
  o.plots = false;
  report::write_report(o);
  std::ifstream f(o.out_dir + "/results.md");
  const std::string md((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  CHECK_THAT(md, Catch::Contains("| fw_td3 | **-200.00 ± 100.00** (n=2)<br>paper: -160.70 ± 10.44"
                                 "<br>not finished: s2 interrupted at 600/1k, s3 not started at 0/1k |"));
  CHECK_THAT(md, Catch::Contains("| Pendulum-v1 | position | fw_td3 |"));
  std::ifstream ft(o.out_dir + "/results.tex");
  const std::string tex((std::istreambuf_iterator<char>(ft)), std::istreambuf_iterator<char>());
  CHECK_THAT(tex, Catch::Contains("($-160.70 \\pm 10.44$)$^\\dagger$ \\\\"));
  CHECK_THAT(tex, Catch::Contains("$^\\dagger$: some runs of the cell had not finished and are not included "
                                  "(fw\\_td3, Pendulum-v1: s2 interrupted at 600/1k, s3 not started at 0/1k)"));
  CHECK_THAT(md, Catch::Contains("| td3 | -1414.41 ± 0.00 (n=1) |"));  // not the best: not bold
  CHECK_THAT(md, Catch::Contains("| 250.0 | 1.11 | 0.56 |"));          // steps/s, hours and CPU-hours per 1M steps
  CHECK_THAT(md, Catch::Contains("| Pendulum-v1__td3__s0 | done | 1000/1000 | -1414.41 (3) ‡ |"));
  CHECK_THAT(md, Catch::Contains("‡ Every evaluation in the final window returned exactly the same value"));
  std::ifstream c(o.out_dir + "/curves_position.csv");
  std::string header, first;
  std::getline(c, header);
  std::getline(c, first);
  CHECK(header == "panel,line,seed,step,return,complete");
  CHECK(first == "Pendulum-v1,fw_td3,0,0,-1000.0000,1");
}

TEST_CASE("every shipped experiment file expands and checks", "[unit]") {
  int sweeps = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(CAERL_EXPERIMENTS_DIR)) {
    if (e.path().extension() != ".yaml") continue;
    std::ifstream f(e.path());
    const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    INFO(e.path().string());
    if (text.find("\nsweep:") != std::string::npos) {
      const auto s = sweep::load_sweep(e.path().string());
      CHECK(!s.runs.empty());
      ++sweeps;
    } else {
      CHECK_NOTHROW(config::load_run_config(e.path().string()));
    }
  }
  CHECK(sweeps >= 6);  // quickstart + the five paper artefacts
  const auto t2 = sweep::load_sweep(std::string(CAERL_EXPERIMENTS_DIR) + "/paper/table2_partial.yaml");
  CHECK(t2.runs.size() == 4 * 5 * 5);
  for (const auto& r : t2.runs) {
    CHECK(r.config.env.obs == "position");
    const bool pendulum = r.config.env.id == "Pendulum-v1" || r.config.env.id == "InvertedPendulum-v4";
    CHECK(r.config.train.total_steps == (pendulum ? 100000 : 1000000));
  }
}

TEST_CASE("a config conflict names the first differing setting by its key", "[unit]") {
  TempDir dir("sweep_test");
  const auto run = config::parse_run_config_string("algo: {name: td3, tau: 0.005}\n", "run.yaml");
  dir.write("r/config.yaml", config::to_yaml(run));
  auto other = run;
  CHECK(sweep::config_conflict(dir.path() + "/r", other, "sweep").empty());
  other.train.total_steps *= 2;  // a larger budget extends the run: not a conflict
  CHECK(sweep::config_conflict(dir.path() + "/r", other, "sweep").empty());
  other.algo.tau = 0.01;
  CHECK_THAT(sweep::config_conflict(dir.path() + "/r", other, "sweep"),
             Catch::EndsWith("trained with a different config than the sweep's (algo.tau: run 0.005, sweep 0.01)"));
  other = run;
  other.algo.cae.heads = 8;  // two levels down
  CHECK_THAT(sweep::config_conflict(dir.path() + "/r", other, "sweep"),
             Catch::Contains("(algo.cae.heads: run 4, sweep 8)"));
}

TEST_CASE("the Slurm arrays ask for the cores a run keeps busy: threads x critic_threads", "[unit]") {
  TempDir dir("sweep_test");
  const auto p = dir.write("s.yaml", R"(env: {id: Pendulum-v1, obs: position}
train: {total_steps: 1000}
sweep:
  seeds: [0]
  axes:
    task:
      - {algo.name: fw_td3, train.critic_threads: 2}
      - {algo.name: lstm_td3}
)");
  // script file name -> its --array and --cpus-per-task lines
  int roots = 0;
  const auto scripts = [&](const std::vector<std::string>& sets, bool same_root = false) {
    sweep::ExpandOptions e;
    e.sets = sets;
    const auto s = sweep::load_sweep(p, e);
    sweep::SlurmRunOptions o;
    o.root = (std::filesystem::path(dir.path()) / ("root" + std::to_string(same_root ? roots - 1 : roots++))).string();
    o.caerl = "/bin/true";
    o.submit = false;
    REQUIRE(sweep::run_slurm(s, o) == 0);
    std::map<std::string, std::string> out;
    for (const auto& f : std::filesystem::directory_iterator(std::filesystem::path(o.root) / "slurm")) {
      std::ifstream in(f.path());
      std::string line, lines;
      while (std::getline(in, line)) {
        if (line.rfind("#SBATCH --array=", 0) == 0 || line.rfind("#SBATCH --cpus-per-task=", 0) == 0)
          lines += line + ";";
      }
      out[f.path().filename().string()] = lines;
    }
    return out;
  };
  // runs 0 (fw_td3, two threads) and 1 (lstm_td3, one): one array each
  using M = std::map<std::string, std::string>;
  CHECK(scripts({}) == M{{"sweep_cpus1.sbatch", "#SBATCH --array=1;#SBATCH --cpus-per-task=1;"},
                         {"sweep_cpus2.sbatch", "#SBATCH --array=0;#SBATCH --cpus-per-task=2;"}});
  CHECK(scripts({"train.threads=2"}) == M{{"sweep_cpus2.sbatch", "#SBATCH --array=1;#SBATCH --cpus-per-task=2;"},
                                          {"sweep_cpus4.sbatch", "#SBATCH --array=0;#SBATCH --cpus-per-task=4;"}});
  // the same cores for every run: one array, sweep.sbatch
  CHECK(scripts({"train.critic_threads=1"}) == M{{"sweep.sbatch", "#SBATCH --array=0-1;#SBATCH --cpus-per-task=1;"}});
  // the scripts of an earlier submission into the same root go (nothing stale to resubmit)
  CHECK(scripts({}, true) == M{{"sweep_cpus1.sbatch", "#SBATCH --array=1;#SBATCH --cpus-per-task=1;"},
                               {"sweep_cpus2.sbatch", "#SBATCH --array=0;#SBATCH --cpus-per-task=2;"}});
}

TEST_CASE("the local runner starts the first queued run the free cores hold", "[unit]") {
  // runs 0..3 need 2, 1, 1, 2 cores
  const std::vector<std::int64_t> cores_of = {2, 1, 1, 2};
  sweep::LocalOptions o;
  o.jobs = 0;
  o.cores = 2;
  // nothing running: the first run starts, even one that needs more cores than the machine has
  CHECK(sweep::next_to_start({0, 1, 2, 3}, cores_of, 0, 0, o) == 0);
  CHECK(sweep::next_to_start({3}, {1, 1, 1, 8}, 0, 0, o) == 0);
  // one core busy: the two-core run waits, the one-core run behind it starts
  CHECK(sweep::next_to_start({0, 1, 2, 3}, cores_of, 1, 1, o) == 1);
  CHECK(sweep::next_to_start({0, 3}, cores_of, 1, 1, o) == 2);  // none fits
  // both cores busy: none
  CHECK(sweep::next_to_start({1, 2}, cores_of, 1, 2, o) == 2);
  CHECK(sweep::next_to_start({}, cores_of, 0, 0, o) == 0);
  // --jobs N: N runs at a time, whatever their cores
  o.jobs = 2;
  o.cores = 0;
  CHECK(sweep::next_to_start({0, 3}, cores_of, 1, 2, o) == 0);
  CHECK(sweep::next_to_start({3}, cores_of, 2, 4, o) == 1);
}

// The report's reading of metrics.csv: every cell parsed whole and finite, steps increasing and
// within train.total_steps, errors naming the file, line and column; empty files shown as
// incomplete runs; the final fraction checked.
#include "report/report.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "config/yaml_reader.h"
#include "core/error.h"
#include "report/paper.h"
#include "support/temp_dir.h"

using namespace caerl;
using caerl::test::TempDir;

namespace {

constexpr const char* kHeader = "step,eval/return_mean,eval/return_std\n";

// a td3 run on Pendulum-v1 (300 steps) under <root>/<name>, with this metrics.csv and
// status.yaml state (and further --set overrides); returns the run directory
std::string make_run(const std::string& root, const std::string& name, const std::string& metrics,
                     const std::string& state = "finished", int step = 300, int seed = 0,
                     const std::vector<std::string>& sets = {}) {
  const std::string d = root + "/" + name;
  std::filesystem::create_directories(d);
  std::vector<std::string> all = {"algo.name=td3", "env.id=Pendulum-v1", "env.obs=position", "train.total_steps=300",
                                  "seed=" + std::to_string(seed)};
  all.insert(all.end(), sets.begin(), sets.end());
  const auto cfg = config::parse_run_config_string("", "t", all);
  std::ofstream(d + "/config.yaml") << config::to_yaml(cfg);
  std::ofstream(d + "/metrics.csv") << metrics;
  std::ofstream(d + "/status.yaml") << "state: " << state << "\nstep: " << step << "\n";
  return d;
}

std::string good_rows() { return std::string(kHeader) + "0,-1200,1\n100,-1100,1\n200,-1000,1\n300,-900,1\n"; }

// the message of collect_runs's error, or else the causes of its unreadable runs, one per line
// ("" when it does not throw and every run is readable)
std::string collect_error(const std::string& root) {
  std::vector<report::RunRecord> runs;
  try {
    runs = report::collect_runs(root, 0.2);
  } catch (const Error& e) {
    return e.what();
  }
  std::string out;
  for (const auto& r : runs) {
    if (r.state == "unreadable") out += (out.empty() ? "" : "\n") + r.problem;
  }
  return out;
}

// the report of `root` into <dir>/report, without plots
report::ReportOptions options_for(const TempDir& dir, const std::string& root) {
  report::ReportOptions o;
  o.runs_dir = root;
  o.out_dir = dir.path() + "/report";
  o.plots = false;
  return o;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace

TEST_CASE("report: a well-formed metrics.csv scores", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  make_run(root, "r1", good_rows());
  const auto runs = report::collect_runs(root, 0.2);
  REQUIRE(runs.size() == 1);
  CHECK(runs[0].state == "done");
  CHECK(runs[0].problem.empty());
  CHECK(runs[0].eval_steps.size() == 4);
  CHECK(runs[0].final_evals == 1);  // step >= 240
  CHECK(runs[0].final_score == Approx(-900.0));
}

TEST_CASE("report: a bad cell names the file, line and column", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  struct Case {
    const char* row;  // replaces the step-300 row (line 5)
    const char* message;
  };
  const Case cases[] = {
      {"300,nan,1", "column eval/return_mean: 'nan' is not a finite number"},
      {"300,inf,1", "column eval/return_mean: 'inf' is not a finite number"},
      {"300,-1e999,1", "column eval/return_mean: '-1e999' is not a finite number"},
      {"300,abc,1", "column eval/return_mean: 'abc' is not a number"},
      {"300,5e3junk,1", "column eval/return_mean: '5e3junk' is not a number"},
      {"300junk,5e3junk,1", "column step: '300junk' is not an integer"},
      {"3e2,-900,1", "column step: '3e2' is not an integer"},
      {"300,,1", "column eval/return_mean: empty"},
      {"300,-900,nan", "column eval/return_std: 'nan' is not a finite number"},
      {"300,-900,", "column eval/return_std: empty"},
      {"400,-1000", "expected 3 comma-separated cells as in the header, got 2: 400,-1000"},
      {"300,-900,1,7", "expected 3 comma-separated cells as in the header, got 4"},
  };
  for (const auto& c : cases) {
    INFO(c.row);
    std::filesystem::remove_all(root);
    const std::string run =
        make_run(root, "r1", std::string(kHeader) + "0,-1200,1\n100,-1100,1\n200,-1000,1\n" + c.row + "\n");
    const std::string e = collect_error(root);
    CHECK_THAT(e, Catch::StartsWith(run + "/metrics.csv:5: " + c.message));
  }
}

TEST_CASE("report: duplicated, out-of-order and beyond-total_steps rows are errors", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  SECTION("a duplicated step") {
    const std::string run = make_run(root, "r1", good_rows() + "300,99999,1\n");
    CHECK(collect_error(root) == run +
                                     "/metrics.csv:6: step 300 repeats the step of line 5 (300): a duplicated or "
                                     "out-of-order row");
  }
  SECTION("a step going back") {
    const std::string run = make_run(root, "r1", std::string(kHeader) + "0,-1,1\n200,-1,1\n100,-1,1\n");
    CHECK(collect_error(root) == run +
                                     "/metrics.csv:4: step 100 comes before the step of line 3 (200): a "
                                     "duplicated or out-of-order row");
  }
  SECTION("a step beyond train.total_steps") {
    const std::string run = make_run(root, "r1", good_rows() + "400,-800,1\n");
    CHECK(collect_error(root) ==
          run + "/metrics.csv:6: step 400 is beyond the run's train.total_steps (300 in " + run + "/config.yaml)");
  }
  SECTION("a negative step") {
    const std::string run = make_run(root, "r1", std::string(kHeader) + "-5,-1,1\n");
    CHECK(collect_error(root) == run + "/metrics.csv:2: column step: expected a step >= 0, got -5");
  }
}

TEST_CASE("report: a run with bad rows is unreadable (its first bad row and a count); the others are scored",
          "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  const std::string a = make_run(root, "a", std::string(kHeader) + "0,x,1\n100,-1,1\n100,-1,1\n");
  make_run(root, "b", good_rows(), "finished", 300, 1);
  const std::string c = make_run(root, "c", std::string(kHeader) + "0,nan,1\n", "finished", 300, 2);
  CHECK(collect_error(root) ==
        a + "/metrics.csv:2: column eval/return_mean: 'x' is not a number (and 1 more bad rows)\n" + c +
            "/metrics.csv:2: column eval/return_mean: 'nan' is not a finite number");
  const auto runs = report::collect_runs(root, 0.2);
  REQUIRE(runs.size() == 3);
  CHECK(runs[1].state == "done");
  CHECK(runs[1].final_score == Approx(-900.0));
  CHECK(runs[0].final_evals == 0);
  // many bad rows in one file: the first, then a count
  std::filesystem::remove_all(root);
  std::string rows = kHeader;
  for (int i = 0; i < 8; ++i) rows += std::to_string(i) + ",bad,1\n";
  const std::string d = make_run(root, "d", rows);
  CHECK(collect_error(root) ==
        d + "/metrics.csv:2: column eval/return_mean: 'bad' is not a number (and 7 more bad rows)");
}

TEST_CASE("report --score train: the training episodes that ended in the final window score a run", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  // total_steps 300, final 20%: the window starts at step 240
  const std::string a = make_run(root, "Pendulum-v1__td3__s0", good_rows());
  std::ofstream(a + "/episodes.csv") << "step,episode,return,length,terminated\n"
                                     << "100,1,-1500,100,0\n200,2,-1300,100,0\n250,3,-800,50,1\n300,4,-700,50,0\n";
  const std::string b = make_run(root, "Pendulum-v1__td3__s1", good_rows(), "finished", 300, 1);
  auto eval = report::collect_runs(root, 0.2);
  REQUIRE(eval.size() == 2);
  CHECK(eval[0].final_score == Approx(-900.0));  // the evaluation at step 300
  auto train = report::collect_runs(root, 0.2, nullptr, report::Score::kTrain);
  REQUIRE(train.size() == 2);
  CHECK(train[0].final_score == Approx(-750.0));  // episodes ending at 250 and 300
  CHECK(train[0].final_evals == 2);
  CHECK(train[0].complete());
  // a run that kept no episodes.csv cannot be scored so, and says why
  CHECK(train[1].state == "unscored");
  CHECK_THAT(train[1].problem, Catch::Contains("no episodes.csv"));
  // a bad row names its file and line
  std::ofstream(a + "/episodes.csv") << "step,episode,return,length,terminated\n250,3,nan,50,1\n";
  train = report::collect_runs(root, 0.2, nullptr, report::Score::kTrain);
  CHECK(train[0].state == "unreadable");
  CHECK_THAT(train[0].problem, Catch::Contains(a + "/episodes.csv:2: expected 5 cells"));
  // the files say which score they hold
  std::filesystem::remove_all(b);
  std::ofstream(a + "/episodes.csv") << "step,episode,return,length,terminated\n300,4,-700,50,0\n";
  auto o = options_for(dir, root);
  o.score = report::Score::kTrain;
  report::write_report(o);
  CHECK_THAT(read_file(dir.path() + "/report/results.md"), Catch::Contains("the returns of its training episodes"));
  CHECK_THAT(read_file(dir.path() + "/report/results.tex"),
             Catch::Contains("training-episode return over the final 20%"));
}

TEST_CASE("report: the generated files name the runs' folder relative to where the report ran", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  make_run(root, "Pendulum-v1__td3__s0", good_rows());
  // given as an absolute path, as a cluster script would: no machine folder in the files
  auto o = options_for(dir, std::filesystem::absolute(root).string());
  report::write_report(o);
  std::ifstream md_file(dir.path() + "/report/results.md"), tex_file(dir.path() + "/report/results.tex");
  const std::string md((std::istreambuf_iterator<char>(md_file)), std::istreambuf_iterator<char>());
  const std::string tex((std::istreambuf_iterator<char>(tex_file)), std::istreambuf_iterator<char>());
  CHECK_THAT(md, Catch::Contains("Generated by `caerl report " + root + "` from 1 run directories"));
  CHECK_THAT(tex, Catch::StartsWith("% generated by caerl report " + root + "\n"));
  CHECK_THAT(md, !Catch::Contains(std::filesystem::current_path().string()));
}

TEST_CASE("report: every readable run is reported; unreadable ones are listed with their cause; --strict fails",
          "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  make_run(root, "Pendulum-v1__td3__s0", good_rows());
  // a finished run whose last line was cut short, and a run whose config.yaml is garbage
  const std::string cut = make_run(root, "Pendulum-v1__td3__s1", good_rows() + "300,-9", "finished", 300, 1);
  const std::string junk = root + "/junk";
  std::filesystem::create_directories(junk);
  std::ofstream(junk + "/config.yaml") << std::string("\x01\x02 not: [a config\n");
  std::ofstream(junk + "/metrics.csv") << good_rows();
  auto o = options_for(dir, root);
  const auto written = report::write_report(o);
  CHECK_FALSE(written.empty());
  std::ifstream md_file(dir.path() + "/report/results.md");
  const std::string md((std::istreambuf_iterator<char>(md_file)), std::istreambuf_iterator<char>());
  CHECK_THAT(md, Catch::Contains("## Runs that could not be read"));
  CHECK_THAT(md, Catch::Contains("- " + cut + ": " + cut + "/metrics.csv:6: expected 3 comma-separated cells"));
  CHECK_THAT(md, Catch::Contains("- " + junk + ": "));
  // the cell lost a seed: scored over the readable one, marked as not finished
  CHECK_THAT(md, Catch::Contains("not finished: s1 unreadable"));
  o.strict = true;
  CHECK_THROWS_WITH(report::write_report(o), Catch::Contains("2 run(s) could not be read"));
}

TEST_CASE(
    "report: a finished run with an empty or header-only metrics.csv is shown as incomplete, "
    "naming the file",
    "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  const std::string empty = make_run(root, "Pendulum-v1__td3__s0", "");
  const std::string header_only = make_run(root, "Pendulum-v1__td3__s1", kHeader, "finished", 300, 1);
  // a run that is not finished may have no rows yet: nothing to say
  make_run(root, "Pendulum-v1__td3__s2", kHeader, "interrupted", 0, 2);
  const auto runs = report::collect_runs(root, 0.2);
  REQUIRE(runs.size() == 3);
  CHECK(runs[0].state == "incomplete");
  CHECK(runs[0].problem == empty + "/metrics.csv: empty file (no header, no evaluations)");
  CHECK(runs[1].state == "incomplete");
  CHECK(runs[1].problem == header_only + "/metrics.csv: no evaluations (a header only)");
  CHECK(runs[2].state == "interrupted");
  CHECK(runs[2].problem.empty());

  const auto o = options_for(dir, root);
  report::write_report(o);
  const std::string md = read_file(o.out_dir + "/results.md");
  CHECK_THAT(md,
             Catch::Contains("not finished: s0 incomplete at 300/300 (" + empty +
                             "/metrics.csv: empty file (no header, no evaluations)), s1 incomplete at 300/300 (" +
                             header_only + "/metrics.csv: no evaluations (a header only)), s2 interrupted at 0/300"));
  CHECK_THAT(md, Catch::Contains("| Pendulum-v1__td3__s0 | incomplete | 300/300 | - |"));
  CHECK_THAT(read_file(o.out_dir + "/results.txt"), Catch::Contains("s0 incomplete at 300/300 (" + empty));
}

TEST_CASE("report: a finished run without an evaluation in its final window says so", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  make_run(root, "r1", std::string(kHeader) + "0,-1200,1\n");
  const auto runs = report::collect_runs(root, 0.2);
  REQUIRE(runs.size() == 1);
  CHECK(runs[0].state == "unscored");
  CHECK(runs[0].problem == "no evaluation at step >= 240, the final 20%");
}

TEST_CASE("report: the row a live or killed trainer is writing is skipped, not an error", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  // status says running and no process holds the lock: stopped (killed), possibly mid-row
  make_run(root, "r1", std::string(kHeader) + "0,-1200,1\n100,-11", "running", 150);
  auto runs = report::collect_runs(root, 0.2);
  REQUIRE(runs.size() == 1);
  CHECK(runs[0].state == "stopped");
  CHECK(runs[0].eval_steps == std::vector<std::int64_t>{0});
  // a finished run has no row being written: the same line is an error
  std::filesystem::remove_all(root);
  const std::string run = make_run(root, "r1", std::string(kHeader) + "0,-1200,1\n100,-11");
  CHECK(collect_error(root) ==
        run + "/metrics.csv:3: expected 3 comma-separated cells as in the header, got 2: 100,-11");
  // a last line without its newline is fine when it is whole
  std::filesystem::remove_all(root);
  make_run(root, "r1", std::string(kHeader) + "0,-1200,1\n300,-900,1");
  runs = report::collect_runs(root, 0.2);
  REQUIRE(runs.size() == 1);
  CHECK(runs[0].final_score == Approx(-900.0));
}

TEST_CASE("report: an evaluation exactly at the window's first step counts, whatever the rounding", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  // evaluations every 100 of 1000 steps: the final 70% starts at step 300, (1 - 0.7) * 1000 =
  // 300.00000000000006 in doubles; the final 20% at step 800
  std::string rows = kHeader;
  for (int t = 0; t <= 1000; t += 100) rows += std::to_string(t) + "," + std::to_string(-t) + ",1\n";
  make_run(root, "r1", rows, "finished", 1000, 0, {"train.total_steps=1000"});
  auto runs = report::collect_runs(root, 0.7);
  REQUIRE(runs.size() == 1);
  CHECK(runs[0].final_evals == 8);  // 300, 400, ..., 1000
  CHECK(runs[0].final_score == Approx(-650.0));
  runs = report::collect_runs(root, 0.2);
  CHECK(runs[0].final_evals == 3);  // 800, 900, 1000: the boundary counts, the step before does not
}

TEST_CASE("report: the final fraction must be a number in (0, 1]", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  make_run(root, "r1", good_rows());
  for (double f : {std::nan(""), HUGE_VAL, 0.0, -0.5, 1.5}) {
    INFO(f);
    CHECK_THROWS_WITH(report::collect_runs(root, f),
                      Catch::StartsWith("final fraction: expected a number in (0, 1], got "));
  }
  CHECK_THROWS_WITH(report::collect_runs(root, std::nan("")), "final fraction: expected a number in (0, 1], got nan");
  CHECK(report::collect_runs(root, 1.0).size() == 1);
}

namespace {

// the underscores of `tex` outside math ($...$) and comment lines that are not escaped
std::vector<std::string> bare_underscores(const std::string& tex) {
  std::vector<std::string> bad;
  std::istringstream in(tex);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("%", 0) == 0) continue;
    bool math = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '$' && (i == 0 || line[i - 1] != '\\')) math = !math;
      if (line[i] == '_' && !math && (i == 0 || line[i - 1] != '\\')) bad.push_back(line);
    }
  }
  return bad;
}

}  // namespace

TEST_CASE("report: results.tex escapes names, bolds whole cells and every tie, and gives n", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  make_run(root, "Pendulum-v1__td3__s0", good_rows());
  make_run(root, "Pendulum-v1__td3__s1", good_rows(), "finished", 300, 1);
  make_run(root, "Pendulum-v1__fw_td3__s0", good_rows(), "finished", 300, 0, {"algo.name=fw_td3"});
  const auto o = options_for(dir, root);
  report::write_report(o);
  const std::string tex = read_file(o.out_dir + "/results.tex");
  CHECK_THAT(
      tex, Catch::Contains("fw\\_td3 & {\\boldmath$-900.00 \\pm 0.00$} {\\scriptsize $n{=}1$} ($-160.70 \\pm 10.44$)"));
  CHECK_THAT(tex, Catch::Contains("td3 & {\\boldmath$-900.00 \\pm 0.00$} {\\scriptsize $n{=}2$}"));
  CHECK_THAT(tex, Catch::Contains("\\usepackage{booktabs}"));
  CHECK(bare_underscores(tex).empty());
  const std::string md = read_file(o.out_dir + "/results.md");
  CHECK_THAT(md, Catch::Contains("| fw_td3 | **-900.00 ± 0.00** (n=1)"));
  CHECK_THAT(md, Catch::Contains("| td3 | **-900.00 ± 0.00** (n=2)"));
}

TEST_CASE("report: a run finished at a smaller budget than its sweep now plans is partial", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  make_run(root, "Pendulum-v1__td3__s0", good_rows());
  std::filesystem::create_directories(root + "/configs");
  std::ofstream(root + "/configs/Pendulum-v1__td3__s0.yaml") << config::to_yaml(config::parse_run_config_string(
      "", "t", {"algo.name=td3", "env.id=Pendulum-v1", "env.obs=position", "train.total_steps=600", "seed=0"}));
  const auto runs = report::collect_runs(root, 0.2);
  REQUIRE(runs.size() == 1);
  CHECK(runs[0].state == "partial");
  CHECK(runs[0].total_steps == 600);
  CHECK(runs[0].run_total_steps == 300);
  const auto o = options_for(dir, root);
  report::write_report(o);
  CHECK_THAT(read_file(o.out_dir + "/results.md"), Catch::Contains("not finished: s0 partial at 300/600"));
}

TEST_CASE("report: two runs of one cell and seed are an error naming both", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  const std::string a = make_run(root + "/sweep_a", "Pendulum-v1__td3__s0", good_rows());
  const std::string b = make_run(root + "/sweep_b", "Pendulum-v1__td3__s0", good_rows());
  CHECK(collect_error(root) == b + ": a second run of Pendulum-v1 / position / td3 / seed 0 (the first: " + a +
                                   "); a cell takes one run per seed: point caerl report at one sweep root");
}

TEST_CASE("report: runs.csv and the curves quote a name with a comma", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  make_run(root + "/a,b", "Pendulum-v1__td3__s0", good_rows());
  const auto o = options_for(dir, root);
  report::write_report(o);
  CHECK_THAT(read_file(o.out_dir + "/runs.csv"),
             Catch::Contains("\n\"a,b/Pendulum-v1__td3__s0\",Pendulum-v1,position,td3,"));
}

TEST_CASE("report: runs of one cell with different configs are an error naming the setting", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  make_run(root + "/a", "Pendulum-v1__td3__s0", good_rows());
  // another seed, experiment name, budget and checkpoint interval: still seeds of one setting
  make_run(root + "/b", "Pendulum-v1__td3__s1", good_rows() + "400,-800,1\n", "finished", 400, 1,
           {"experiment=other", "train.total_steps=400", "train.checkpoint_every=100"});
  CHECK(collect_error(root).empty());
  const std::string c =
      make_run(root + "/c", "Pendulum-v1__td3__s2", good_rows(), "finished", 300, 2, {"algo.tau=0.5"});
  CHECK(collect_error(root) ==
        c + "/config.yaml: another config than " + root +
            "/a/Pendulum-v1__td3__s0/config.yaml (algo.tau: first 0.005, this 0.5) in one table "
            "cell (Pendulum-v1 / position / td3): a cell averages the seeds of one setting; give "
            "the other setting its own group (a sweep axis names it) or report the two apart");
  // an unfinished run counts too: it is listed in the cell
  std::filesystem::remove_all(root + "/c");
  make_run(root + "/c", "Pendulum-v1__td3__s2", good_rows(), "running", 200, 2, {"algo.hidden=[64, 64]"});
  CHECK_THAT(collect_error(root), Catch::Contains("(algo.hidden: first [256, 256], this [64, 64])"));
}

TEST_CASE("report: a cell of runs with different budgets says so", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  make_run(root, "Pendulum-v1__td3__s0", good_rows());
  make_run(root, "Pendulum-v1__td3__s1", good_rows() + "400,-800,1\n500,-700,1\n600,-600,1\n", "finished", 600, 1,
           {"train.total_steps=600"});
  const auto runs = report::collect_runs(root, 0.2);
  REQUIRE(runs.size() == 2);
  CHECK(runs[1].final_score == Approx(-650.0));  // steps 500 and 600 (>= 480)
  const auto o = options_for(dir, root);
  report::write_report(o);
  CHECK_THAT(read_file(o.out_dir + "/results.md"),
             Catch::Contains("**-775.00 ± 125.00** (n=2)<br>budgets differ: 300, 600 "
                             "(each seed scored on its own final 20%)"));
  CHECK_THAT(read_file(o.out_dir + "/results.tex"), Catch::Contains("$^\\S$"));
}

TEST_CASE("report: steps/s pools the runs' sessions (steps over seconds) and shows their range", "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  const std::string a = make_run(root, "Pendulum-v1__td3__s0", good_rows());
  const std::string b = make_run(root, "Pendulum-v1__td3__s1", good_rows(), "finished", 300, 1);
  std::ofstream(a + "/timing.yaml") << "steps: 1000\nwall_s: 10\nsteps_per_s: 100\ncpu_s: 9\n";
  std::ofstream(b + "/timing.yaml") << "steps: 100\nwall_s: 2\nsteps_per_s: 50\ncpu_s: 2\n";
  const auto o = options_for(dir, root);
  report::write_report(o);
  // 1100 steps in 12 s: 91.7 steps/s, 3.03 h per 1M steps (a mean of the rates would say 75.0,
  // 3.70 h); CPU: 11 s over 1100 steps, 2.78 h
  CHECK_THAT(read_file(o.out_dir + "/results.md"), Catch::Contains("| 91.7 (50.0–100.0) | 3.03 | 2.78 |"));
  CHECK_THAT(read_file(o.out_dir + "/cost.csv"), Catch::Contains(",91.667,50.000,100.000,3.03,2.78,,\n"));
}

TEST_CASE("report: the cost table takes parameter counts from meta.yaml, and builds networks without one",
          "[unit][report]") {
  TempDir dir("report_test");
  const std::string root = dir.path() + "/runs";
  const std::string with = make_run(root, "with_meta", good_rows());
  make_run(root, "without_meta", good_rows(), "finished", 300, 0, {"algo.name=fw_td3"});
  std::ofstream(with + "/meta.yaml") << "# test\nparams_paper_rule: 123\nparams_total: 456\n";
  report::write_report(options_for(dir, root));
  const std::string cost = read_file(dir.path() + "/report/cost.csv");
  CHECK(cost.find("Pendulum-v1,position,td3,123,456,") != std::string::npos);
  // fw_td3 has no meta.yaml: its counts come from its networks (nonzero, not the td3 file's)
  const auto at = cost.find("Pendulum-v1,position,fw_td3,");
  REQUIRE(at != std::string::npos);
  const std::string row = cost.substr(at, cost.find('\n', at) - at);
  CHECK(row.find(",0,0,") == std::string::npos);
  CHECK(row.find(",123,456,") == std::string::npos);
}

TEST_CASE("report: the paper's reference values come from the compiled-in data file", "[unit][report]") {
  double mean = 0.0, std = 0.0;
  REQUIRE(report::paper_table2("cae_td3", "Hopper-v4", "position", mean, std));
  CHECK(mean == 981.17);
  CHECK(std == 66.70);
  REQUIRE(report::paper_table2("rmf", "Pendulum-v1", "position", mean, std));
  CHECK(mean == -178.69);
  CHECK(std == 22.1);
  REQUIRE(report::paper_table2("lstm_td3", "Walker2d-v4", "full", mean, std));
  CHECK(mean == 3383.26);
  CHECK_FALSE(report::paper_table2("td3", "Hopper-v4", "position", mean, std));  // the paper's td3 is fully observed
  CHECK_FALSE(report::paper_table2("cae_td3", "InvertedPendulum-v4", "position", mean, std));
  long params = -1;
  double hours = 0.0;
  REQUIRE(report::paper_table3("cae_td3", params, hours));
  CHECK(params == 200231);
  CHECK(hours == 6.48);
  REQUIRE(report::paper_table3("fw_td3", params, hours));
  CHECK(params == 0);  // "NA"
  CHECK(hours == 1.83);
  CHECK_FALSE(report::paper_table3("td3", params, hours));
  CHECK(report::paper_algo_order() ==
        std::vector<std::string>{"cae_td3", "cae_td3_fo", "rmf", "fw_td3", "td3", "lstm_td3"});
  CHECK(report::paper_env_order().front() == "Ant-v4");
}

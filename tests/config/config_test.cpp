#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <catch2/catch.hpp>

#include "config/algo_traits.h"
#include "config/checks.h"
#include "config/schema.h"
#include "config/yaml_reader.h"
#include "config/yaml_tree.h"
#include "core/strings.h"
#include "envs/registry.h"
#include "support/temp_dir.h"

using namespace caerl;
using namespace caerl::config;

namespace {

// the what() of the ConfigError `f` throws
template <class F>
std::string errors_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  FAIL("no ConfigError thrown");
  return {};
}

std::string errors_of_text(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  return errors_of([&] { parse_run_config_string(yaml, "t.yaml", sets); });
}

RunConfig resolved_defaults() {
  RunConfig c;
  resolve(c);
  return c;
}

}  // namespace

TEST_CASE("format_double writes the shortest round-tripping digits", "[unit][config]") {
  CHECK(format_double(0.1) == "0.1");
  CHECK(format_double(3e-4) == "0.0003");
  CHECK(format_double(0.1 + 0.2) == "0.30000000000000004");
  CHECK(format_double(1.0) == "1");
  CHECK(format_double(-0.0) == "-0");
  CHECK(format_double(std::numeric_limits<double>::infinity()) == ".inf");
  CHECK(format_double(-std::numeric_limits<double>::infinity()) == "-.inf");
}

TEST_CASE("defaults round-trip through to_yaml", "[unit][config]") {
  const RunConfig d = resolved_defaults();
  for (bool docs : {true, false}) {
    const std::string text = to_yaml(d, docs);
    const RunConfig back = parse_run_config_string(text, "defaults.yaml");
    CHECK(back == d);
    CHECK(to_yaml(back, docs) == text);
  }
  const std::string text = to_yaml(d, true);
  CHECK_THAT(text, Catch::Contains("seed: 0\n"));
  CHECK_THAT(text, Catch::Contains("\nenv:\n  # environment id"));
  CHECK_THAT(text, Catch::Contains("  # Polyak averaging rate of the target networks; in (0, 1]\n  tau: 0.005\n"));
  CHECK_THAT(text, Catch::Contains("  hidden: [256, 256]\n"));
  CHECK_THAT(text, Catch::Contains("  actor_lr: 0.0003\n"));
  CHECK_THAT(text, Catch::Contains("  assets: \"\"\n"));
  CHECK_THAT(to_yaml(d, false), !Catch::Contains("#"));

  RunConfig absent;  // not resolved: start_steps is written as null
  CHECK_THAT(to_yaml(absent, false), Catch::Contains("  start_steps: null\n"));
}

TEST_CASE("unusual values round-trip through to_yaml", "[unit][config]") {
  RunConfig c = resolved_defaults();
  c.algo.tau = 0.1 + 0.2;
  c.algo.gamma = 1.0;
  c.algo.actor_lr = 1e-300;
  c.algo.critic_lr = 123456789.125;
  c.algo.policy_noise = 0.0;
  c.algo.hidden = {};
  c.env.obs = "position+flicker:0.1+noise:0.05";
  c.experiment = "a.b-c_1";
  c.seed = 9'000'000'000'000'000'000;
  c.train.start_steps = 0;
  for (const std::string assets : {"", "null", "true", "123", "1e5", "auto", "a: b # c", "x\"y\\z\nw\t", "- x", "~",
                                   "é/ü", "/abs/path", "dir:", "[a]"}) {
    c.env.assets = assets;
    const std::string text = to_yaml(c, false);
    INFO(text);
    const RunConfig back = parse_run_config_string(text, "t.yaml");
    CHECK(back.env.assets == assets);
    CHECK(back == c);
  }
  CHECK_THAT(to_yaml(c, false), Catch::Contains("  gamma: 1.0\n"));
  CHECK_THAT(to_yaml(c, false), Catch::Contains("  tau: 0.30000000000000004\n"));
  CHECK_THAT(to_yaml(c, false), Catch::Contains("  hidden: []\n"));
  CHECK_THAT(to_yaml(c, false), Catch::Contains("  obs: position+flicker:0.1+noise:0.05\n"));
}

namespace {
// the env ids after "one of:" depend on what the process registered (toy envs of other tests)
std::string without_env_list(std::string text) {
  const std::string marker = "environment id, Gymnasium's verbatim (caerl envs); one of: ";
  const auto at = text.find(marker);
  if (at != std::string::npos) {
    const auto begin = at + marker.size();
    text.erase(begin, text.find('\n', begin) - begin);
  }
  return text;
}
}  // namespace

TEST_CASE("docs/config.md holds the current `caerl print-config` output", "[unit][config]") {
  std::ifstream in(std::string(CAERL_DOCS_DIR) + "/config.md");
  REQUIRE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  // regenerate with: caerl print-config, pasted into the fenced block of docs/config.md
  CHECK_THAT(without_env_list(ss.str()),
             Catch::Contains("```yaml\n" + without_env_list(to_yaml(resolved_defaults(), true)) + "```"));
}

TEST_CASE("the stable public schema paths exist", "[unit][config]") {
  const std::vector<std::string> paths = field_paths();
  for (const char* p : {"seed", "env.id", "env.obs", "algo.name", "train.total_steps", "train.start_steps",
                        "train.batch_size", "train.threads", "train.checkpoint_every", "eval.every", "eval.episodes"}) {
    INFO(p);
    CHECK(std::find(paths.begin(), paths.end(), p) != paths.end());
  }
  CHECK(paths.front() == "seed");
}

TEST_CASE("includes merge in order: included files first, then the file's own keys", "[unit][config]") {
  caerl::test::TempDir dir("config_test");
  dir.write("base.yaml",
            "seed: 1\n"
            "algo:\n"
            "  tau: 0.01\n"
            "  gamma: 0.9\n"
            "  hidden: [1, 2, 3]\n"
            "train:\n"
            "  batch_size: 128\n");
  // included from sub/: its own include is relative to sub/
  dir.write("sub/algo.yaml",
            "include: deeper.yaml\n"
            "algo:\n"
            "  tau: 0.02\n"
            "  hidden: [64]\n");
  dir.write("sub/deeper.yaml", "buffer:\n  capacity: 5000\nalgo:\n  tau: 0.03\n");
  const std::string main = dir.write("exp.yaml",
                                     "include: [base.yaml, sub/algo.yaml]\n"
                                     "seed: 3\n"
                                     "algo:\n"
                                     "  gamma: 0.95\n");
  const RunConfig c = load_run_config(main, {});
  CHECK(c.seed == 3);                                     // own key over the include
  CHECK(c.algo.gamma == 0.95);                            // own key, maps merged
  CHECK(c.algo.tau == 0.02);                              // the later include over the earlier
  CHECK(c.algo.hidden == std::vector<std::int64_t>{64});  // sequences replace
  CHECK(c.train.batch_size == 128);                       // from base, untouched
  CHECK(c.buffer.capacity == 5000);                       // nested include, relative to sub/
  CHECK(c.algo.critic_lr == AlgoConfig{}.critic_lr);      // defaults where nobody set a key

  // a single path; a bad value in an include is fine when a later file replaces it
  dir.write("bad_tau.yaml", "algo:\n  tau: 7\n");
  const std::string fixed = dir.write("fixed.yaml", "include: bad_tau.yaml\nalgo:\n  tau: 0.5\n");
  CHECK(load_run_config(fixed, {}).algo.tau == 0.5);

  // the same file reached along two paths is not a cycle
  dir.write("left.yaml", "include: base.yaml\n");
  dir.write("right.yaml", "include: base.yaml\n");
  const std::string diamond = dir.write("diamond.yaml", "include: [left.yaml, right.yaml]\n");
  CHECK(load_run_config(diamond, {}).train.batch_size == 128);
}

TEST_CASE("--set overrides apply after the files, in order", "[unit][config]") {
  caerl::test::TempDir dir("config_test");
  const std::string main = dir.write("exp.yaml", "algo:\n  tau: 0.01\n  hidden: [32]\n");
  const RunConfig c = load_run_config(
      main, {"algo.hidden=[64,64]", "env.id=Hopper-v4", "algo.tau=0.2", "algo.tau=0.3", "train.start_steps=auto",
             "algo={gamma: 0.5}", "env.obs=position+flicker:0.2", " seed = 7"});
  CHECK(c.algo.hidden == std::vector<std::int64_t>{64, 64});
  CHECK(c.env.id == "Hopper-v4");
  CHECK(c.algo.tau == 0.3);              // the last one wins
  CHECK(c.algo.gamma == 0.5);            // a map value merges like one more file
  CHECK(c.train.start_steps == 25'000);  // auto, resolved for Hopper
  CHECK(c.env.obs == "position+flicker:0.2");
  CHECK(c.seed == 7);

  // no file: the defaults plus the overrides
  CHECK(parse_run_config_string("", "", {"train.batch_size=64"}).train.batch_size == 64);
}

TEST_CASE("unknown keys are rejected with the nearest key", "[unit][config]") {
  CHECK(errors_of_text("algo:\n  tua: 0.1\n") ==
        "t.yaml:2:3: algo.tua: unknown key 'tua'; did you mean 'tau'? known: name, hidden, "
        "history, gamma, tau, actor_lr, critic_lr, policy_noise, noise_clip, policy_delay, "
        "exploration_noise, policy_pre_activation_weight, cae, lstm, rmf");
  CHECK(errors_of_text("includes: a.yaml\n") ==
        "t.yaml:1:1: includes: unknown key 'includes'; did you mean 'include'? known: seed, "
        "experiment, env, algo, buffer, train, eval, include");
  CHECK(errors_of_text("eval:\n  xyz: 1\n") == "t.yaml:2:3: eval.xyz: unknown key 'xyz'; known: every, episodes");
}

TEST_CASE("wrong types name the key, the expected type and the value", "[unit][config]") {
  CHECK(errors_of_text("seed: abc\n") == "t.yaml:1:7: seed: expected an integer, got abc");
  CHECK(errors_of_text("seed: \"5\"\n") == "t.yaml:1:7: seed: expected an integer, got \"5\"");
  CHECK(errors_of_text("train:\n  batch_size: 1.5\n") == "t.yaml:2:15: train.batch_size: expected an integer, got 1.5");
  CHECK(errors_of_text("seed: 99999999999999999999\n") ==
        "t.yaml:1:7: seed: expected an integer, got 99999999999999999999 (outside the 64-bit "
        "range)");
  CHECK(errors_of_text("algo:\n  tau: [0.1]\n") == "t.yaml:2:8: algo.tau: expected a number, got a list");
  CHECK(errors_of_text("algo:\n  tau: []\n") == "t.yaml:2:8: algo.tau: expected a number, got an empty list");
  CHECK(errors_of_text("algo:\n  tau: 0x10\n") == "t.yaml:2:8: algo.tau: expected a number, got 0x10");
  CHECK(errors_of_text("env:\n  id: {a: 1}\n") == "t.yaml:2:7: env.id: expected a string, got a map");
  CHECK(errors_of_text("env:\n  assets:\neval: {}\n") ==
        "t.yaml:2:3: env.assets: expected a string, got null (write \"\" for an empty string)");
  CHECK(errors_of_text("algo: 5\n") == "t.yaml:1:7: algo: expected a map of keys, got 5");
  CHECK(errors_of_text("algo:\n  hidden: 64\n") ==
        "t.yaml:2:11: algo.hidden: expected a list of integers, e.g. [256, 256], got 64");
  CHECK(errors_of_text("algo:\n  hidden: [64, x]\n") == "t.yaml:2:16: algo.hidden[1]: expected an integer, got x");
  CHECK(errors_of_text("train:\n  start_steps: many\n") ==
        "t.yaml:2:16: train.start_steps: expected an integer or auto, got many");
  CHECK(errors_of_text("- a\n- b\n") == "t.yaml:1:1: expected a map of keys at the top level, got a list");
  CHECK(errors_of_text("seed: 1\n---\nseed: 2\n") == "t.yaml:3:1: expected one YAML document, got 2 (a second '---'?)");
  CHECK(errors_of_text("seed: 1\nseed: 2\n") == "t.yaml:2:1: seed: duplicate key (first set at line 1)");
}

namespace {
struct Flags {
  bool flag = false;
  template <class V>
  void visit(V& v) {
    v.field("flag", flag, "a switch");
  }
};

std::string read_flags(const std::string& yaml, bool& out) {
  config::detail::Diagnostics d;
  config::detail::Tree t = config::detail::compose_string(yaml, "f.yaml", d);
  Flags f;
  config::detail::read_struct(t, f, d);
  out = f.flag;
  try {
    d.throw_if_any();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return {};
}
}  // namespace

TEST_CASE("bool fields accept true and false only", "[unit][config]") {
  bool v = false;
  CHECK(read_flags("flag: true\n", v).empty());
  CHECK(v);
  CHECK(read_flags("flag: false\n", v).empty());
  CHECK(!v);
  CHECK(read_flags("flag: yes\n", v) == "f.yaml:1:7: flag: expected true or false, got yes");
  CHECK(read_flags("flag: 1\n", v) == "f.yaml:1:7: flag: expected true or false, got 1");
  CHECK(read_flags("flag: \"true\"\n", v) == "f.yaml:1:7: flag: expected true or false, got \"true\"");
}

TEST_CASE("an unclosed quote is an error, not a string that swallows the rest of the file", "[unit][config]") {
  // yaml-cpp 0.7 accepts both and reads the lines after the quote as part of the string
  CHECK(errors_of_text("env:\n  obs: \"position\ntrain:\n  total_steps: 300\n") ==
        "t.yaml:2:8: unclosed quote: this quoted string runs to the end of the file");
  CHECK(errors_of_text("env:\n  obs: 'position\n") ==
        "t.yaml:2:8: unclosed quote: this quoted string runs to the end of the file");
  // closed quotes, with YAML's escapes inside, are fine
  CHECK(parse_run_config_string("env:\n  obs: 'position'\nalgo: {name: \"td3\"}\n", "t.yaml", {}).env.obs ==
        "position");
  CHECK(errors_of_text("experiment: 'a''b'\n").find("unclosed") == std::string::npos);
  CHECK(errors_of_text("experiment: \"a\\\"b\"\n").find("unclosed") == std::string::npos);
}

TEST_CASE("a syntax error from tab indentation says so", "[unit][config]") {
  const std::string e = errors_of_text("env:\n\tid: Hopper-v4\n");
  CHECK(e.rfind("t.yaml:", 0) == 0);
  CHECK(e.find("YAML syntax error") != std::string::npos);
  CHECK(e.find("indents with tabs") != std::string::npos);
}

TEST_CASE("checks across fields name the field the user wrote", "[unit][config]") {
  // a value from the algorithm's preset is pointed at through the field the user set
  CHECK(errors_of_text("algo: {name: lstm_td3}\nbuffer: {capacity: 50}\n") ==
        "t.yaml:2:20: train.batch_size: larger than buffer.capacity (50), got 100 (the lstm_td3 preset's value)");
  CHECK(errors_of_text("algo: {name: cae_td3}\ntrain: {batch_size: 2}\nbuffer: {capacity: 2}\n") ==
        "t.yaml:3:20: algo.history: a window of history + 1 steps does not fit in buffer.capacity (2), got 3 (the "
        "cae_td3 preset's value)");
  CHECK(errors_of_text("algo:\n  name: cae_td3\n  cae: {heads: 3}\n") ==
        "t.yaml:3:16: algo.cae.heads: must divide algo.cae.channels (32), got 3");
  CHECK(errors_of_text("algo: {name: cae_td3}\n", {"algo.cae.channels=30"}) ==
        "--set algo.cae.channels=30: algo.cae.heads: must divide algo.cae.channels (30), got 4");
  CHECK(errors_of_text("algo:\n  name: cae_td3_fo\n  cae: {variant: 2}\n") ==
        "t.yaml:3:18: algo.cae.variant: the appendix variants are cae_td3's; cae_td3_fo has variant 0, got 2");
  CHECK(errors_of_text("algo:\n  name: cae_td3\n  cae: {variant: 1, action_history: false}\n") ==
        "t.yaml:3:37: algo.cae.action_history: false applies to variant 0 (variant 1 fixes the critic's action "
        "inputs itself), got false");
  CHECK(errors_of_text("algo: {name: cae_td3, cae: {action_history: false}}\n", {"algo.cae.variant=2"}) ==
        "t.yaml:1:45: algo.cae.action_history: false applies to variant 0 (variant 2 fixes the critic's action "
        "inputs itself), got false");
  // variant 3 never has action history, and variant 0 without it is CAE-TD3-FO's critic
  CHECK(parse_run_config_string("algo: {name: cae_td3, cae: {variant: 3, action_history: false}}\n", "t.yaml", {})
            .algo.cae.variant == 3);
  CHECK_FALSE(parse_run_config_string("algo: {name: cae_td3, cae: {action_history: false}}\n", "t.yaml", {})
                  .algo.cae.action_history);
  CHECK(errors_of_text("algo: {name: td3, history: 3}\n") ==
        "t.yaml:1:28: algo.history: td3 sees the current observation only (history 0); use fw_td3 for a window, "
        "got 3");
  CHECK(errors_of_text("algo: {name: rmf}\n", {"algo.history=4"}) ==
        "--set algo.history=4: algo.history: rmf summarises the past in its RNN state (history 0; its training "
        "subsequences are algo.rmf.seq_len steps), got 4");
  CHECK(errors_of_text("algo:\n  name: lstm_td3\n  history: 0\n") ==
        "t.yaml:3:12: algo.history: lstm_td3 needs a history of at least 1 step, got 0");
  CHECK(parse_run_config_string("algo: {name: td3, history: 0}\n", "t.yaml", {}).algo.history == 0);
  CHECK(errors_of_text("train: {batch_size: 512}\nbuffer: {capacity: 100}\n") ==
        "t.yaml:1:21: train.batch_size: larger than buffer.capacity (100), got 512");
  CHECK(errors_of_text("algo: {name: cae_td3, history: 100}\nbuffer: {capacity: 40}\ntrain: {batch_size: 8}\n") ==
        "t.yaml:1:32: algo.history: a window of history + 1 steps does not fit in buffer.capacity (40), got 100");
  CHECK(errors_of_text("algo: {name: rmf, rmf: {seq_len: 64}}\nbuffer: {capacity: 32}\ntrain: {batch_size: 8}\n") ==
        "t.yaml:1:34: algo.rmf.seq_len: longer than buffer.capacity (32), got 64");
  CHECK_THAT(errors_of_text("buffer: {capacity: 9223372036854775807}\n"),
             Catch::StartsWith("t.yaml:1:20: buffer.capacity: "));
}

TEST_CASE("range and choice checks", "[unit][config]") {
  CHECK(errors_of_text("algo:\n  tau: 1.5\n") == "t.yaml:2:8: algo.tau: expected a number in (0, 1], got 1.5");
  CHECK(errors_of_text("algo:\n  tau: 0\n") == "t.yaml:2:8: algo.tau: expected a number in (0, 1], got 0");
  CHECK(errors_of_text("algo:\n  gamma: .nan\n") == "t.yaml:2:10: algo.gamma: expected a number in [0, 1], got .nan");
  CHECK(errors_of_text("algo:\n  actor_lr: -1e-3\n") ==
        "t.yaml:2:13: algo.actor_lr: expected a positive finite number, got -0.001");
  // bounded below only: infinity is not a learning rate or a noise scale either
  CHECK(errors_of_text("algo:\n  actor_lr: .inf\n") ==
        "t.yaml:2:13: algo.actor_lr: expected a positive finite number, got .inf");
  CHECK(errors_of_text("algo:\n  exploration_noise: .inf\n") ==
        "t.yaml:2:22: algo.exploration_noise: expected a finite number >= 0, got .inf");
  // a literal that underflows is not silently a zero
  CHECK(errors_of_text("algo:\n  tau: 1e-999\n") ==
        "t.yaml:2:8: algo.tau: expected a number, got 1e-999 (too small for a double: it would read as 0)");
  CHECK(errors_of_text("algo:\n  history: -2\n") ==
        "t.yaml:2:12: algo.history: expected an integer in [-1, 10000], got -2");
  CHECK(errors_of_text("train:\n  batch_size: 0\n") ==
        "t.yaml:2:15: train.batch_size: expected an integer in [1, 1000000], got 0");
  // the fields the code holds as int are bounded well inside it: 2^32 + 1 was a delay of 1, 2^32
  // a division by zero, and 2^32 evaluation episodes none at all
  CHECK(errors_of_text("algo:\n  policy_delay: 4294967296\n") ==
        "t.yaml:2:17: algo.policy_delay: expected an integer in [1, 1000000], got 4294967296");
  CHECK(errors_of_text("eval:\n  episodes: 4294967296\n") ==
        "t.yaml:2:13: eval.episodes: expected an integer in [1, 1000000], got 4294967296");
  CHECK(errors_of_text("algo:\n  history: 4294967297\n") ==
        "t.yaml:2:12: algo.history: expected an integer in [-1, 10000], got 4294967297");
  CHECK(errors_of_text("train:\n  batch_size: 4294967296\n") ==
        "t.yaml:2:15: train.batch_size: expected an integer in [1, 1000000], got 4294967296");
  CHECK(errors_of_text("algo:\n  rmf:\n    seq_len: 4294967296\n") ==
        "t.yaml:3:14: algo.rmf.seq_len: expected an integer in [1, 100000], got 4294967296");
  CHECK(errors_of_text("train:\n  start_steps: -1\n") ==
        "t.yaml:2:16: train.start_steps: expected an integer >= 0, got -1");
  CHECK(errors_of_text("algo:\n  hidden: [64, 0]\n") ==
        "t.yaml:2:16: algo.hidden[1]: expected a positive integer, got 0");
  CHECK(errors_of_text("experiment: a/b\n") ==
        "t.yaml:1:13: experiment: expected a non-empty name of letters, digits, '_', '.', '-', "
        "got 'a/b'");
  CHECK(errors_of_text("experiment: ..\n") ==
        "t.yaml:1:13: experiment: expected a non-empty name of letters, digits, '_', '.', '-' "
        "other than '.' and '..', got '..'");
  CHECK(errors_of_text("buffer:\n  episode_start: zero_padd\n") ==
        "t.yaml:2:18: buffer.episode_start: unknown value 'zero_padd'; did you mean 'zero_pad'? "
        "known: zero_pad, random_prefix");
  CHECK(errors_of_text("env:\n  obs: positon\n") ==
        "t.yaml:2:8: env.obs: unknown base 'positon'; did you mean 'position'? known: full, "
        "position, velocity (then optional +flicker:P, +noise:S, +missing:P)");
}

TEST_CASE("unknown env ids and algorithm names suggest the nearest", "[unit][config]") {
  CHECK(errors_of_text("env:\n  id: Hoper-v4\n") ==
        "t.yaml:2:7: env.id: unknown value 'Hoper-v4'; did you mean 'Hopper-v4'? known: " + join(envs::env_ids()));
  CHECK(errors_of_text("algo:\n  name: td4\n") ==
        "t.yaml:2:9: algo.name: unknown value 'td4'; did you mean 'td3'? known: " + join(config::algo_ids()));
}

TEST_CASE("malformed YAML reports the line", "[unit][config]") {
  // yaml-cpp's position: where it gave up (an unclosed flow list: the end of the input)
  CHECK(errors_of_text("algo:\n  tau: [0.1,\nseed: 1\n") ==
        "t.yaml:4:1: YAML syntax error: end of sequence flow not found");
  CHECK(errors_of_text("algo:\n  tau: 0.1\n gamma: 0.9\nseed: 1\n") ==
        "t.yaml:3:2: YAML syntax error: end of map not found");
  CHECK(errors_of_text("seed: 1\nenv: {id: Hopper-v4]\n") == "t.yaml:2:20: YAML syntax error: illegal flow end");
  CHECK(errors_of_text(std::string("seed: 1\nenv: \"a\\") + '\0' + "\"\n") ==
        "t.yaml:2:9: a NUL byte: not a YAML text file");
  // nesting deeper than a config needs: refused where it passes the limit (yaml-cpp's own limit
  // would report where it gave up, and its message would be "bad file")
  const std::string deep = std::string(1500, '[') + std::string(1500, ']');
  CHECK(errors_of_text("algo:\n  hidden: " + deep + "\n") ==
        "t.yaml:2:209: lists or maps nested deeper than 200 levels (here); a config is far shallower");
  CHECK(errors_of_text("", {"algo.hidden=" + deep}) ==
        "--set algo.hidden=" + deep +
            ": algo.hidden: YAML syntax error: lists or maps nested too deep for yaml-cpp "
            "(~500 levels); a config is far shallower");
}

TEST_CASE("nested YAML aliases that expand to millions of values are refused at once", "[unit][config]") {
  // 10^7 values in ~300 bytes: expanding them took gigabytes before
  std::string bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  for (char c = 'b'; c <= 'g'; ++c) {
    bomb += std::string(1, c) + ": &" + c + " [";
    for (int i = 0; i < 10; ++i) bomb += std::string(i ? ", " : "") + "*" + static_cast<char>(c - 1);
    bomb += "]\n";
  }
  CHECK(errors_of_text(bomb) ==
        "t.yaml:1:1: the YAML expands to more than 100000 values (nested aliases?); a config "
        "is far smaller");
  // ... and so in a --set value: [&a [1 x 10], &b [*a x 10], ...]
  std::string flow = "[&a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]";
  for (char c = 'b'; c <= 'g'; ++c) {
    flow += std::string(", &") + c + " [";
    for (int i = 0; i < 10; ++i) flow += std::string(i ? ", " : "") + "*" + static_cast<char>(c - 1);
    flow += "]";
  }
  flow += "]";
  CHECK_THAT(errors_of_text("", {"algo.hidden=" + flow}),
             Catch::Matchers::EndsWith(": the YAML expands to more than 100000 values (nested aliases?); a config "
                                       "is far smaller"));
  // an alias used as YAML intends is fine
  const auto c = parse_run_config_string("algo:\n  hidden: &h [64, 64]\n  lstm:\n    current: *h\n", "t.yaml");
  CHECK(c.algo.lstm.current == std::vector<std::int64_t>{64, 64});
}

TEST_CASE("include problems name the file and the including line", "[unit][config]") {
  caerl::test::TempDir dir("config_test");
  const std::string& d = dir.path();

  const std::string a = dir.write("a.yaml", "include: b.yaml\nseed: 1\n");
  dir.write("b.yaml", "seed: 2\ninclude: [c.yaml]\n");
  dir.write("c.yaml", "include: a.yaml\n");
  CHECK(errors_of([&] { load_run_config(a, {}); }) == d + "/c.yaml:1:10: include: include cycle: " + d + "/a.yaml -> " +
                                                          d + "/b.yaml -> " + d + "/c.yaml -> " + d + "/a.yaml");

  const std::string self = dir.write("self.yaml", "include: ./self.yaml\n");
  CHECK(errors_of([&] { load_run_config(self, {}); }) ==
        d + "/self.yaml:1:10: include: include cycle: " + d + "/self.yaml -> " + d + "/self.yaml");

  dir.write("ok.yaml", "seed: 5\n");
  const std::string missing = dir.write("missing.yaml", "seed: 1\ninclude: [ok.yaml, nope.yaml]\n");
  CHECK(errors_of([&] { load_run_config(missing, {}); }) ==
        d + "/missing.yaml:2:20: include: cannot read '" + d + "/nope.yaml': no such file");

  CHECK(errors_of([&] { load_run_config(d + "/absent.yaml", {}); }) ==
        d + "/absent.yaml: cannot read the config file: no such file");
  CHECK(errors_of([&] { load_run_config(d, {}); }) == d + ": cannot read the config file: is a directory");

  // a device or a FIFO would block or never end: only regular files are read
  const std::string dev = dir.write("dev.yaml", "include: /dev/zero\n");
  CHECK(errors_of([&] { load_run_config(dev, {}); }) ==
        d + "/dev.yaml:1:10: include: cannot read '/dev/zero': not a regular file");

  // a chain of files each including the next twice is read 2^n times: capped, one error
  for (int i = 0; i < 12; ++i) {
    const std::string next = "chain" + std::to_string(i + 1) + ".yaml";
    dir.write("chain" + std::to_string(i) + ".yaml", i == 11 ? "seed: 1\n" : "include: [" + next + ", " + next + "]\n");
  }
  const std::string chain_error = errors_of([&] { load_run_config(d + "/chain0.yaml", {}); });
  CHECK_THAT(chain_error, Catch::Matchers::Contains(
                              ": include: more than 1000 files read for one config (a file included from several "
                              "places in a deep chain of includes?); not reading '" +
                              d + "/chain"));
  CHECK(std::count(chain_error.begin(), chain_error.end(), '\n') == 0);
  // ... and the 100,000-value budget is one for the file and all it includes
  std::string big = "x: [0";
  for (int i = 1; i < 60'000; ++i) big += ", 0";
  dir.write("big1.yaml", big + "]\n");
  dir.write("big2.yaml", big + "]\n");
  dir.write("big3.yaml", "seed: 1\n");
  const std::string bigs = dir.write("bigs.yaml", "include: [big1.yaml, big2.yaml, big3.yaml]\n");
  // (and big1's x is an unknown key; big3, read after the budget ran out, gets no message of its own)
  // (counted as the parse goes: refused at the value past the budget, before a tree of it is built)
  CHECK_THAT(
      errors_of([&] { load_run_config(bigs, {}); }),
      Catch::Matchers::EndsWith("\n" + d +
                                "/big2.yaml:1:119969: more than 100000 values with the files read before it for this "
                                "config; a config is far smaller"));

  const std::string bad = dir.write("bad_include.yaml", "include: {a: 1}\n");
  CHECK(errors_of([&] { load_run_config(bad, {}); }) ==
        d + "/bad_include.yaml:1:10: include: expected a file path or a list of paths, got a map");
}

TEST_CASE("all errors of all files are reported together, sorted by file and line", "[unit][config]") {
  caerl::test::TempDir dir("config_test");
  const std::string& d = dir.path();
  // visit order is algo before train; the report follows the lines
  dir.write("base.yaml",
            "train:\n"
            "  batch_size: -4\n"
            "algo:\n"
            "  tau: 2\n"
            "  broken: [\n");  // a syntax error: this file contributes nothing else
  dir.write("inc.yaml",
            "train:\n"
            "  threads: lots\n"
            "algo:\n"
            "  tau: 2\n");
  const std::string main = dir.write("exp.yaml",
                                     "include: [base.yaml, inc.yaml]\n"
                                     "eval:\n"
                                     "  episodes: 0\n"
                                     "  evry: 10\n"
                                     "seed: -1\n"
                                     "env:\n"
                                     "  id: hopper-v4\n");
  const std::string what = errors_of([&] { load_run_config(main, {"algo.gamma=2", "algo.tua=0.1", "nokey"}); });
  const std::string known_envs = join(envs::env_ids());
  CHECK(what ==
        d + "/exp.yaml:3:13: eval.episodes: expected an integer in [1, 1000000], got 0\n" + d +
            "/exp.yaml:4:3: eval.evry: unknown key 'evry'; did you mean 'every'? "
            "known: every, episodes\n" +
            d + "/exp.yaml:5:7: seed: expected an integer >= 0, got -1\n" + d +
            "/exp.yaml:7:7: env.id: unknown value 'hopper-v4'; did you mean "
            "'Hopper-v4'? known: " +
            known_envs + "\n" + d + "/base.yaml:6:1: YAML syntax error: end of sequence flow not found\n" + d +
            "/inc.yaml:2:12: train.threads: expected an integer, got lots\n" + d +
            "/inc.yaml:4:8: algo.tau: expected a number in (0, 1], got 2\n"
            "--set algo.gamma=2: algo.gamma: expected a number in [0, 1], got 2\n"
            "--set algo.tua=0.1: algo.tua: unknown key 'tua'; did you mean 'tau'? "
            "known: name, hidden, history, gamma, tau, actor_lr, critic_lr, "
            "policy_noise, noise_clip, policy_delay, exploration_noise, policy_pre_activation_weight, cae, lstm, rmf\n"
            "--set nokey: expected key=value, e.g. --set algo.tau=0.01");
}

TEST_CASE("--set problems name the argument", "[unit][config]") {
  CHECK(errors_of_text("", {"experiment=a\n---\nb"}) ==
        "--set experiment=a\n---\nb: experiment: expected one YAML value, got 2 documents (a '---'?)");
  CHECK(errors_of_text("", {"algo.tau=1.5"}) == "--set algo.tau=1.5: algo.tau: expected a number in (0, 1], got 1.5");
  CHECK(errors_of_text("", {"trian.batch_size=5"}) ==
        "--set trian.batch_size=5: trian: unknown key 'trian'; did you mean 'train'? known: "
        "seed, experiment, env, algo, buffer, train, eval, include");
  CHECK(errors_of_text("", {"algo.tau"}) == "--set algo.tau: expected key=value, e.g. --set algo.tau=0.01");
  CHECK(errors_of_text("", {"algo..tau=1"}) == "--set algo..tau=1: expected a key path like algo.tau, got 'algo..tau'");
  CHECK(errors_of_text("", {"algo.hidden=[64,"}) ==
        "--set algo.hidden=[64,: algo.hidden: YAML syntax error in the value: end of sequence "
        "flow not found");
  CHECK(errors_of_text("", {"seed.x=1"}) == "--set seed.x=1: seed: expected an integer, got a map");
  CHECK(errors_of_text("", {"include=a.yaml"}) ==
        "--set include=a.yaml: include: includes go in a config file, not in --set or a sweep axis");
}

TEST_CASE("optional fields take null, ~ and auto as absent", "[unit][config]") {
  for (const char* absent : {"null", "~", "auto", ""}) {
    INFO(absent);
    CHECK(parse_run_config_string(std::string("train:\n  start_steps: ") + absent + "\n", "t.yaml").train.start_steps ==
          1'000);
  }
  CHECK(parse_run_config_string("train:\n  start_steps: 123\n", "t.yaml").train.start_steps == 123);
  // rmf's auto warm-up is pomdp-baselines': ten episodes at the time limit
  CHECK(parse_run_config_string("algo: {name: rmf}\nenv: {id: Pendulum-v1}\n", "t.yaml").train.start_steps == 2'000);
  CHECK(parse_run_config_string("algo: {name: rmf}\nenv: {id: Hopper-v4}\n", "t.yaml").train.start_steps == 10'000);
  CHECK(parse_run_config_string("algo: {name: td3}\nenv: {id: Hopper-v4}\n", "t.yaml").train.start_steps == 25'000);
  // a quoted "auto" is a string, not the keyword
  CHECK(errors_of_text("train:\n  start_steps: \"auto\"\n") ==
        "t.yaml:2:16: train.start_steps: expected an integer or auto, got \"auto\"");
}

TEST_CASE("resolve fills start_steps from the env id", "[unit][config]") {
  const auto start = [](const std::string& env) {
    return *parse_run_config_string("env:\n  id: " + env + "\n", "t.yaml").train.start_steps;
  };
  CHECK(start("Pendulum-v1") == 1'000);
  CHECK(start("InvertedPendulum-v4") == 1'000);
  CHECK(start("Hopper-v4") == 25'000);
  CHECK(start("Walker2d-v4") == 25'000);
  CHECK(start("Ant-v4") == 25'000);

  RunConfig c;
  c.env.id = "Ant-v4";
  c.train.start_steps = 77;
  resolve(c);
  CHECK(c.train.start_steps == 77);  // an explicit value stays
  c.train.start_steps.reset();
  resolve(c);
  resolve(c);
  CHECK(c.train.start_steps == 25'000);
}

TEST_CASE("config_hash ignores the budget, critic threads and checkpoint and log intervals only", "[unit][config]") {
  const RunConfig a = resolved_defaults();
  RunConfig b = a;
  b.train.total_steps = 2 * a.train.total_steps;
  CHECK(config_hash(a) == config_hash(b));
  CHECK(a != b);
  b.train.critic_threads = 2;  // how fast an update runs, not what it computes
  CHECK(config_hash(a) == config_hash(b));
  CHECK(first_difference(a, b, "a", "b").empty());
  b.train.checkpoint_every = 7;  // when the run saves and prints, not what it computes
  b.train.log_every = 3;
  CHECK(config_hash(a) == config_hash(b));
  CHECK(first_difference(a, b, "a", "b").empty());
  b.train.threads = 2;
  CHECK(config_hash(a) != config_hash(b));
  b.train.threads = a.train.threads;
  b.algo.tau = 0.006;
  CHECK(config_hash(a) != config_hash(b));
  RunConfig s = a;
  s.seed = 1;
  CHECK(config_hash(a) != config_hash(s));
}

TEST_CASE("algo.policy_pre_activation_weight is hashed and named like any other key", "[unit][config]") {
  const RunConfig a = resolved_defaults();
  REQUIRE(a.algo.policy_pre_activation_weight == 0.0);
  CHECK_THAT(to_yaml(a, false), Catch::Matchers::Contains("policy_pre_activation_weight: 0.0\n"));
  RunConfig b = a;
  b.algo.policy_pre_activation_weight = 1e-3;
  CHECK(config_hash(a) != config_hash(b));
  CHECK(first_difference(a, b, "a", "b") == "algo.policy_pre_activation_weight: a 0.0, b 0.001");
  CHECK(first_difference(b, a, "b", "a") == "algo.policy_pre_activation_weight: b 0.001, a 0.0");
  RunConfig c = b;
  c.algo.tau = 0.006;  // the keys after it still compare
  CHECK(first_difference(b, c, "b", "c") == "algo.tau: b 0.005, c 0.006");
}

TEST_CASE("a run's saved config reads back without the preset: keys added later take their legacy value",
          "[unit][config]") {
  // a cae_td3 config.yaml written before algo.policy_pre_activation_weight existed (an older
  // format: actor lr 1e-4, no such line), while cae_td3's preset now sets the key to 0.001
  RunConfig old = parse_run_config_string(
      "", "t", {"algo.name=cae_td3", "algo.actor_lr=0.0001", "algo.policy_pre_activation_weight=0"});
  std::string text = to_yaml(old, true);
  const std::string line = "  policy_pre_activation_weight: 0.0\n";
  REQUIRE(text.find(line) != std::string::npos);
  text.erase(text.find(line), line.size());
  caerl::test::TempDir dir("config_test");
  const std::string path = dir.path() + "/config.yaml";
  std::ofstream(path) << text;

  const RunConfig saved = load_saved_run_config(path);
  CHECK(saved.algo.policy_pre_activation_weight == 0.0);
  CHECK(saved.algo.actor_lr == 0.0001);
  CHECK(first_difference(saved, old, "saved", "old").empty());  // its checkpoints resume (their config copy)
  CHECK(config_hash(saved) == config_hash(old));
  CHECK(parse_saved_run_config_string(text, "<checkpoint>") == saved);
  // read as a new experiment file, the preset fills the missing key in: another run
  CHECK(load_run_config(path).algo.policy_pre_activation_weight == 0.001);
  // a file that says it keeps it
  const RunConfig now = parse_run_config_string("", "t", {"algo.name=cae_td3"});
  std::ofstream(path) << to_yaml(now, true);
  CHECK(load_saved_run_config(path) == now);
}

TEST_CASE("algo.policy_pre_activation_weight is refused for rmf", "[unit][config]") {
  CHECK_THROWS_WITH(
      parse_run_config_string("algo:\n  name: rmf\n  policy_pre_activation_weight: 0.001\n", "r.yaml"),
      Catch::Matchers::Contains("r.yaml:3:33: algo.policy_pre_activation_weight: applies to the TD3-core actors"));
  CHECK_NOTHROW(parse_run_config_string("algo:\n  name: lstm_td3\n  policy_pre_activation_weight: 0.001\n", "l.yaml"));
  CHECK_THROWS_WITH(parse_run_config_string("", "t", {"algo.policy_pre_activation_weight=-1"}),
                    Catch::Matchers::Contains("algo.policy_pre_activation_weight"));
}

TEST_CASE("a huge config is refused at the value past the budget, before a tree of it is built", "[unit][config]") {
  // the shape that took 3 GB to parse whole: a dense flow list of nested lists
  std::string text = "algo:\n  hidden: [";
  for (int i = 0; i < 60'000; ++i) text += "[1, [2, [3]]], ";
  text += "1]\n";
  const std::string e = errors_of_text(text);
  // the place is the 100,001st value (line 2, far into it), not the document's start
  CHECK_THAT(e, Catch::Matchers::Matches("t\\.yaml:2:(\\d+): more than 100000 values; a config is far smaller"));
  const auto col = std::stol(e.substr(std::string("t.yaml:2:").size()));
  CHECK(col > 100'000);
  CHECK(static_cast<std::size_t>(col) < text.size() / 2);
}

TEST_CASE("--set of a plain value ending in ':' is that text, for the key's own check to word", "[unit][config]") {
  CHECK(errors_of_text("", {"env.obs=position+missing:"}) ==
        "--set env.obs=position+missing:: env.obs: 'missing:': expected a number after ':'");
  // numbers in one grammar: no hex floats anywhere
  CHECK(errors_of_text("", {"algo.tau=0x0.8"}) == "--set algo.tau=0x0.8: algo.tau: expected a number, got 0x0.8");
  CHECK(errors_of_text("", {"env.obs=position+noise:0x1"}) ==
        "--set env.obs=position+noise:0x1: env.obs: 'noise:0x1': expected a number after ':'");
}

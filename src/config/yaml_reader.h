// The YAML side of the config layer: reading a RunConfig (composition (include:, --set), then a typed read through the
// structs' visit(). Every problem of every file is collected first and thrown as one ConfigError
// whose what() lists them one per line (writing and hashing: to_yaml, config_hash, at the end):
//   experiments/x.yaml:14:7: algo.tau: expected a number in (0, 1], got 1.5
//   --set algo.tua=0.1: algo.tua: unknown key 'tua'; did you mean 'tau'? known: name, hidden, ...
// Composition rules: docs/config.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "config/schema.h"
#include "core/error.h"

namespace caerl::config {

// where a value was written: a position in a file, or a `--set` argument (no position)
struct Source {
  std::string file;         // "experiments/x.yaml", or "--set algo.tau=1.5"
  int line = -1;            // 0-based, as yaml-cpp's Mark; -1: none
  int column = -1;          // 0-based
  std::string str() const;  // "experiments/x.yaml:14:7" (1-based), or `file` alone
};

struct Diagnostic {
  Source where;
  std::string path;  // the key path, "algo.tau"; "" when not about one key (syntax errors)
  std::string message;
  std::string str() const;  // "experiments/x.yaml:14:7: algo.tau: expected ..."
};

// all the problems of one load, sorted by file (in the order the files were opened: the config
// file, its includes depth-first, then the --set arguments in order), line and column
class ConfigError : public Error {
 public:
  explicit ConfigError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

// loads `path` (resolving include:), applies each "a.b.c=value" of `sets` in order, reads the
// typed config, checks every field, then resolve()s the "auto" fields; throws ConfigError
RunConfig load_run_config(const std::string& path, const std::vector<std::string>& sets = {});

// the same for YAML text; `name_for_errors` stands for the file name in messages, and relative
// includes resolve against its directory. "" gives the defaults (plus `sets`).
RunConfig parse_run_config_string(const std::string& yaml_text, const std::string& name_for_errors,
                                  const std::vector<std::string>& sets = {});

// a config a run wrote (its config.yaml, a checkpoint's copy): fully resolved, so no algorithm
// preset is laid under it; a key added to the schema after the run was written takes the schema
// default, which is the behaviour every earlier run had (not the preset's value: cae_td3's
// algo.policy_pre_activation_weight, 0.001 in its preset, is 0 in a run written before the key existed)
RunConfig load_saved_run_config(const std::string& path, const std::vector<std::string>& sets = {});
RunConfig parse_saved_run_config_string(const std::string& yaml_text, const std::string& name_for_errors);

// yaml_writer.cpp: every field in visit order, sections as nested maps (2-space indent), an
// absent optional as `null`; with_docs puts each field's doc and its check ("in (0, 1]") in a
// `# ...` line above it. Reads back (load_run_config) to an equal config: doubles are written
// with the fewest digits that round-trip, strings are quoted whenever a plain scalar could read
// as something else. This is `caerl print-config` and the config.yaml of a run.
std::string to_yaml(const RunConfig& c, bool with_docs = true);

// FNV-1a (64-bit, stable across builds and machines) of to_yaml(c, false) without the
// train.total_steps, train.critic_threads, train.checkpoint_every and train.log_every lines, for
// checkpoint compatibility: a resumed run may extend its step budget, change how many threads
// its critics use (the same arithmetic) or how often it checkpoints and logs, and still load the
// checkpoint; every other field must match. Hash the resolved config (load_run_config returns it
// resolved).
std::uint64_t config_hash(const RunConfig& c);

// the first setting (other than those config_hash ignores) where `a` and
// `b` differ, as "algo.cae.heads: <a_label> 4, <b_label> 8"; "" when they agree
std::string first_difference(const RunConfig& a, const RunConfig& b, const std::string& a_label,
                             const std::string& b_label);

}  // namespace caerl::config

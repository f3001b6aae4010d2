// The typed read: a located tree (compose.cpp) into RunConfig through visit(), every problem
// collected.
#include "config/yaml_reader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <limits>
#include <optional>
#include <utility>

#include "config/algo_traits.h"
#include "config/yaml_tree.h"
#include "core/strings.h"

namespace caerl::config {

std::string Source::str() const {
  if (line < 0) return file;
  return file + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1);
}

std::string Diagnostic::str() const { return where.str() + ": " + (path.empty() ? "" : path + ": ") + message; }

namespace {

std::string join_lines(const std::vector<Diagnostic>& ds) {
  std::string out;
  for (const auto& d : ds) {
    if (!out.empty()) out += '\n';
    out += d.str();
  }
  return out;
}

}  // namespace

ConfigError::ConfigError(std::vector<Diagnostic> diagnostics)
    : Error(join_lines(diagnostics)), diagnostics_(std::move(diagnostics)) {}

namespace detail {

void Diagnostics::open(const std::string& file) {
  if (std::find(files_.begin(), files_.end(), file) == files_.end()) files_.push_back(file);
}

void Diagnostics::add(Source where, std::string path, std::string message) {
  items_.push_back(Diagnostic{std::move(where), std::move(path), std::move(message)});
}

void Diagnostics::throw_if_any() const {
  if (items_.empty()) return;
  const auto rank = [&](const std::string& file) {
    return std::find(files_.begin(), files_.end(), file) - files_.begin();
  };
  std::vector<Diagnostic> sorted = items_;
  std::stable_sort(sorted.begin(), sorted.end(), [&](const Diagnostic& a, const Diagnostic& b) {
    const auto ra = rank(a.where.file), rb = rank(b.where.file);
    if (ra != rb) return ra < rb;
    if (a.where.line != b.where.line) return a.where.line < b.where.line;
    return a.where.column < b.where.column;
  });
  // a file included along two paths reports its syntax errors once
  sorted.erase(std::unique(sorted.begin(), sorted.end(),
                           [](const Diagnostic& a, const Diagnostic& b) { return a.str() == b.str(); }),
               sorted.end());
  throw ConfigError(std::move(sorted));
}

namespace {

// scalar parsing: YAML 1.2 core schema spellings, plain (unquoted) scalars only for non-strings

bool digits(const std::string& s, std::size_t& i) {
  const std::size_t start = i;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
  return i > start;
}

bool is_int_literal(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  return digits(s, i) && i == s.size();
}

// [-+]? ( \.[0-9]+ | [0-9]+ ( \.[0-9]* )? ) ( [eE] [-+]? [0-9]+ )?
bool is_float_literal(const std::string& s) { return is_decimal_number(s); }

}  // namespace

bool parse_scalar(const Tree& t, bool& out, std::string&) {
  if (t.kind != Tree::Kind::kScalar || !t.plain) return false;
  if (t.text == "true") {
    out = true;
  } else if (t.text == "false") {
    out = false;
  } else {
    return false;
  }
  return true;
}

bool parse_scalar(const Tree& t, std::int64_t& out, std::string& note) {
  if (t.kind != Tree::Kind::kScalar || !t.plain || !is_int_literal(t.text)) return false;
  errno = 0;
  const long long v = std::strtoll(t.text.c_str(), nullptr, 10);
  if (errno == ERANGE) {
    note = " (outside the 64-bit range)";
    return false;
  }
  out = v;
  return true;
}

bool parse_scalar(const Tree& t, double& out, std::string& note) {
  if (t.kind != Tree::Kind::kScalar || !t.plain) return false;
  const std::string& s = t.text;
  const bool negative = !s.empty() && s[0] == '-';
  const std::string unsigned_part = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? s.substr(1) : s;
  if (unsigned_part == ".inf" || unsigned_part == ".Inf" || unsigned_part == ".INF") {
    out = negative ? -HUGE_VAL : HUGE_VAL;
    return true;
  }
  if (s == ".nan" || s == ".NaN" || s == ".NAN") {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (!is_float_literal(s)) return false;
  errno = 0;
  const double v = std::strtod(s.c_str(), nullptr);
  if (errno == ERANGE && (v == HUGE_VAL || v == -HUGE_VAL)) {
    note = " (outside the double range)";
    return false;
  }
  if (errno == ERANGE && v == 0.0) {
    note = " (too small for a double: it would read as 0)";
    return false;
  }
  out = v;
  return true;
}

bool parse_scalar(const Tree& t, std::string& out, std::string& note) {
  if (t.kind == Tree::Kind::kNull) note = " (write \"\" for an empty string)";
  if (t.kind != Tree::Kind::kScalar) return false;
  out = t.text;
  return true;
}

RunConfig read_run_config(const Tree& root, Diagnostics& d) {
  RunConfig c;
  read_struct(root, c, d, {"include"});
  return c;
}

}  // namespace detail

namespace {
// the source of the value at a key path, or null when the tree does not set it (a default)
const Source* value_source(const detail::Tree& t, const std::vector<std::string>& path) {
  const detail::Tree* cur = &t;
  for (const std::string& k : path) {
    if (cur->kind != detail::Tree::Kind::kMap) return nullptr;
    const detail::Tree::Entry* e = cur->find(k);
    if (e == nullptr) return nullptr;
    cur = &e->value;
  }
  return &cur->where;
}

// checks that involve several fields (each field's own range is checked as it is read), at the
// first of the fields the files or --set gave
void cross_checks(const detail::Tree& t, const RunConfig& c, detail::Diagnostics& d) {
  using Path = std::vector<std::string>;
  // a value the algorithm's preset set is not where the user can fix it: the other field is
  const auto from_preset = [](const Source* s) { return s != nullptr && s->file.rfind("<preset of ", 0) == 0; };
  auto at = [&](Path a, Path b) {
    const Source *sa = value_source(t, a), *sb = value_source(t, b);
    if (sa && !from_preset(sa)) return *sa;
    if (sb && !from_preset(sb)) return *sb;
    if (sa) return *sa;
    if (sb) return *sb;
    return t.where;
  };
  // " (the lstm_td3 preset's value)" when the preset set `a`
  auto preset_note = [&](Path a) {
    return from_preset(value_source(t, a)) ? " (the " + c.algo.name + " preset's value)" : std::string();
  };
  // the algorithm's own rules (algo_traits.h): its history and the fields that depend on each other
  for (const ConfigProblem& p : algorithm_problems(c))
    d.add(at(split(p.key, '.'), split(p.other, '.')), p.key, p.message);
  const AlgoTraits* algo = find_algorithm(c.algo.name);
  if (c.train.critic_threads > 1 && algo && !algo->independent_critics) {
    d.add(at({"train", "critic_threads"}, {"algo", "name"}), "train.critic_threads",
          "2 needs two critics that share nothing (" + algo_ids_with(&AlgoTraits::independent_critics) + "); " +
              c.algo.name + "'s do not, got " + std::to_string(c.train.critic_threads));
  }
  if (c.algo.policy_pre_activation_weight > 0.0 && algo && !algo->td3_core) {
    d.add(at({"algo", "policy_pre_activation_weight"}, {"algo", "name"}), "algo.policy_pre_activation_weight",
          "applies to the TD3-core actors (" + algo_ids_with(&AlgoTraits::td3_core) + "), not to " + c.algo.name +
              ", got " + format_double(c.algo.policy_pre_activation_weight));
  }
  // a window of N + 1 steps (a subsequence of seq_len) must fit in the buffer, or sampling fails
  // at the first update
  if (c.algo.history >= c.buffer.capacity) {
    d.add(at({"algo", "history"}, {"buffer", "capacity"}), "algo.history",
          "a window of history + 1 steps does not fit in buffer.capacity (" + std::to_string(c.buffer.capacity) +
              "), got " + std::to_string(c.algo.history) + preset_note({"algo", "history"}));
  }
  if (c.train.batch_size > c.buffer.capacity) {
    d.add(at({"train", "batch_size"}, {"buffer", "capacity"}), "train.batch_size",
          "larger than buffer.capacity (" + std::to_string(c.buffer.capacity) + "), got " +
              std::to_string(c.train.batch_size) + preset_note({"train", "batch_size"}));
  }
}

// lays the preset of the algorithm the tree names under the tree (its descriptor's preset, config/algo_traits.h)
void apply_preset(detail::Tree& t, detail::Diagnostics& d) {
  const detail::Tree::Entry* algo = t.find("algo");
  if (!algo || algo->value.kind != detail::Tree::Kind::kMap) return;
  const detail::Tree::Entry* name = algo->value.find("name");
  if (!name || name->value.kind != detail::Tree::Kind::kScalar) return;
  const AlgoTraits* traits = find_algorithm(name->value.text);
  if (traits == nullptr || traits->preset.empty()) return;
  const std::string& preset = traits->preset;
  detail::Tree base = detail::compose_string(preset, "<preset of " + name->value.text + ">", d);
  detail::merge(base, std::move(t));
  t = std::move(base);
}

RunConfig finish(detail::Tree t, const std::vector<std::string>& sets, detail::Diagnostics& d, bool presets = true) {
  RunConfig c;
  detail::finish_run_config(std::move(t), sets, d, c, presets);
  d.throw_if_any();
  return c;
}
}  // namespace

bool detail::finish_run_config(Tree t, const std::vector<std::string>& sets, Diagnostics& d, RunConfig& out,
                               bool presets) {
  const std::size_t before = d.size();
  apply_sets(t, sets, d);
  if (presets) apply_preset(t, d);
  out = read_run_config(t, d);
  if (d.size() != before) return false;
  resolve(out);
  cross_checks(t, out, d);
  return d.size() == before;
}

RunConfig load_run_config(const std::string& path, const std::vector<std::string>& sets) {
  detail::Diagnostics d;
  return finish(detail::compose_file(path, d), sets, d);
}

RunConfig parse_run_config_string(const std::string& yaml_text, const std::string& name_for_errors,
                                  const std::vector<std::string>& sets) {
  const std::string name = name_for_errors.empty() ? "<string>" : name_for_errors;
  detail::Diagnostics d;
  return finish(detail::compose_string(yaml_text, name, d), sets, d);
}

RunConfig load_saved_run_config(const std::string& path, const std::vector<std::string>& sets) {
  detail::Diagnostics d;
  return finish(detail::compose_file(path, d), sets, d, false);
}

RunConfig parse_saved_run_config_string(const std::string& yaml_text, const std::string& name_for_errors) {
  detail::Diagnostics d;
  return finish(detail::compose_string(yaml_text, name_for_errors, d), {}, d, false);
}

}  // namespace caerl::config

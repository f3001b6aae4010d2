// Internal to the config layer (compose.cpp, yaml_reader.cpp; sweep.cpp can reuse it for its own
// structs): a YAML tree that remembers where every node was written, so that the typed read can
// point at the file that set a value even after merging; the collector of diagnostics; and
// read_struct(), the typed read of any struct with a visit().
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "config/schema.h"
#include "config/yaml_reader.h"
#include "core/strings.h"

namespace caerl::config::detail {

struct Tree {
  enum class Kind { kNull, kScalar, kList, kMap };
  struct Entry;

  Kind kind = Kind::kNull;
  std::string text;            // kScalar
  bool plain = true;           // kScalar written without quotes or tag (may be a number, ...)
  std::vector<Tree> items;     // kList
  std::vector<Entry> entries;  // kMap, in the order written
  Source where;

  static Tree map(Source where);
  const Entry* find(const std::string& key) const;
  Entry* find(const std::string& key);
  // "null", "a map", "a list", 1.5 (plain) or "1.5" (quoted), for "expected ..., got X"
  std::string describe() const;
};

struct Tree::Entry {
  std::string key;
  Source key_at;
  Tree value;
};

class Diagnostics {
 public:
  // ranks a source for sorting: first come, first listed
  void open(const std::string& file);
  void add(Source where, std::string path, std::string message);
  bool empty() const { return items_.empty(); }
  std::size_t size() const { return items_.size(); }
  // throws ConfigError holding every diagnostic, sorted; no-op when there are none
  void throw_if_any() const;

 private:
  std::vector<std::string> files_;
  std::vector<Diagnostic> items_;
};

// scalars (yaml_reader.cpp), YAML 1.2 core schema spellings: true/false; [-+]?[0-9]+ (64-bit);
// floats, ints, [-+].inf, .nan; a string is any scalar. Non-strings must be plain (unquoted).
// false when the node is not one; `note` may explain why (" (outside the 64-bit range)").
bool parse_scalar(const Tree& t, bool& out, std::string& note);
bool parse_scalar(const Tree& t, std::int64_t& out, std::string& note);
bool parse_scalar(const Tree& t, double& out, std::string& note);
bool parse_scalar(const Tree& t, std::string& out, std::string& note);

inline const char* expected_kind(bool*) { return "true or false"; }
inline const char* expected_kind(std::int64_t*) { return "an integer"; }
inline const char* expected_kind(double*) { return "a number"; }
inline const char* expected_kind(std::string*) { return "a string"; }

// a check that accepts everything, for fields without one
struct NoCheck {
  template <class T>
  std::string operator()(const T&) const {
    return {};
  }
};

template <class C, class T>
std::string run_check(const C& check, const T& v) {
  return check(v);
}
template <class C, class T>
std::string run_check(const C& check, const std::optional<T>& v) {
  return v ? check(*v) : std::string{};
}

// an optional field's "absent": null, ~, an empty value or a plain `auto`
inline bool is_auto(const Tree& t) {
  return t.kind == Tree::Kind::kNull || (t.kind == Tree::Kind::kScalar && t.plain && t.text == "auto");
}

// visits one map of the tree: each field the struct lists is read (if present) and checked
class Reader {
 public:
  Reader(const Tree& map, std::string prefix, Diagnostics& d) : map_(map), prefix_(std::move(prefix)), d_(d) {}

  template <class T>
  void field(const char* name, T& ref, const char* doc) {
    field(name, ref, doc, NoCheck{});
  }

  template <class T, class C>
  void field(const char* name, T& ref, const char*, const C& check) {
    known_.emplace_back(name);
    const Tree::Entry* e = map_.find(name);
    if (!e) return;
    const std::string path = prefix_ + name;
    T value{};
    if (!read(e->value, path, value)) return;
    const std::string problem = run_check(check, value);
    if (!problem.empty()) {
      const auto [where, at] = blame(check, value, e->value, path);
      d_.add(where, at, problem);
      return;
    }
    ref = std::move(value);
  }

  template <class S>
  void section(const char* name, S& sub, const char*) {
    known_.emplace_back(name);
    const Tree::Entry* e = map_.find(name);
    if (!e) return;
    const std::string path = prefix_ + name;
    if (e->value.kind != Tree::Kind::kMap) {
      d_.add(e->value.where, path, "expected a map of keys, got " + e->value.describe());
      return;
    }
    Reader child(e->value, path + ".", d_);
    sub.visit(child);
    child.reject_unknown({});
  }

  // every key the struct did not list; `also` joins the suggestions
  void reject_unknown(const std::vector<std::string>& also) {
    std::vector<std::string> candidates = known_;
    candidates.insert(candidates.end(), also.begin(), also.end());
    for (const auto& e : map_.entries) {
      if (std::find(known_.begin(), known_.end(), e.key) != known_.end()) continue;
      d_.add(e.key_at, prefix_ + e.key, "unknown key '" + e.key + "'; " + did_you_mean(e.key, candidates));
    }
  }

 private:
  // where a failed check points: the value's node, or for a per-element check of a list, the
  // first failing element (its own line:column and path[i])
  template <class C, class T>
  static std::pair<Source, std::string> blame(const C&, const T&, const Tree& t, const std::string& path) {
    return {t.where, path};
  }
  // the first failing element of a list, for checks with first_bad()
  template <class C, class E>
  static std::pair<Source, std::string> blame_element(const C& c, const std::vector<E>& v, const Tree& t,
                                                      const std::string& path) {
    const auto i = c.first_bad(v);
    if (i < 0 || t.kind != Tree::Kind::kList || static_cast<std::size_t>(i) >= t.items.size()) return {t.where, path};
    return {t.items[static_cast<std::size_t>(i)].where, path + "[" + std::to_string(i) + "]"};
  }
  static std::pair<Source, std::string> blame(const EachPositiveCheck& c, const std::vector<std::int64_t>& v,
                                              const Tree& t, const std::string& path) {
    return blame_element(c, v, t, path);
  }
  static std::pair<Source, std::string> blame(const SbatchCheck& c, const std::vector<std::string>& v, const Tree& t,
                                              const std::string& path) {
    return blame_element(c, v, t, path);
  }

  template <class T>
  bool read(const Tree& t, const std::string& path, T& out) {
    std::string note;
    if (parse_scalar(t, out, note)) return true;
    d_.add(t.where, path, std::string("expected ") + expected_kind(&out) + ", got " + t.describe() + note);
    return false;
  }

  template <class T>
  bool read(const Tree& t, const std::string& path, std::optional<T>& out) {
    if (is_auto(t)) {
      out.reset();
      return true;
    }
    T v{};
    std::string note;
    if (parse_scalar(t, v, note)) {
      out = v;
      return true;
    }
    d_.add(t.where, path, std::string("expected ") + expected_kind(&v) + " or auto, got " + t.describe() + note);
    return false;
  }

  static const char* list_example(std::int64_t*) { return "a list of integers, e.g. [256, 256]"; }
  static const char* list_example(std::string*) { return "a list of strings, e.g. [a, b]"; }

  template <class T>
  bool read(const Tree& t, const std::string& path, std::vector<T>& out) {
    if (t.kind != Tree::Kind::kList) {
      d_.add(t.where, path,
             std::string("expected ") + list_example(static_cast<T*>(nullptr)) + ", got " + t.describe());
      return false;
    }
    bool ok = true;
    out.clear();
    for (std::size_t i = 0; i < t.items.size(); ++i) {
      T v{};
      ok = read(t.items[i], path + "[" + std::to_string(i) + "]", v) && ok;
      out.push_back(v);
    }
    return ok;
  }

  const Tree& map_;
  std::string prefix_;
  Diagnostics& d_;
  std::vector<std::string> known_;
};

// reads the fields `s.visit()` lists from the map `root` into `s` (absent keys keep their values)
// and rejects the keys it does not list; `also_known` are keys handled elsewhere (they join the
// suggestions only)
template <class S>
void read_struct(const Tree& root, S& s, Diagnostics& d, const std::vector<std::string>& also_known = {}) {
  Reader r(root, "", d);
  s.visit(r);
  r.reject_unknown(also_known);
}

// compose.cpp: the tree of a file with its includes merged in (included files first, then the
// file's own keys); problems go to `d` and the broken parts are left out
Tree compose_file(const std::string& path, Diagnostics& d);
Tree compose_string(const std::string& yaml_text, const std::string& name, Diagnostics& d);
// merges each "a.b.c=value" into `root`, in order
void apply_sets(Tree& root, const std::vector<std::string>& sets, Diagnostics& d);
// the key of a --set "a.b.c=value", trimmed; "" when it has no '=' (apply_sets reports that)
std::string set_key(const std::string& set);
// merges {a: {b: {c: value}}} for the key "a.b.c" into `root`; false (and a diagnostic at
// `where`) for a malformed key or `include`
bool set_value(Tree& root, const std::string& key, Tree value, const Source& where, Diagnostics& d);
// maps merge key by key, recursively; anything else replaces
void merge(Tree& base, Tree over);

// yaml_reader.cpp: the typed read; unset fields keep their defaults
RunConfig read_run_config(const Tree& root, Diagnostics& d);
// the steps after composing: `sets`, the algorithm preset (unless !presets), the typed read, then
// resolve() when that added no diagnostic; false when it did (the problems are in `d`)
bool finish_run_config(Tree t, const std::vector<std::string>& sets, Diagnostics& d, RunConfig& out,
                       bool presets = true);

}  // namespace caerl::config::detail

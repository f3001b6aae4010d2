// Composition: YAML files (with include:) and --set overrides into one located tree.
#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include "config/yaml_tree.h"
#include "core/strings.h"

namespace caerl::config::detail {

namespace fs = std::filesystem;

Tree Tree::map(Source where) {
  Tree t;
  t.kind = Kind::kMap;
  t.where = std::move(where);
  return t;
}

const Tree::Entry* Tree::find(const std::string& key) const {
  for (const auto& e : entries) {
    if (e.key == key) return &e;
  }
  return nullptr;
}

Tree::Entry* Tree::find(const std::string& key) {
  for (auto& e : entries) {
    if (e.key == key) return &e;
  }
  return nullptr;
}

std::string Tree::describe() const {
  switch (kind) {
    case Kind::kNull:
      return "null";
    case Kind::kMap:
      return "a map";
    case Kind::kList:
      return items.empty() ? "an empty list" : "a list";
    case Kind::kScalar:
      break;
  }
  std::string shown = text.size() > 60 ? text.substr(0, 57) + "..." : text;
  return plain ? shown : "\"" + shown + "\"";
}

void merge(Tree& base, Tree over) {
  if (base.kind != Tree::Kind::kMap || over.kind != Tree::Kind::kMap) {
    base = std::move(over);
    return;
  }
  for (auto& e : over.entries) {
    if (Tree::Entry* mine = base.find(e.key)) {
      mine->key_at = std::move(e.key_at);
      merge(mine->value, std::move(e.value));
    } else {
      base.entries.push_back(std::move(e));
    }
  }
  base.where = std::move(over.where);
}

namespace {

std::string join_path(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

Source source_of(const YAML::Mark& m, const std::string& file) { return Source{file, m.line, m.column}; }

// the values a node expands to, counted up to `limit` (then limit + 1). yaml-cpp keeps an alias
// as a second reference to its anchor's node, so nested aliases ("billion laughs") make a few
// hundred bytes expand to billions of values: every walk over the tree is bounded by this first
constexpr std::size_t kMaxYamlValues = 100'000;
std::size_t count_values(const YAML::Node& n, std::size_t limit) {
  std::size_t count = 1;
  const auto add = [&](const YAML::Node& child) {
    if (count <= limit) count += count_values(child, limit - count);
  };
  if (n.IsSequence()) {
    for (const auto& item : n) add(item);
  } else if (n.IsMap()) {
    for (const auto& kv : n) {
      add(kv.first);
      add(kv.second);
    }
  }
  return std::min(count, limit + 1);
}
// `used`: the values of the files read before this one for the same config (the files that
// include it, its earlier siblings and everything they included): the budget is one for the whole
// composition, so a chain of files each including the next twice cannot grow it exponentially
// either. Past the budget, every later file is refused without another message
bool too_large(const YAML::Node& n, const std::string& file, Diagnostics& d, std::size_t& used) {
  if (used > kMaxYamlValues) return true;  // reported already
  const std::size_t count = count_values(n, kMaxYamlValues - used);
  if (count <= kMaxYamlValues - used) {
    used += count;
    return false;
  }
  d.add(source_of(n.Mark(), file), "",
        "the YAML expands to more than " + std::to_string(kMaxYamlValues) + " values" +
            (used ? " with the files read before it for this config (nested aliases, large includes?)"
                  : " (nested aliases?)") +
            "; a config is far smaller");
  used = kMaxYamlValues + 1;
  return true;
}
bool too_large(const YAML::Node& n, const std::string& file, Diagnostics& d) {
  std::size_t used = 0;
  return too_large(n, file, d, used);
}

// yaml-cpp's parser stops at a recursion depth of 2000 (DepthGuard), ~500 levels of nesting
const char* const kTooDeep =
    "YAML syntax error: lists or maps nested too deep for yaml-cpp (~500 levels); a config is far shallower";

// Nesting deeper than this is refused where it passes the limit (yaml-cpp's own limit, ~500
// levels, reports the place it gave up, often the end of a line)
constexpr int kMaxNesting = 200;

// A streaming pass over a YAML text before any tree of it is built: it counts the nodes and the
// nesting as the parser reads them, and stops at `budget` nodes or kMaxNesting levels, so a huge
// file costs no more than its first `budget` nodes (yaml-cpp's node tree takes ~200 bytes per
// byte of a dense flow list: a 15 MiB file would take 3 GB). Syntax errors are left to the real
// parse, which words them.
struct NodeCounter : YAML::EventHandler {
  struct Stop {
    YAML::Mark mark;
    bool deep;  // the nesting, else the count
  };
  explicit NodeCounter(std::size_t b) : budget(b) {}
  void node(const YAML::Mark& m) {
    if (++count > budget) throw Stop{m, false};
  }
  void open(const YAML::Mark& m) {
    node(m);
    if (++depth > kMaxNesting) throw Stop{m, true};
  }
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t, const std::string&) override { node(m); }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(m);
  }
  void OnSequenceEnd() override { --depth; }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(m);
  }
  void OnMapEnd() override { --depth; }
  std::size_t budget, count = 0;
  int depth = 0;
};

// true (and a message in d) when `text` holds more than `budget` nodes or nests too deep
bool over_limits(const std::string& text, const std::string& name, std::size_t budget, bool after_others,
                 Diagnostics& d) {
  std::istringstream in(text);
  NodeCounter counter(budget);
  try {
    YAML::Parser parser(in);
    while (parser.HandleNextDocument(counter)) {
    }
  } catch (const NodeCounter::Stop& stop) {
    d.add(source_of(stop.mark, name), "",
          stop.deep ? "lists or maps nested deeper than " + std::to_string(kMaxNesting) +
                          " levels (here); a config is far shallower"
                    : "more than " + std::to_string(kMaxYamlValues) + " values" +
                          (after_others ? " with the files read before it for this config" : "") +
                          "; a config is far smaller");
    return true;
  } catch (const YAML::Exception&) {
    // the real parse reports it
  }
  return false;
}

// files read for one config, includes counted each time they are read: a file included twice by
// each file of a chain 30 deep is read 2^30 times
constexpr int kMaxFilesRead = 1'000;

// the located copy of a yaml-cpp node; `path` names it in messages
Tree convert(const YAML::Node& n, const std::string& file, const std::string& path, Diagnostics& d) {
  Tree t;
  t.where = source_of(n.Mark(), file);
  switch (n.Type()) {
    case YAML::NodeType::Scalar:
      t.kind = Tree::Kind::kScalar;
      t.text = n.Scalar();
      // yaml-cpp tags plain scalars "?", quoted ones "!", explicit tags verbatim
      t.plain = n.Tag() == "?";
      break;
    case YAML::NodeType::Sequence: {
      t.kind = Tree::Kind::kList;
      std::size_t i = 0;
      for (const auto& item : n) {
        t.items.push_back(convert(item, file, path + "[" + std::to_string(i++) + "]", d));
      }
      break;
    }
    case YAML::NodeType::Map:
      t.kind = Tree::Kind::kMap;
      for (auto it = n.begin(); it != n.end(); ++it) {
        const Source key_at = source_of(it->first.Mark(), file);
        if (!it->first.IsScalar()) {
          d.add(key_at, path, "expected a plain key, got " + convert(it->first, file, path, d).describe());
          continue;
        }
        const std::string key = it->first.Scalar();
        const std::string key_path = join_path(path, key);
        if (const Tree::Entry* first = t.find(key)) {
          d.add(key_at, key_path, "duplicate key (first set at line " + std::to_string(first->key_at.line + 1) + ")");
          continue;
        }
        Tree::Entry e{key, key_at, convert(it->second, file, key_path, d)};
        // an empty value ("key:" then a newline) is marked where the next token starts
        if (e.value.kind == Tree::Kind::kNull && e.value.where.line != key_at.line) {
          e.value.where = key_at;
        }
        t.entries.push_back(std::move(e));
      }
      break;
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      break;
  }
  return t;
}

void restamp(Tree& t, const Source& where) {
  t.where = where;
  for (auto& item : t.items) restamp(item, where);
  for (auto& e : t.entries) {
    e.key_at = where;
    restamp(e.value, where);
  }
}

// true when the quoted scalar whose opening quote is at text[pos] is closed before the end of
// the text (YAML escapes: \" in double quotes, '' in single quotes); true as well when text[pos]
// is no quote (nothing to check)
bool quote_closed(const std::string& text, std::size_t pos) {
  if (pos >= text.size() || (text[pos] != '"' && text[pos] != '\'')) return true;
  const char q = text[pos];
  for (std::size_t i = pos + 1; i < text.size(); ++i) {
    if (q == '"' && text[i] == '\\') {
      ++i;
    } else if (text[i] == q) {
      if (q == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
        ++i;
      } else {
        return true;
      }
    }
  }
  return false;
}

// yaml-cpp 0.7 ends a quoted scalar that is never closed at the end of the file, silently
// swallowing every line after it into the string: report it at the opening quote
// (true: found one; the file is then treated like one with a syntax error)
bool check_quotes(const YAML::Node& n, const std::string& text, const std::string& file, Diagnostics& d) {
  if (n.IsScalar()) {
    const YAML::Mark m = n.Mark();
    if (n.Tag() != "?" && m.pos >= 0 && !quote_closed(text, static_cast<std::size_t>(m.pos))) {
      d.add(source_of(m, file), "", "unclosed quote: this quoted string runs to the end of the file");
      return true;
    }
  } else if (n.IsSequence()) {
    for (const auto& item : n) {
      if (check_quotes(item, text, file, d)) return true;
    }
  } else if (n.IsMap()) {
    for (const auto& kv : n) {
      if (check_quotes(kv.first, text, file, d) || check_quotes(kv.second, text, file, d)) return true;
    }
  }
  return false;
}

// the text of a config file, at most 16 MiB. Includes must be regular files (a device or a FIFO
// would block or never end); the file named on the command line may also be a pipe, e.g. a
// process substitution `<(...)` (the size cap ends /dev/zero-like streams)
bool read_text(const std::string& path, bool regular_only, std::string& out, std::string& why) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    why = "no such file";
    return false;
  }
  if (fs::is_directory(path, ec)) {
    why = "is a directory";
    return false;
  }
  if (regular_only && !fs::is_regular_file(path, ec)) {
    why = "not a regular file";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    why = std::strerror(errno);
    return false;
  }
  constexpr std::size_t kMaxBytes = 16u << 20;
  std::string text;
  char buf[1 << 16];
  errno = 0;
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxBytes) {
      why = "larger than 16 MiB: not a config file";
      return false;
    }
  }
  // a read error is not the end of the file (e.g. EIO): the text would be cut short
  if (in.bad()) {
    why = std::string("read error: ") + (errno != 0 ? std::strerror(errno) : "unknown");
    return false;
  }
  out = std::move(text);
  return true;
}

// an include relative to the directory of the including file
std::string include_path(const std::string& includer, const std::string& path) {
  fs::path p(path);
  if (p.is_relative()) p = fs::path(includer).parent_path() / p;
  return p.lexically_normal().generic_string();
}

// identity of a file for cycle detection (symlinks, "a/../b")
std::string identity(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(path, ec);
  if (ec) p = fs::absolute(path, ec).lexically_normal();
  return p.generic_string();
}

class Composer {
 public:
  explicit Composer(Diagnostics& d) : d_(d) {}

  // `from`: the include: entry naming the file, or null for the config file itself
  Tree file(const std::string& path, const Source* from) {
    if (++files_read_ > kMaxFilesRead) {
      if (files_read_ == kMaxFilesRead + 1 && from) {
        d_.add(*from, "include",
               "more than " + std::to_string(kMaxFilesRead) +
                   " files read for one config (a file included from several places in a deep chain of "
                   "includes?); not reading '" +
                   path + "' or any file after it");
      }
      return Tree::map(Source{path});
    }
    d_.open(path);
    std::string text, why;
    if (!read_text(path, from != nullptr, text, why)) {
      if (from) {
        d_.add(*from, "include", "cannot read '" + path + "': " + why);
      } else {
        d_.add(Source{path}, "", "cannot read the config file: " + why);
      }
      return Tree::map(Source{path});
    }
    stack_.push_back({identity(path), path});
    Tree t = text_tree(text, path);
    stack_.pop_back();
    return t;
  }

  Tree text_tree(const std::string& text, const std::string& name) {
    // yaml-cpp's messages would carry the byte itself (and a terminal shows nothing); UTF-16 and
    // UTF-32 files (a byte-order mark first) are NUL-rich by nature and yaml-cpp reads them
    const bool wide_bom = text.rfind("\xFF\xFE", 0) == 0 || text.rfind("\xFE\xFF", 0) == 0 ||
                          text.rfind(std::string("\0\0\xFE\xFF", 4), 0) == 0;
    if (const auto nul = text.find('\0'); nul != std::string::npos && !wide_bom) {
      const auto line = std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(nul), '\n');
      const auto bol = text.rfind('\n', nul);
      const auto col = static_cast<int>(bol == std::string::npos ? nul : nul - bol - 1);
      d_.add(Source{name, static_cast<int>(line), col}, "", "a NUL byte: not a YAML text file");
      return Tree::map(Source{name});
    }
    if (values_read_ > kMaxYamlValues) return Tree::map(Source{name});  // reported already
    if (over_limits(text, name, kMaxYamlValues - values_read_, values_read_ > 0, d_)) {
      values_read_ = kMaxYamlValues + 1;
      return Tree::map(Source{name});
    }
    std::vector<YAML::Node> docs;
    try {
      docs = YAML::LoadAll(text);
    } catch (const std::bad_alloc&) {
      d_.add(Source{name}, "",
             "out of memory while parsing it (" + std::to_string(text.size()) + " bytes); a config is far smaller");
      return Tree::map(Source{name});
    } catch (const YAML::DeepRecursion& e) {  // its message is yaml-cpp's "bad file"
      d_.add(source_of(e.mark, name), "", kTooDeep);
      return Tree::map(Source{name});
    } catch (const YAML::Exception& e) {
      // YAML forbids tabs in indentation; yaml-cpp's message ("illegal map value") does not say so
      bool tab_indent = false;  // a tab among a line's leading blanks
      for (std::size_t i = 0; i < text.size() && !tab_indent; ++i) {
        if (i > 0 && text[i - 1] != '\n') continue;
        for (std::size_t j = i; j < text.size() && (text[j] == ' ' || text[j] == '\t'); ++j) {
          if (text[j] == '\t') tab_indent = true;
        }
      }
      d_.add(
          source_of(e.mark, name), "",
          "YAML syntax error: " + e.msg + (tab_indent ? " (the file indents with tabs: YAML allows spaces only)" : ""));
      return Tree::map(Source{name});
    }
    // YAML::Load would drop every document after the first without a word
    if (docs.size() > 1) {
      d_.add(source_of(docs[1].Mark(), name), "",
             "expected one YAML document, got " + std::to_string(docs.size()) + " (a second '---'?)");
    }
    const YAML::Node node = docs.empty() ? YAML::Node() : docs[0];
    if (too_large(node, name, d_, values_read_) || check_quotes(node, text, name, d_)) return Tree::map(Source{name});
    Tree t = convert(node, name, "", d_);
    if (t.kind == Tree::Kind::kNull) return Tree::map(Source{name});  // an empty file
    if (t.kind != Tree::Kind::kMap) {
      d_.add(t.where, "", "expected a map of keys at the top level, got " + t.describe());
      return Tree::map(Source{name});
    }

    // included files first, in the order listed, then this file's own keys
    Tree out = Tree::map(t.where);
    for (auto it = t.entries.begin(); it != t.entries.end(); ++it) {
      if (it->key != "include") continue;
      for (const Tree* item : include_items(it->value)) {
        const std::string path = include_path(name, item->text);
        if (in_cycle(path, item->where)) continue;
        merge(out, file(path, &item->where));
      }
      t.entries.erase(it);
      break;
    }
    merge(out, std::move(t));
    return out;
  }

 private:
  // `include: a.yaml` or `include: [a.yaml, b.yaml]`
  std::vector<const Tree*> include_items(const Tree& v) {
    std::vector<const Tree*> items;
    const auto take = [&](const Tree& item) {
      if (item.kind == Tree::Kind::kScalar && !item.text.empty()) {
        items.push_back(&item);
      } else {
        d_.add(item.where, "include", "expected a file path, got " + item.describe());
      }
    };
    if (v.kind == Tree::Kind::kList) {
      for (const Tree& item : v.items) take(item);
    } else if (v.kind == Tree::Kind::kScalar) {
      take(v);
    } else {
      d_.add(v.where, "include", "expected a file path or a list of paths, got " + v.describe());
    }
    return items;
  }

  bool in_cycle(const std::string& path, const Source& from) {
    const std::string id = identity(path);
    for (std::size_t i = 0; i < stack_.size(); ++i) {
      if (stack_[i].first != id) continue;
      std::vector<std::string> chain;
      for (std::size_t j = i; j < stack_.size(); ++j) chain.push_back(stack_[j].second);
      chain.push_back(path);
      d_.add(from, "include", "include cycle: " + join(chain, " -> "));
      return true;
    }
    return false;
  }

  Diagnostics& d_;
  std::vector<std::pair<std::string, std::string>> stack_;  // {identity, path as opened}
  int files_read_ = 0;
  std::size_t values_read_ = 0;  // over all the files read, for too_large()
};

}  // namespace

Tree compose_file(const std::string& path, Diagnostics& d) { return Composer(d).file(path, nullptr); }

Tree compose_string(const std::string& yaml_text, const std::string& name, Diagnostics& d) {
  d.open(name);
  return Composer(d).text_tree(yaml_text, name);
}

bool set_value(Tree& root, const std::string& key, Tree value, const Source& where, Diagnostics& d) {
  const std::vector<std::string> parts = split(key, '.');
  bool well_formed = true;
  for (const auto& p : parts) well_formed = well_formed && !p.empty();
  if (!well_formed) {
    d.add(where, "", "expected a key path like algo.tau, got '" + key + "'");
    return false;
  }
  if (parts[0] == "include") {
    d.add(where, "include", "includes go in a config file, not in --set or a sweep axis");
    return false;
  }
  // {a: {b: {c: value}}}, merged like one more file
  Tree over = Tree::map(where);
  Tree* at = &over;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    at->entries.push_back(Tree::Entry{parts[i], where, Tree::map(where)});
    at = &at->entries.back().value;
  }
  at->entries.push_back(Tree::Entry{parts.back(), where, std::move(value)});
  merge(root, std::move(over));
  return true;
}

std::string set_key(const std::string& set) {
  const auto eq = set.find('=');
  return eq == std::string::npos ? std::string() : trim(set.substr(0, eq));
}

void apply_sets(Tree& root, const std::vector<std::string>& sets, Diagnostics& d) {
  for (const std::string& set : sets) {
    const Source where{"--set " + set};
    d.open(where.file);
    const auto eq = set.find('=');
    if (eq == std::string::npos) {
      d.add(where, "", "expected key=value, e.g. --set algo.tau=0.01");
      continue;
    }
    const std::string key = set_key(set);
    YAML::Node node;
    try {
      // LoadAll: YAML::Load would drop a second document ("a --- b") without a word
      const std::vector<YAML::Node> docs = YAML::LoadAll(set.substr(eq + 1));
      if (docs.size() > 1) {
        d.add(where, key, "expected one YAML value, got " + std::to_string(docs.size()) + " documents (a '---'?)");
        continue;
      }
      if (!docs.empty()) node = docs[0];
      // a plain value ending in ':' ("position+missing:") reads as a one-key map with no value:
      // taken as the text it is, so the key's own check says what the value lacks
      const std::string raw = trim(set.substr(eq + 1));
      if (node.IsMap() && node.size() == 1 && node.begin()->second.IsNull() && !raw.empty() && raw.back() == ':' &&
          raw.find_first_of("{}[]\"'#&*!|>%@` ") == std::string::npos) {
        node = YAML::Node(raw);
      }
    } catch (const YAML::DeepRecursion&) {
      d.add(where, key, kTooDeep);
      continue;
    } catch (const YAML::Exception& e) {
      d.add(where, key, "YAML syntax error in the value: " + e.msg);
      continue;
    }
    if (too_large(node, where.file, d)) continue;
    Tree value = convert(node, where.file, key, d);
    restamp(value, where);
    set_value(root, key, std::move(value), where, d);
  }
}

}  // namespace caerl::config::detail

// Writing a RunConfig as YAML through visit(), and its hash (declared in config/yaml_reader.h).
#include <algorithm>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "config/checks.h"
#include "config/yaml_reader.h"
#include "core/strings.h"

namespace caerl::config {

namespace {

// a plain scalar that every YAML reader takes for this same string
bool plain_ok(const std::string& s) {
  static const std::vector<std::string> reserved = {
      "null", "Null", "NULL", "true", "True", "TRUE", "false", "False", "FALSE", "yes", "Yes", "YES", "no",
      "No",   "NO",   "on",   "On",   "ON",   "off",  "Off",   "OFF",   "y",     "Y",   "n",   "N",   "auto"};
  if (s.empty()) return false;
  const auto letter = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); };
  if (!letter(s[0]) && s[0] != '_' && s[0] != '/') return false;
  for (char c : s) {
    const bool ok =
        letter(c) || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '/' || c == '+' || c == ':' || c == '-';
    if (!ok) return false;
  }
  if (s.back() == ':') return false;
  for (const auto& r : reserved) {
    if (s == r) return false;
  }
  return true;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (u < 0x20 || u == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(u));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

[[maybe_unused]] std::string format(bool v) { return v ? "true" : "false"; }  // no bool field yet
std::string format(std::int64_t v) { return std::to_string(v); }
std::string format(double v) {
  std::string s = format_double(v);
  // "1" would read as an integer elsewhere: keep doubles visibly floating-point
  if (s.find_first_not_of("-0123456789") == std::string::npos) s += ".0";
  return s;
}
std::string format(const std::string& v) { return plain_ok(v) ? v : quoted(v); }
std::string format(const std::vector<std::int64_t>& v) {
  std::vector<std::string> items;
  for (std::int64_t x : v) items.push_back(format(x));
  return "[" + join(items) + "]";
}
template <class T>
std::string format(const std::optional<T>& v) {
  return v ? format(*v) : "null";
}

class Writer {
 public:
  Writer(bool docs, std::vector<std::string> skip) : docs_(docs), skip_(std::move(skip)) {}

  template <class T>
  void field(const char* name, T& ref, const char* doc) {
    emit(name, format(ref), doc, "");
  }
  template <class T, class C>
  void field(const char* name, T& ref, const char* doc, const C& check) {
    emit(name, format(ref), doc, check.describe());
  }
  template <class S>
  void section(const char* name, S& sub, const char* doc) {
    if (docs_ && prefix_.empty() && !out_.empty()) out_ += '\n';
    comment(doc);
    out_ += pad() + name + ":\n";
    const std::string saved = prefix_;
    prefix_ += std::string(name) + ".";
    sub.visit(*this);
    prefix_ = saved;
  }

  std::string str() && { return std::move(out_); }

 private:
  void emit(const char* name, const std::string& value, const std::string& doc, const std::string& constraint) {
    if (std::find(skip_.begin(), skip_.end(), prefix_ + name) != skip_.end()) return;
    comment(constraint.empty() ? doc : doc + "; " + constraint);
    out_ += pad() + name + ": " + value + "\n";
  }
  void comment(const std::string& text) {
    if (!docs_ || text.empty()) return;
    for (const auto& line : split(text, '\n')) out_ += pad() + "# " + line + "\n";
  }
  std::string pad() const {
    std::size_t depth = 0;
    for (char c : prefix_) depth += c == '.' ? 1 : 0;
    return std::string(2 * depth, ' ');
  }

  bool docs_;
  std::vector<std::string> skip_;  // key paths left out
  std::string prefix_;
  std::string out_;
};

// settings that do not change a run's results, so a checkpoint resumes under any value of them:
// the budget (a run may be extended), whether the twin critics run on one thread or two (the
// same arithmetic either way), and how often the run checkpoints and prints its progress.
// Checkpoints hashed under an older rule (one under which the intervals counted) or before a
// field existed carry their config, which the trainer compares with first_difference instead
// (train/trainer.cpp)
const std::vector<std::string> kNotHashed = {"train.total_steps", "train.critic_threads", "train.checkpoint_every",
                                             "train.log_every"};

std::string write(const RunConfig& c, bool with_docs, const std::vector<std::string>& skip) {
  RunConfig copy = c;  // visit() is not const
  Writer w(with_docs, skip);
  copy.visit(w);
  return std::move(w).str();
}

}  // namespace

std::string to_yaml(const RunConfig& c, bool with_docs) { return write(c, with_docs, {}); }

std::uint64_t config_hash(const RunConfig& c) {
  const std::string text = write(c, false, kNotHashed);
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64 offset basis
  for (char ch : text) {
    h ^= static_cast<unsigned char>(ch);
    h *= 1099511628211ull;  // FNV-1a 64 prime
  }
  return h;
}

std::string first_difference(const RunConfig& a, const RunConfig& b, const std::string& a_label,
                             const std::string& b_label) {
  // the texts config_hash hashes (kNotHashed left out): the same keys in the same order, two
  // spaces per level, a section as "key:" alone on its line, every value on one line
  std::istringstream ta(write(a, false, kNotHashed)), tb(write(b, false, kNotHashed));
  // the end of a line's key: its first ": ", or the ':' closing a section line
  auto key_end = [](const std::string& line) {
    const std::size_t sep = line.find(": ");
    return sep != std::string::npos ? sep : line.find(':');
  };
  std::string la, lb;
  std::vector<std::string> keys;  // the sections enclosing the current line
  while (std::getline(ta, la) && std::getline(tb, lb)) {
    const std::size_t indent = la.find_first_not_of(' ');
    const std::size_t colon = key_end(la);
    if (indent == std::string::npos || colon == std::string::npos) continue;
    keys.resize(std::min(keys.size(), indent / 2));
    const std::string key = la.substr(indent, colon - indent);
    if (colon + 1 >= la.size()) {  // a section: its keys follow, indented
      keys.push_back(key);
      continue;
    }
    std::string dotted;
    for (const auto& k : keys) dotted += k + ".";
    dotted += key;
    if (la != lb) {
      return dotted + ": " + a_label + " " + trim(la.substr(colon + 1)) + ", " + b_label + " " +
             trim(lb.substr(key_end(lb) + 1));
    }
  }
  return "";
}

}  // namespace caerl::config

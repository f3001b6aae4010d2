// The report's number and text formatting, shared by its model and its renderers (internal).
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "core/strings.h"

namespace caerl::report {

// a CSV field (RFC 4180): quoted when it holds a comma, a quote or a line break
inline std::string csv_field(const std::string& v) {
  if (v.find_first_of(",\"\n\r") == std::string::npos) return v;
  std::string q = "\"";
  for (char ch : v) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

inline std::string num(double v, int digits = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// 600, 36,025 -> "36.0k" is too coarse for a step count, so: exact below 10,000 ("4,321"),
// then k with one decimal only where it is exact ("36k", "36.5k", else "36,025"), M likewise
inline std::string steps_short(std::int64_t s) {
  if (s >= 1000000 && s % 100000 == 0) return num(static_cast<double>(s) / 1e6, s % 1000000 ? 1 : 0) + "M";
  if (s >= 1000 && s % 100 == 0) return num(static_cast<double>(s) / 1e3, s % 1000 ? 1 : 0) + "k";
  return with_commas(s);
}

// LaTeX text-mode escape of a name (algorithm groups, env ids, observation models)
inline std::string tex_text(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '_':
      case '&':
      case '%':
      case '#':
      case '$':
      case '{':
      case '}':
        out += '\\';
        out += ch;
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '\\':
        out += "\\textbackslash{}";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

}  // namespace caerl::report

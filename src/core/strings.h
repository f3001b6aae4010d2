// Small string helpers shared by the registries and the config layer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace caerl {

// Levenshtein distance
std::size_t edit_distance(const std::string& a, const std::string& b);
// the candidate nearest to `word`, or "" when none is reasonably close
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);
// "a, b, c"
std::string join(const std::vector<std::string>& items, const std::string& sep = ", ");
// splits on `sep`, keeping empty fields
std::vector<std::string> split(const std::string& s, char sep);
std::string trim(const std::string& s);
// the one number grammar of every input caerl reads (configs, CSV files, status and timing
// files, --set values): an optional sign, decimal digits with an optional point, an optional
// exponent: 1, -0.5, .5, 2., 1e-3. No hex floats (0x0.8), no spaces, no digit separators.
bool is_decimal_number(const std::string& s);
// the whole of `s` as an integer / a number in that grammar ("300junk", "0x10" and "" are not;
// "nan", "inf" and 1e999 read as numbers, for callers that check finiteness to name them)
bool parse_int(const std::string& s, std::int64_t& v);
bool parse_double(const std::string& s, double& v);
// `s` safe to echo to a terminal: printable ASCII as it is, every other byte as \xHH, at most
// `max` characters of `s` (then "...")
std::string printable(const std::string& s, std::size_t max = 80);
// "unknown X 'foo'; did you mean 'fob'? known: a, b" pieces
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

// "12m05s" below an hour, "3h07m" above; "?" for negative or non-finite seconds
std::string format_duration(double seconds);
// v with `digits` digits after the point ("%.*f")
std::string format_fixed(double v, int digits);

// 1234567 -> "1,234,567"
std::string with_commas(long long v);

// one POSIX shell word: 'it'\''s' (single quotes, each ' written as '\'')
std::string shell_quote(const std::string& s);

}  // namespace caerl

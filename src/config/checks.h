// The value checks of the config fields (schema.h). Each check is a small value type with
//   std::string operator()(const T& value) const   // "" when the value is fine, else the message
//   std::string describe() const                   // "in (0, 1]", for the docs comments
// for the field types it supports only, so a check attached to a field of the wrong type fails
// to compile. Messages read after the key path:
//   algo.tau: expected a number in (0, 1], got 1.5
//   algo.name: unknown value 'td4'; did you mean 'td3'? known: td3, fw_td3
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace caerl::config {

// the shortest of %.15g, %.16g, %.17g that reads back to the same double; ".inf", "-.inf" and
// ".nan" (YAML's spellings) for the non-finite values
std::string format_double(double v);

// which ends of an interval are excluded
enum class Bounds {
  kClosed,     // [lo, hi]
  kLeftOpen,   // (lo, hi]
  kRightOpen,  // [lo, hi)
  kOpen,       // (lo, hi)
};

// a bound on a number: an integer field or a floating-point one
class NumberCheck {
 public:
  NumberCheck(std::optional<double> lo, bool lo_open, std::optional<double> hi, bool hi_open)
      : lo_(lo), hi_(hi), lo_open_(lo_open), hi_open_(hi_open) {}

  std::string operator()(std::int64_t v) const;
  std::string operator()(double v) const;
  std::string describe() const;  // "> 0", ">= -1", "in (0, 1]"

 private:
  bool holds(double v) const;
  std::string expectation(const char* kind) const;

  std::optional<double> lo_, hi_;
  bool lo_open_, hi_open_;
};

// a string out of a fixed list
class ChoiceCheck {
 public:
  explicit ChoiceCheck(std::vector<std::string> choices) : choices_(std::move(choices)) {}
  std::string operator()(const std::string& v) const;
  std::string describe() const;  // "one of: a, b"

 private:
  std::vector<std::string> choices_;
};

// every element of an integer list is > 0 (layer sizes)
class EachPositiveCheck {
 public:
  std::string operator()(const std::vector<std::int64_t>& v) const;
  // the index of the first element that fails, -1 if none (the reader points there)
  std::ptrdiff_t first_bad(const std::vector<std::int64_t>& v) const;
  std::string describe() const { return "each > 0"; }
};

// a non-empty name usable as one path component: [A-Za-z0-9_.-], not "." or ".."
class IdentifierCheck {
 public:
  std::string operator()(const std::string& v) const;
  std::string describe() const { return "a name of letters, digits, '_', '.', '-'"; }
};

// a value written into an #SBATCH line: a word (kWord: non-empty, kOptionalWord: may be empty =
// not written) has no whitespace, as a space would end sbatch's value and a line break start
// another directive; an option line (kLine, each of sweep.slurm.extra) starts with '-' and has no
// line break
class SbatchCheck {
 public:
  enum class Kind { kWord, kOptionalWord, kLine };
  explicit SbatchCheck(Kind kind) : kind_(kind) {}
  std::string operator()(const std::string& v) const;
  std::string operator()(const std::vector<std::string>& v) const;
  std::ptrdiff_t first_bad(const std::vector<std::string>& v) const;
  std::string describe() const;

 private:
  Kind kind_;
};

// an observation model: full|position|velocity[+flicker:P][+noise:S][+missing:P]
// (envs/observation.h; the syntax is the same for every env)
class ObservationModelCheck {
 public:
  std::string operator()(const std::string& v) const;
  std::string describe() const { return ""; }
};

// > 0
NumberCheck positive();
// >= x; integer literals give an integer bound (at_least(-1)), doubles a real one (at_least(0.0))
NumberCheck at_least(double x);
template <class I, std::enable_if_t<std::is_integral_v<I>, int> = 0>
NumberCheck at_least(I x) {
  return at_least(static_cast<double>(x));
}
// lo .. hi with the ends given by `bounds`
NumberCheck in_range(double lo, double hi, Bounds bounds = Bounds::kClosed);
ChoiceCheck one_of(std::vector<std::string> choices);
// caerl::envs::env_ids()
ChoiceCheck one_of_env_ids();
// config::algo_ids() (the registered algorithms)
ChoiceCheck one_of_algo_ids();
EachPositiveCheck each_positive();
IdentifierCheck identifier();
ObservationModelCheck observation_model();
SbatchCheck sbatch_word(bool optional = false);
SbatchCheck sbatch_line();

}  // namespace caerl::config

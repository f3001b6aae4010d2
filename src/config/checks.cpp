#include "config/checks.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "config/algo_traits.h"
#include "core/error.h"
#include "core/strings.h"
#include "envs/env.h"
#include "envs/observation.h"
#include "envs/registry.h"

namespace caerl::config {

std::string format_double(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[32];
  for (int precision : {15, 16, 17}) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

bool NumberCheck::holds(double v) const {
  if (!std::isfinite(v)) return false;  // no setting has a meaningful infinite value
  if (lo_ && (lo_open_ ? !(v > *lo_) : !(v >= *lo_))) return false;
  if (hi_ && (hi_open_ ? !(v < *hi_) : !(v <= *hi_))) return false;
  return true;
}

std::string NumberCheck::describe() const {
  if (lo_ && hi_) {
    return std::string("in ") + (lo_open_ ? "(" : "[") + format_double(*lo_) + ", " + format_double(*hi_) +
           (hi_open_ ? ")" : "]");
  }
  if (lo_) return (lo_open_ ? "> " : ">= ") + format_double(*lo_);
  if (hi_) return (hi_open_ ? "< " : "<= ") + format_double(*hi_);
  return "";
}

std::string NumberCheck::expectation(const char* kind) const {
  // only bounded below: say that infinity is out too (".inf" passes "> 0")
  const bool say_finite = !hi_ && kind[0] == 'n';
  const std::string article = say_finite ? "a " : kind[0] == 'i' ? "an " : "a ";
  const std::string what = (say_finite ? "finite " : "") + std::string(kind);
  // "a positive integer" reads better than "an integer > 0"
  if (lo_ && !hi_ && lo_open_ && *lo_ == 0.0) return "a positive " + what;
  return article + what + " " + describe();
}

std::string NumberCheck::operator()(std::int64_t v) const {
  if (holds(static_cast<double>(v))) return {};
  return "expected " + expectation("integer") + ", got " + std::to_string(v);
}

std::string NumberCheck::operator()(double v) const {
  if (holds(v)) return {};
  return "expected " + expectation("number") + ", got " + format_double(v);
}

std::string ChoiceCheck::operator()(const std::string& v) const {
  for (const auto& c : choices_) {
    if (c == v) return {};
  }
  return "unknown value '" + v + "'; " + did_you_mean(v, choices_);
}

std::string ChoiceCheck::describe() const { return "one of: " + join(choices_); }

std::ptrdiff_t EachPositiveCheck::first_bad(const std::vector<std::int64_t>& v) const {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] <= 0) return static_cast<std::ptrdiff_t>(i);
  }
  return -1;
}

std::string EachPositiveCheck::operator()(const std::vector<std::int64_t>& v) const {
  const auto i = first_bad(v);
  if (i < 0) return {};
  return "expected a positive integer, got " + std::to_string(v[static_cast<std::size_t>(i)]);
}

std::string IdentifierCheck::operator()(const std::string& v) const {
  const char* expected = "expected a non-empty name of letters, digits, '_', '.', '-'";
  if (v.empty()) return std::string(expected) + ", got an empty string";
  for (char ch : v) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' ||
                    ch == '.' || ch == '-';
    if (!ok) return std::string(expected) + ", got '" + v + "'";
  }
  // it becomes a directory name
  if (v == "." || v == "..") return std::string(expected) + " other than '.' and '..', got '" + v + "'";
  return {};
}

std::string ObservationModelCheck::operator()(const std::string& v) const {
  try {
    // the syntax does not depend on the env: any spec will do
    envs::ObsModel::parse(v, envs::EnvSpec{});
  } catch (const Error& e) {
    // drop ObsModel's own "observation model '...': " context: the key path says it
    std::string msg = e.what();
    const std::string ctx = "observation model '" + v + "': ";
    if (msg.compare(0, ctx.size(), ctx) == 0) msg.erase(0, ctx.size());
    return msg;
  }
  return {};
}

NumberCheck positive() { return NumberCheck(0.0, true, std::nullopt, false); }
NumberCheck at_least(double x) { return NumberCheck(x, false, std::nullopt, false); }

NumberCheck in_range(double lo, double hi, Bounds bounds) {
  const bool lo_open = bounds == Bounds::kLeftOpen || bounds == Bounds::kOpen;
  const bool hi_open = bounds == Bounds::kRightOpen || bounds == Bounds::kOpen;
  return NumberCheck(lo, lo_open, hi, hi_open);
}

ChoiceCheck one_of(std::vector<std::string> choices) { return ChoiceCheck(std::move(choices)); }
ChoiceCheck one_of_env_ids() { return ChoiceCheck(envs::env_ids()); }
ChoiceCheck one_of_algo_ids() { return ChoiceCheck(algo_ids()); }
EachPositiveCheck each_positive() { return {}; }
std::string SbatchCheck::describe() const {
  switch (kind_) {
    case Kind::kWord:
      return "a non-empty value without spaces or line breaks";
    case Kind::kOptionalWord:
      return "a value without spaces or line breaks";
    case Kind::kLine:
      return "each an sbatch option ('--qos=long') without line breaks";
  }
  return "";
}

std::string SbatchCheck::operator()(const std::string& v) const {
  const std::string expected = "expected " + describe();
  if (kind_ == Kind::kLine) {
    if (v.empty() || v[0] != '-' || v.find_first_of("\n\r") != std::string::npos) {
      return "expected an sbatch option ('--qos=long') without line breaks, got '" + v + "'";
    }
    // the options the job script sets itself: a later line would override them (sbatch takes
    // the last), and caerl relies on them (the job name finds its queued tasks, the output path
    // its logs, the signal its checkpoint before the time limit)
    struct Own {
      const char* name;
      char short_name;
      const char* instead;
    };
    static const Own kOwn[] = {
        {"--job-name", 'J', "the jobs are named caerl-<experiment>, by which a re-run finds its queued tasks"},
        {"--array", 'a', "caerl writes the array, one task per run (--jobs N sets its %N limit)"},
        {"--ntasks", 'n', "each task is one process"},
        {"--cpus-per-task", 'c', "caerl asks for train.threads x train.critic_threads"},
        {"--mem", '\0', "use sweep.slurm.mem"},
        {"--time", 't', "use sweep.slurm.time"},
        {"--partition", 'p', "use sweep.slurm.partition"},
        {"--account", 'A', "use sweep.slurm.account"},
        {"--output", 'o', "each task's log is slurm/%A_%a.out"},
        {"--signal", '\0', "caerl asks for B:TERM@120, to checkpoint before the time limit"},
    };
    const std::string option = v.substr(0, v.find_first_of("= \t"));
    for (const Own& o : kOwn) {
      const std::string name = o.name;
      // sbatch also takes an unambiguous prefix of a long option, and a short one's value attached
      const bool long_match = option.size() > 3 && name.compare(0, option.size(), option) == 0;
      const bool short_match = o.short_name && v.size() >= 2 && v[0] == '-' && v[1] == o.short_name;
      if (long_match || short_match) {
        return "'" + v + "' sets " + name + ", which the job script sets itself: " + o.instead;
      }
    }
    return {};
  }
  if (v.empty() && kind_ == Kind::kWord) return expected + ", got an empty string";
  if (v.find_first_of(" \t\n\r\v\f") != std::string::npos) return expected + ", got '" + v + "'";
  return {};
}

std::ptrdiff_t SbatchCheck::first_bad(const std::vector<std::string>& v) const {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!(*this)(v[i]).empty()) return static_cast<std::ptrdiff_t>(i);
  }
  return -1;
}

std::string SbatchCheck::operator()(const std::vector<std::string>& v) const {
  const auto i = first_bad(v);
  return i < 0 ? std::string() : (*this)(v[static_cast<std::size_t>(i)]);
}

SbatchCheck sbatch_word(bool optional) {
  return SbatchCheck(optional ? SbatchCheck::Kind::kOptionalWord : SbatchCheck::Kind::kWord);
}
SbatchCheck sbatch_line() { return SbatchCheck(SbatchCheck::Kind::kLine); }

IdentifierCheck identifier() { return {}; }
ObservationModelCheck observation_model() { return {}; }

}  // namespace caerl::config

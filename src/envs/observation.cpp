#include "envs/observation.h"

#include <cmath>
#include <cstdlib>

#include "core/error.h"
#include "core/strings.h"

namespace caerl::envs {

namespace {

IndexRange range_of(const EnvSpec& spec, ObsModel::Base base) {
  switch (base) {
    case ObsModel::Base::kPosition:
      return spec.position;
    case ObsModel::Base::kVelocity:
      return spec.velocity;
    case ObsModel::Base::kFull:
      break;
  }
  return {0, spec.obs_dim};
}

// the number grammar of every caerl input (core/strings.h): decimal, finite
double parse_number(const std::string& s, bool& ok) {
  double v = 0.0;
  ok = is_decimal_number(s) && parse_double(s, v) && std::isfinite(v);
  return v;
}

}  // namespace

std::vector<std::string> ObsModel::base_names() { return {"full", "position", "velocity"}; }

int obs_dim(const EnvSpec& spec, ObsModel::Base base) { return range_of(spec, base).size; }

ObsModel ObsModel::parse(const std::string& text, const EnvSpec& spec) {
  const std::string ctx = "observation model '" + text + "'";
  const std::vector<std::string> parts = split(text, '+');
  ObsModel m;
  m.text_ = text;

  const std::string base = trim(parts[0]);
  const auto bases = base_names();
  if (base == "full") {
    m.base_ = Base::kFull;
  } else if (base == "position") {
    m.base_ = Base::kPosition;
  } else if (base == "velocity") {
    m.base_ = Base::kVelocity;
  } else {
    throw Error(ctx, "unknown base '" + base + "'; " + did_you_mean(base, bases) +
                         " (then optional +flicker:P, +noise:S, +missing:P)");
  }
  const IndexRange r = range_of(spec, m.base_);
  for (int i = 0; i < r.size; ++i) m.indices_.push_back(r.begin + i);

  const std::vector<std::string> kinds = {"flicker", "noise", "missing"};
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::string part = trim(parts[i]);
    const auto colon = part.find(':');
    const std::string name = trim(part.substr(0, colon));
    if (name != "flicker" && name != "noise" && name != "missing") {
      throw Error(ctx, "unknown corruption '" + name + "'; " + did_you_mean(name, kinds));
    }
    if (colon == std::string::npos) {
      throw Error(ctx, "'" + name + "' needs a value, e.g. '" + name + ":0.1'");
    }
    bool ok = false;
    const double v = parse_number(trim(part.substr(colon + 1)), ok);
    if (!ok) throw Error(ctx, "'" + part + "': expected a number after ':'");
    Corruption c{Corruption::Kind::kNoise, v};
    if (name == "noise") {
      CAERL_CHECK(v >= 0.0, ctx, ": noise standard deviation must be >= 0, got ", v);
    } else {
      CAERL_CHECK(v >= 0.0 && v <= 1.0, ctx, ": ", name, " probability must be in [0, 1], got ", v);
      c.kind = name == "flicker" ? Corruption::Kind::kFlicker : Corruption::Kind::kMissing;
    }
    m.corruptions_.push_back(c);
  }
  return m;
}

void ObsModel::apply(const std::vector<double>& full, std::vector<double>& out, Rng& rng) const {
  out.resize(indices_.size());
  for (std::size_t i = 0; i < indices_.size(); ++i) {
    out[i] = full[static_cast<std::size_t>(indices_[i])];
  }
  for (const Corruption& c : corruptions_) {
    switch (c.kind) {
      case Corruption::Kind::kFlicker:
        if (rng.bernoulli(c.value)) std::fill(out.begin(), out.end(), 0.0);
        break;
      case Corruption::Kind::kNoise:
        for (double& v : out) v += c.value * rng.normal();
        break;
      case Corruption::Kind::kMissing:
        for (double& v : out) {
          if (rng.bernoulli(c.value)) v = 0.0;
        }
        break;
    }
  }
}

}  // namespace caerl::envs

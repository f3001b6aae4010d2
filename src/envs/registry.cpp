#include "envs/registry.h"

#include <functional>

#include "core/error.h"
#include "core/strings.h"
#include "envs/assets.h"
#include "envs/tasks.h"

namespace caerl::envs {

namespace {

struct Entry {
  EnvSpec spec;
  EnvFactory make;
};

std::vector<Entry>& table() {
  static std::vector<Entry> entries = {
      {hopper_spec(), make_hopper},     {walker2d_spec(), make_walker2d},
      {ant_spec(), make_ant},           {inverted_pendulum_spec(), make_inverted_pendulum},
      {pendulum_spec(), make_pendulum},
  };
  return entries;
}

const Entry& lookup(const std::string& id) {
  for (const auto& e : table()) {
    if (e.spec.id == id) return e;
  }
  throw Error("unknown env id '" + id + "'; " + did_you_mean(id, env_ids()));
}

}  // namespace

void register_env(const EnvSpec& spec, EnvFactory make) {
  for (const auto& e : table()) {
    CAERL_CHECK(e.spec.id != spec.id, "register_env: env id '", spec.id, "' exists already");
  }
  table().push_back({spec, std::move(make)});
}

std::vector<std::string> env_ids() {
  std::vector<std::string> ids;
  for (const auto& e : table()) ids.push_back(e.spec.id);
  return ids;
}

const EnvSpec& env_spec(const std::string& id) { return lookup(id).spec; }

std::unique_ptr<Env> make_env(const std::string& id, const EnvOptions& options) {
  const Entry& e = lookup(id);
  const std::string path = e.spec.asset.empty() ? "" : find_asset(e.spec.asset, options.asset_dir);
  return e.make(path);
}

std::unique_ptr<Env> make_env_from_model(const std::string& id, const std::string& model_path) {
  return lookup(id).make(model_path);
}

}  // namespace caerl::envs

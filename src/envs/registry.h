// The one table of environments. Unknown ids fail with the list of known ones.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "envs/env.h"

namespace caerl::envs {

struct EnvOptions {
  // directory holding the MJCF assets; empty: $CAERL_ASSETS, then the build tree, then the
  // install prefix (see assets.h)
  std::string asset_dir;
};

std::vector<std::string> env_ids();

// adds an env to the table at run time (test toys, user extensions); an explicit call, never a
// static registrar. Throws caerl::Error if the id exists already.
using EnvFactory = std::function<std::unique_ptr<Env>(const std::string& model_path)>;
void register_env(const EnvSpec& spec, EnvFactory make);
// the spec without constructing the env (no model is loaded)
const EnvSpec& env_spec(const std::string& id);
std::unique_ptr<Env> make_env(const std::string& id, const EnvOptions& options = {});
// builds the env on an explicit model file (parity tests against reference models)
std::unique_ptr<Env> make_env_from_model(const std::string& id, const std::string& model_path);

}  // namespace caerl::envs

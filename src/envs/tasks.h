// Factories of the individual tasks; only the registry calls them.
#pragma once

#include <memory>
#include <string>

#include "envs/env.h"

namespace caerl::envs {

EnvSpec hopper_spec();
EnvSpec walker2d_spec();
EnvSpec ant_spec();
EnvSpec inverted_pendulum_spec();
EnvSpec pendulum_spec();

std::unique_ptr<Env> make_hopper(const std::string& model_path);
std::unique_ptr<Env> make_walker2d(const std::string& model_path);
std::unique_ptr<Env> make_ant(const std::string& model_path);
std::unique_ptr<Env> make_inverted_pendulum(const std::string& model_path);
std::unique_ptr<Env> make_pendulum(const std::string& model_path);  // path unused

}  // namespace caerl::envs

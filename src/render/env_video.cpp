#include "render/env_video.h"

#include <cmath>

#include <mujoco/mujoco.h>

#include "core/error.h"
#include "envs/assets.h"
#include "envs/env.h"
#include "envs/mujoco_env.h"

namespace caerl::render {

RenderDefaults render_defaults(const envs::Env& env) {
  RenderDefaults d;
  const std::string& id = env.id();
  if (id == "Pendulum-v1") {
    d.width = d.height = 500;
    d.fps = 30;  // Gymnasium's metadata; the env steps at 20 Hz, so its videos play 1.5x fast
    d.camera = "front";
    return d;
  }
  d.fps = static_cast<int>(std::lround(1.0 / env.spec().dt));
  // the v4 envs' DEFAULT_CAMERA_CONFIG (trackbodyid does nothing on a free camera)
  if (id == "Hopper-v4" || id == "Walker2d-v4") {
    d.free.distance = id == "Hopper-v4" ? 3.0 : 4.0;
    d.free.has_lookat = true;
    d.free.lookat[2] = 1.15;
    d.free.elevation = -20.0;
  } else if (id == "Ant-v4") {
    d.free.distance = 4.0;
  } else if (id == "InvertedPendulum-v4") {
    d.free.distance = 2.04;
  }
  return d;
}

struct EnvScene::Own {
  envs::ModelPtr model;
  envs::DataPtr data;
};

EnvScene::EnvScene(const envs::Env& env) {
  if (const auto* m = dynamic_cast<const envs::MujocoEnv*>(&env)) {
    model_ = m->model();
    return;
  }
  CAERL_CHECK(env.id() == "Pendulum-v1", env.id(), ": no model to render it from");
  own_ = std::make_unique<Own>();
  own_->model = envs::load_model(envs::find_asset("pendulum_visual.xml"));
  own_->data.reset(mj_makeData(own_->model.get()));
  model_ = own_->model.get();
}

EnvScene::~EnvScene() = default;

const mjData* EnvScene::pose(const envs::Env& env) {
  if (!own_) return static_cast<const envs::MujocoEnv&>(env).data();
  own_->data->qpos[0] = env.state()[0];  // theta
  mj_forward(own_->model.get(), own_->data.get());
  return own_->data.get();
}

EnvVideo::EnvVideo(const envs::Env& env, const VideoOptions& o) : scene_(env) {
  const RenderDefaults d = render_defaults(env);
  RenderSettings s;
  s.width = o.width > 0 ? o.width : d.width;
  s.height = o.height > 0 ? o.height : d.height;
  s.camera = o.camera.empty() ? d.camera : o.camera;
  s.free = d.free;
  s.samples = o.samples;
  fps_ = o.fps > 0 ? o.fps : d.fps;
  renderer_ = std::make_unique<Renderer>(scene_.model(), s);
  writer_ = std::make_unique<VideoWriter>(o.path, s.width, s.height, fps_);
}

EnvVideo::~EnvVideo() = default;

void EnvVideo::frame(const envs::Env& env, const std::string& labels, const std::string& values) {
  writer_->write(renderer_->render(scene_.pose(env), labels, values).data());
}

void EnvVideo::finish() { writer_->finish(); }

}  // namespace caerl::render

// Videos of an env: the model and pose the renderer draws for it, the frame size, rate and camera
// Gymnasium renders it with, and a recorder that renders every frame into an MP4.
//
// Gymnasium v0.29.1's rgb_array defaults: 480 x 480; the model's "track" camera (Hopper,
// Walker2d, Ant: trackcom on the torso), else the free camera with the env's
// DEFAULT_CAMERA_CONFIG (InvertedPendulum: distance 2.04); render_fps = round(1 / dt) (Hopper and
// Walker2d 125, Ant 20, InvertedPendulum 25). Pendulum-v1 (pygame): 500 x 500 at 30 frames per
// second, drawn here from a visual-only model posed by theta.
#pragma once

#include <memory>
#include <string>

#include "render/renderer.h"
#include "render/video_writer.h"

namespace caerl::envs {
class Env;
}

namespace caerl::render {

struct RenderDefaults {
  int width = 480;
  int height = 480;
  int fps = 0;
  std::string camera;  // "": "track" if the model has it, else the free camera
  FreeCamera free;
};

// Gymnasium's rendering defaults for `env`
RenderDefaults render_defaults(const envs::Env& env);

// what the renderer draws for an env: a MuJoCo env's own model and data; Pendulum-v1's
// visual-only model (pendulum_visual.xml among the assets) posed from its state
class EnvScene {
 public:
  explicit EnvScene(const envs::Env& env);
  ~EnvScene();
  EnvScene(const EnvScene&) = delete;
  EnvScene& operator=(const EnvScene&) = delete;

  const mjModel_* model() const { return model_; }
  // the env's current state as the model's data
  const mjData_* pose(const envs::Env& env);

 private:
  struct Own;
  std::unique_ptr<Own> own_;  // Pendulum-v1's model and data
  const mjModel_* model_ = nullptr;
};

struct VideoOptions {
  std::string path;           // FILE.mp4
  int width = 0, height = 0;  // 0: the env's default
  int fps = 0;                // 0: the env's render_fps
  std::string camera;         // "": "track" if the model has it, else free; "free"; a model camera
  int samples = -1;           // anti-aliasing samples; < 0: the model's (4)
};

// renders frames of one env into an MP4 (video_writer.h: the file appears at finish())
class EnvVideo {
 public:
  // Error for bad options (unknown camera, size, unwritable path), Unavailable when OSMesa or
  // ffmpeg is missing; nothing is left on disk either way
  EnvVideo(const envs::Env& env, const VideoOptions& options);
  ~EnvVideo();

  // one frame of the env's current state, with an optional caption (two columns: labels, values)
  void frame(const envs::Env& env, const std::string& labels = "", const std::string& values = "");
  void finish();

  long frames() const { return writer_->frames(); }
  int fps() const { return fps_; }
  const Renderer& renderer() const { return *renderer_; }
  const std::string& path() const { return writer_->path(); }

 private:
  EnvScene scene_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<VideoWriter> writer_;
  int fps_ = 0;
};

}  // namespace caerl::render

// Offscreen rendering of a MuJoCo model with no display and no GPU: Mesa's OSMesa (software
// rasteriser, loaded at run time) under MuJoCo 2.2's own renderer (mjr_*), drawing what
// Gymnasium v0.29's rgb_array mode draws: mjv_updateScene with every category and default
// options, mjr_render, mjr_readPixels, the image flipped to top row first.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"

struct mjModel_;
struct mjData_;

namespace caerl::render {

// rendering cannot start on this machine (a library or program is missing); the message names
// the Debian package that provides it
class Unavailable : public Error {
 public:
  using Error::Error;
};

// the free camera (Gymnasium's: lookat at the median of the geoms' positions in the first frame,
// distance the model's extent, then the env's DEFAULT_CAMERA_CONFIG on top)
struct FreeCamera {
  double distance = -1.0;  // < 0: the model's stat.extent
  bool has_lookat = false;
  double lookat[3] = {0.0, 0.0, 0.0};
  double azimuth = 90.0;     // mjv_defaultCamera's
  double elevation = -45.0;  // mjv_defaultCamera's
};

struct RenderSettings {
  int width = 480;
  int height = 480;
  // "": the model's camera "track" if it has one, else the free camera; "free"; or the name of
  // one of the model's cameras
  std::string camera;
  FreeCamera free;
  int samples = -1;  // multisample anti-aliasing samples; < 0: the model's (4 by default)
};

// the largest frame side a renderer takes
constexpr int kMaxFrameSide = 4096;

class Renderer {
 public:
  // model: the layout of every mjData rendered (not owned; the renderer works on a copy that
  // fits its offscreen buffer to the frame size). Throws Error for an unknown camera or a size
  // outside 1..kMaxFrameSide, Unavailable when OSMesa cannot be loaded
  Renderer(const mjModel_* model, const RenderSettings& settings);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // draws `data` and reads the frame back: width x height RGB bytes, top row first. A caption
  // (optional) goes in the top-left corner as MuJoCo's overlay text: two columns, lines
  // separated by '\n' (labels, values)
  const std::vector<std::uint8_t>& render(const mjData_* data, const std::string& labels = "",
                                          const std::string& values = "");

  int width() const;
  int height() const;
  // "track (the model's camera)" or "free"
  std::string camera() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// the names of the model's cameras, in model order
std::vector<std::string> camera_names(const mjModel_* model);

}  // namespace caerl::render

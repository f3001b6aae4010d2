// `caerl bench render`: offscreen frames per second of an env (render/), with and without the
// H.264 encoding of `caerl eval --video`, at one or more anti-aliasing settings, in one run.
#pragma once

#include <cstdint>
#include <string>

namespace caerl::bench {

struct RenderBenchResult {
  std::string id;
  int width = 0, height = 0;
  int samples = 0;          // anti-aliasing samples per pixel
  long frames = 0;          // frames timed per side
  double render_fps = 0.0;  // render + read back only (env steps not counted)
  double video_fps = 0.0;   // render + read back + ffmpeg encoding (ffmpeg a second process)
  std::string camera;
};

// frames of random-action steps (seeded), rendered at width x height (0: the env's default);
// samples < 0: the model's own setting
RenderBenchResult bench_render(const std::string& id, long frames, int samples, int width, int height,
                               std::uint64_t seed);

}  // namespace caerl::bench

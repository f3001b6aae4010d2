#include "bench/render_bench.h"

#include <chrono>
#include <filesystem>
#include <unistd.h>
#include <vector>

#include <mujoco/mujoco.h>

#include "core/rng.h"
#include "envs/registry.h"
#include "render/env_video.h"

namespace caerl::bench {

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// random actions in the env's own bounds; a new episode at every end
void step_random(envs::Env& env, Rng& rng, std::vector<double>& a) {
  const auto& s = env.spec();
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = rng.uniform(s.act_low[i], s.act_high[i]);
  const auto r = env.step(a);
  if (r.terminated || r.truncated) env.reset();
}

}  // namespace

RenderBenchResult bench_render(const std::string& id, long frames, int samples, int width, int height,
                               std::uint64_t seed) {
  auto env = envs::make_env(id);
  env->seed(seed);
  env->reset();
  const render::RenderDefaults d = render::render_defaults(*env);
  render::RenderSettings s;
  s.width = width > 0 ? width : d.width;
  s.height = height > 0 ? height : d.height;
  s.camera = d.camera;
  s.free = d.free;
  s.samples = samples;
  render::EnvScene scene(*env);
  render::Renderer renderer(scene.model(), s);
  Rng rng(seed);
  std::vector<double> a(static_cast<std::size_t>(env->spec().act_dim));
  RenderBenchResult r;
  r.id = id;
  r.width = s.width;
  r.height = s.height;
  r.frames = frames;
  r.camera = renderer.camera();
  renderer.render(scene.pose(*env));  // warm-up: textures uploaded, shaders compiled
  Clock::duration render_time{};
  for (long i = 0; i < frames; ++i) {
    step_random(*env, rng, a);
    const auto t0 = Clock::now();
    renderer.render(scene.pose(*env));
    render_time += Clock::now() - t0;
  }
  r.render_fps = static_cast<double>(frames) / seconds(render_time);

  // the same with encoding, into a file that is removed afterwards
  const auto dir = std::filesystem::temp_directory_path() / ("caerl-render-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    render::VideoOptions o;
    o.path = (dir / "bench.mp4").string();
    o.width = s.width;
    o.height = s.height;
    o.samples = samples;
    render::EnvVideo video(*env, o);
    Clock::duration video_time{};
    for (long i = 0; i < frames; ++i) {
      step_random(*env, rng, a);
      const auto t0 = Clock::now();
      video.frame(*env);
      video_time += Clock::now() - t0;
    }
    const auto t0 = Clock::now();
    video.finish();
    video_time += Clock::now() - t0;
    r.video_fps = static_cast<double>(frames) / seconds(video_time);
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  r.samples = samples >= 0 ? samples : scene.model()->vis.quality.offsamples;
  return r;
}

}  // namespace caerl::bench

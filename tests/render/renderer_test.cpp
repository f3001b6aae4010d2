// Offscreen rendering (src/render/): frames that show the env, the same pixels for the same
// state, the tracked body in the middle of the frame, and MP4 files that decode to the frames
// written (ffprobe), with nothing left behind on failure. Needs Mesa's OSMesa and ffmpeg
// (./scripts/setup.sh installs both).
#include "render/renderer.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <sys/stat.h>
#include <vector>

#include <catch2/catch.hpp>
#include <mujoco/mujoco.h>

#include "core/error.h"
#include "envs/mujoco_env.h"
#include "envs/registry.h"
#include "render/env_video.h"
#include "render/video_writer.h"
#include "support/temp_dir.h"

using namespace caerl;
namespace fs = std::filesystem;

namespace {

using Frame = std::vector<std::uint8_t>;

double pixel_variance(const Frame& f) {
  double s = 0, s2 = 0;
  for (auto v : f) {
    s += v;
    s2 += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(f.size());
  return s2 / n - (s / n) * (s / n);
}

// the mean column and row of the pixels of the bodies' colour (red well above blue: the
// hopper's brown, the walker's purple; the sky and the checker floor are neither), and how many
struct Blob {
  double x = 0, y = 0;
  long count = 0;
};
Blob body_pixels(const Frame& f, int w, int h) {
  Blob b;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i =
          (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)) * 3;
      if (f[i] > f[i + 2] + 60) {
        b.x += x;
        b.y += y;
        ++b.count;
      }
    }
  }
  if (b.count > 0) {
    b.x /= static_cast<double>(b.count);
    b.y /= static_cast<double>(b.count);
  }
  return b;
}

// the env's state with qpos[0] (the root's x) set to x
std::vector<double> moved_to(const envs::Env& env, double x) {
  auto s = env.state();
  s[0] = x;
  return s;
}

// frames, width and height of an MP4, as ffprobe counts them by decoding
struct Probe {
  long frames = -1;
  int width = 0, height = 0;
  std::string rate;
};
Probe probe(const std::string& path) {
  const std::string cmd =
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames,width,height,avg_frame_rate -of csv=p=0 '" +
      path + "'";
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  REQUIRE(p != nullptr);
  char buf[256] = {};
  Probe r;
  if (std::fgets(buf, sizeof buf, p.get()) != nullptr) {
    // ffprobe's field order: width,height,avg_frame_rate,nb_read_frames
    char rate[64] = {};
    if (std::sscanf(buf, "%d,%d,%63[^,],%ld", &r.width, &r.height, rate, &r.frames) == 4) r.rate = rate;
  }
  return r;
}

}  // namespace

TEST_CASE("renderer: Hopper's frames show it, repeat for a state and follow it with the track camera",
          "[unit][render]") {
  auto env = envs::make_env("Hopper-v4");
  env->set_reset_noise(false);
  env->reset();
  render::EnvScene scene(*env);
  render::RenderSettings s;  // Gymnasium's: 480 x 480, the "track" camera
  render::Renderer r(scene.model(), s);
  CHECK(r.camera() == "track (the model's camera)");

  const Frame a = r.render(scene.pose(*env));
  REQUIRE(a.size() == 480u * 480u * 3u);
  CHECK(pixel_variance(a) > 100.0);  // not blank: sky, floor and body
  const Blob at0 = body_pixels(a, 480, 480);
  CHECK(at0.count > 2000);
  CHECK(std::abs(at0.x - 240.0) < 30.0);

  // the track camera follows the torso's centre of mass: two metres on, still in the middle
  env->reset_to_state(moved_to(*env, 2.0));
  const Frame b = r.render(scene.pose(*env));
  const Blob at2 = body_pixels(b, 480, 480);
  CHECK(at2.count > 2000);
  CHECK(std::abs(at2.x - 240.0) < 30.0);
  CHECK(b != a);  // the floor moved under it

  // the same state, the same pixels (again with a renderer of its own)
  env->reset_to_state(moved_to(*env, 0.0));
  CHECK(r.render(scene.pose(*env)) == a);
  render::Renderer fresh(scene.model(), s);
  CHECK(fresh.render(scene.pose(*env)) == a);

  // the free camera sees the hopper leave the middle of the frame
  s.camera = "free";
  render::Renderer free_cam(scene.model(), s);
  free_cam.render(scene.pose(*env));  // places the free camera (lookat at the geoms' median)
  env->reset_to_state(moved_to(*env, 1.0));
  const Blob moved = body_pixels(free_cam.render(scene.pose(*env)), 480, 480);
  CHECK(moved.count > 500);
  CHECK(std::abs(moved.x - 240.0) > 60.0);
}

TEST_CASE("renderer: every env renders, Pendulum-v1 from its visual model posed by theta", "[unit][render]") {
  // the shipped envs (other tests register toy envs, which have nothing to draw)
  for (const char* id : {"Hopper-v4", "Walker2d-v4", "Ant-v4", "InvertedPendulum-v4", "Pendulum-v1"}) {
    DYNAMIC_SECTION(id) {
      auto env = envs::make_env(id);
      env->reset();
      render::EnvScene scene(*env);
      const auto d = render::render_defaults(*env);
      render::RenderSettings s;
      s.width = 160;
      s.height = 120;
      s.camera = d.camera;
      s.free = d.free;
      render::Renderer r(scene.model(), s);
      const Frame a = r.render(scene.pose(*env));
      CHECK(a.size() == 160u * 120u * 3u);
      CHECK(pixel_variance(a) > 20.0);
      auto state = env->state();
      state[std::string(id) == "Pendulum-v1" ? 0 : 1] += 0.5;  // theta; a MuJoCo env's second coordinate
      env->reset_to_state(state);
      CHECK(r.render(scene.pose(*env)) != a);
    }
  }
  // Gymnasium's frame rates: round(1 / dt), Pendulum-v1's metadata
  CHECK(render::render_defaults(*envs::make_env("Hopper-v4")).fps == 125);
  CHECK(render::render_defaults(*envs::make_env("Ant-v4")).fps == 20);
  CHECK(render::render_defaults(*envs::make_env("InvertedPendulum-v4")).fps == 25);
  CHECK(render::render_defaults(*envs::make_env("Pendulum-v1")).fps == 30);
  CHECK(render::render_defaults(*envs::make_env("Pendulum-v1")).width == 500);
}

TEST_CASE("renderer: an unknown camera and a bad size are refused, naming what there is", "[unit][render]") {
  auto env = envs::make_env("Hopper-v4");
  render::EnvScene scene(*env);
  render::RenderSettings s;
  s.camera = "side";
  CHECK_THROWS_WITH(render::Renderer(scene.model(), s),
                    "camera 'side': the model has no such camera (cameras: free, track)");
  s.camera = "";
  for (auto [w, h] : {std::pair{0, 480}, std::pair{480, 4097}}) {
    s.width = w;
    s.height = h;
    CHECK_THROWS_WITH(render::Renderer(scene.model(), s), Catch::Contains("each side must be 1..4096 pixels"));
  }
}

TEST_CASE("video: an MP4 decodes to the frames written, at the env's rate; failures leave no file", "[unit][render]") {
  test::TempDir dir("video");
  auto env = envs::make_env("Hopper-v4");
  env->reset();
  const std::string path = dir.path() + "/hopper.mp4";
  {
    render::VideoOptions o;
    o.path = path;
    o.width = 96;
    o.height = 72;
    render::EnvVideo v(*env, o);
    std::vector<double> a(3, 0.2);
    v.frame(*env);
    for (int t = 0; t < 29; ++t) {
      env->step(a);
      v.frame(*env, "step", std::to_string(t + 1));
    }
    CHECK(!fs::exists(path));  // in place only when finished
    CHECK(fs::exists(path + ".partial"));
    v.finish();
    CHECK(v.frames() == 30);
  }
  CHECK(fs::exists(path));
  CHECK(!fs::exists(path + ".partial"));
  const Probe p = probe(path);
  CHECK(p.frames == 30);
  CHECK(p.width == 96);
  CHECK(p.height == 72);
  CHECK(p.rate == "125/1");

  SECTION("destroyed before finish(): no file, no partial file") {
    const std::string q = dir.path() + "/unfinished.mp4";
    {
      render::VideoWriter w(q, 16, 16, 25);
      const Frame black(16 * 16 * 3, 0);
      w.write(black.data());
    }
    CHECK(!fs::exists(q));
    CHECK(!fs::exists(q + ".partial"));
  }
  SECTION("an unwritable place, a directory: refused before any frame") {
    CHECK_THROWS_WITH(render::VideoWriter(dir.path() + "/no/such/dir/x.mp4", 16, 16, 25),
                      Catch::Contains("cannot write the video (No such file or directory)"));
    CHECK_THROWS_WITH(render::VideoWriter(dir.path(), 16, 16, 25), Catch::Contains("is a directory"));
  }
  SECTION("no frames: an error, no file") {
    const std::string q = dir.path() + "/empty.mp4";
    render::VideoWriter w(q, 16, 16, 25);
    CHECK_THROWS_WITH(w.finish(), Catch::Contains("no frames to write"));
    CHECK(!fs::exists(q));
    CHECK(!fs::exists(q + ".partial"));
  }
}

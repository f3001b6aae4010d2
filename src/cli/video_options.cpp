#include "cli/video_options.h"

#include <cstdint>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "cli/option_checks.h"
#include "core/strings.h"

namespace caerl::cli {

// "WxH" with both sides 1..kMaxFrameSide
bool parse_size(const std::string& s, int& w, int& h) {
  const auto x = s.find('x');
  if (x == std::string::npos) return false;
  std::int64_t a = 0, b = 0;
  if (!parse_int(s.substr(0, x), a) || !parse_int(s.substr(x + 1), b)) return false;
  if (a < 1 || b < 1 || a > render::kMaxFrameSide || b > render::kMaxFrameSide) return false;
  w = static_cast<int>(a);
  h = static_cast<int>(b);
  return true;
}

CLI::Validator frame_size() {
  const std::string max = std::to_string(render::kMaxFrameSide);
  return CLI::Validator(
      [max](std::string& s) -> std::string {
        int w = 0, h = 0;
        return parse_size(s, w, h) ? "" : "'" + printable(s) + "': expected WxH, each side 1.." + max + " pixels";
      },
      "WxH");
}

void add_video_options(CLI::App* cmd, VideoArgs& a, const std::string& what) {
  auto* video = cmd->add_option("--video", a.path, what)->check(non_empty_path());
  const std::string max = std::to_string(render::kMaxFrameSide);
  cmd->add_option(
         "--size", a.size,
         "With --video: frame size WxH, each side 1.." + max + " (default: Gymnasium's, 480x480; Pendulum-v1 500x500)")
      ->check(frame_size())
      ->needs(video);
  cmd->add_option("--fps", a.fps, "With --video: frames per second (default: Gymnasium's render_fps, 1/dt)")
      ->check(CLI::Range(1, 1000))
      ->needs(video);
  cmd->add_option("--camera", a.camera,
                  "With --video: free, or a camera of the model (default: its \"track\" camera, else free)")
      ->check(non_empty_path())
      ->needs(video);
  cmd->add_option("--samples", a.samples, "With --video: anti-aliasing samples per pixel (default: the model's, 4)")
      ->check(CLI::Range(0, 16))
      ->needs(video);
}

VideoSession::VideoSession(const VideoArgs& a) {
  options_.path = a.path;
  if (!a.size.empty()) parse_size(a.size, options_.width, options_.height);
  options_.fps = a.fps;
  options_.camera = a.camera;
  options_.samples = a.samples;
  signal_ = std::make_unique<StopSignal>(&stop_);
}

VideoSession::~VideoSession() = default;

void VideoSession::frame(const envs::Env& env, const std::string& labels, const std::string& values) {
  if (stop_.load()) {
    video_.reset();  // removes the partial file
    throw Error(options_.path + ": interrupted; no video written");
  }
  if (unavailable_) return;
  if (!video_) {
    try {
      video_ = std::make_unique<render::EnvVideo>(env, options_);
    } catch (const render::Unavailable& e) {
      unavailable_ = e;
      return;
    }
  }
  video_->frame(env, labels, values);
}

void VideoSession::finish() {
  if (unavailable_) throw Error(options_.path + ": no video: " + unavailable_->what());
  CAERL_CHECK(video_ != nullptr, options_.path, ": no frames recorded");
  video_->finish();
  std::printf("wrote %s: %ld frames of %dx%d at %d frames/s (%.1f s), camera %s\n", options_.path.c_str(),
              video_->frames(), video_->renderer().width(), video_->renderer().height(), video_->fps(),
              static_cast<double>(video_->frames()) / video_->fps(), video_->renderer().camera().c_str());
}

}  // namespace caerl::cli

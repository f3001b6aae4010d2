// The video options shared by `caerl eval` and `caerl rollout` (--video FILE.mp4 --size WxH
// --fps F --camera NAME --samples N), and a session that records the frames of a loop.
//
// A session holds Ctrl-C and SIGTERM as a stop flag while it records (the next frame throws, and
// the partial file is removed); when OSMesa or ffmpeg is missing it lets the loop run to its end
// without frames, so that the numbers are still printed, and reports the missing package at
// finish().
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "core/stop_signal.h"
#include "render/env_video.h"

namespace CLI {
class App;
class Validator;
}  // namespace CLI

namespace caerl::cli {

struct VideoArgs {
  std::string path;
  std::string size;  // WxH; "": the env's default
  int fps = 0;
  std::string camera;
  int samples = -1;
};

// "WxH" with both sides 1..render::kMaxFrameSide (false otherwise, w and h untouched)
bool parse_size(const std::string& s, int& w, int& h);
// the --size check of every command that takes one
CLI::Validator frame_size();

// adds --video (described as `what`) and the options that shape it
void add_video_options(CLI::App* cmd, VideoArgs& args, const std::string& what);

class VideoSession {
 public:
  explicit VideoSession(const VideoArgs& args);
  ~VideoSession();

  // the env's current state as the next frame (the first opens the file); throws when stopped
  void frame(const envs::Env& env, const std::string& labels, const std::string& values);
  // after the loop: the file moved into place and a line printed; throws the missing package's
  // error, if that is why there was no video
  void finish();

 private:
  render::VideoOptions options_;
  std::atomic<bool> stop_{false};
  std::unique_ptr<StopSignal> signal_;
  std::unique_ptr<render::EnvVideo> video_;
  std::optional<render::Unavailable> unavailable_;
};

}  // namespace caerl::cli

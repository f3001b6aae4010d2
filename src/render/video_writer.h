// H.264 video in an MP4 file, through Debian's ffmpeg run as a child process and fed raw RGB
// frames over a pipe. The file appears only when finish() succeeds: frames go to a partial file
// beside it (PATH.partial), renamed at the end; a failure, or destruction before finish(), stops
// ffmpeg and removes the partial file.
#pragma once

#include <cstdint>
#include <string>

namespace caerl::render {

class VideoWriter {
 public:
  // throws Error for a path that cannot be written, Unavailable when ffmpeg cannot be started
  VideoWriter(std::string path, int width, int height, int fps);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // one frame: width x height RGB bytes, top row first
  void write(const std::uint8_t* rgb);
  // closes the stream, waits for ffmpeg and moves the file into place; throws Error with
  // ffmpeg's own message when it failed
  void finish();

  long frames() const { return frames_; }
  const std::string& path() const { return path_; }

 private:
  void abort() noexcept;
  std::string ffmpeg_message() const;

  std::string path_, partial_;
  int width_, height_;
  long frames_ = 0;
  int pipe_ = -1;  // ffmpeg's stdin
  int log_ = -1;   // ffmpeg's stderr (an unlinked temporary file)
  long pid_ = -1;  // ffmpeg, in a process group of its own (a terminal's Ctrl-C reaches us only)
  bool finished_ = false;
};

}  // namespace caerl::render

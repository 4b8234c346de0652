#pragma once
// An mp4 of rendered frames through ffmpeg (H.264), when ffmpeg is on PATH. ffmpeg is started
// from an argument vector (no shell) and fed raw RGBA frames through a pipe; it writes a temp
// file beside the output, renamed over it only when ffmpeg succeeded, so a failed or cut run
// never leaves a broken mp4 in place of a good one.

#include <engine/core/process.hpp>
#include <engine/core/result.hpp>
#include <engine/render/renderer.hpp>

#include <filesystem>
#include <optional>

namespace engine::render {

class VideoWriter {
 public:
  /// Starts ffmpeg for frames of width x height (both even, as yuv420p needs) at `fps`.
  static core::Result<VideoWriter> open(const std::filesystem::path& out, std::uint32_t width, std::uint32_t height,
                                        double fps);

  VideoWriter(VideoWriter&&) noexcept = default;
  VideoWriter& operator=(VideoWriter&&) noexcept = default;
  ~VideoWriter();

  /// One frame; an error if its size differs from the video's or ffmpeg has gone.
  core::Status add_frame(const RgbaImage& frame);
  /// Ends the video: waits for ffmpeg and renames the temp file over the output.
  core::Status finish();

  const std::filesystem::path& path() const { return out_; }

 private:
  VideoWriter() = default;
  std::optional<core::ChildProcess> ffmpeg_;
  std::filesystem::path out_, tmp_;
  std::uint32_t width_ = 0, height_ = 0;
};

}  // namespace engine::render

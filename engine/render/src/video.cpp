#include <engine/render/video.hpp>

#include <engine/core/fs.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

namespace engine::render {

core::Result<VideoWriter> VideoWriter::open(const std::filesystem::path& out, std::uint32_t width, std::uint32_t height,
                                            double fps) {
  if (width == 0 || height == 0 || width % 2 != 0 || height % 2 != 0 || width > 16384 || height > 16384)
    return core::fail(core::ErrorCode::invalid_argument, "{}: a {}x{} video: H.264 needs even sizes up to 16384", out.string(),
                      width, height);
  if (!(fps > 0 && fps <= 1000)) return core::fail(core::ErrorCode::invalid_argument, "{}: frame rate {} out of range", out.string(), fps);
  auto ffmpeg = core::find_program("ffmpeg");
  if (ffmpeg.empty()) return core::fail(core::ErrorCode::not_found, "{}: ffmpeg is not on PATH", out.string());
  // the temp file is made here, exclusively, so ffmpeg only ever overwrites a file this process owns
  auto tmp = core::temp_file_beside(out);
  if (!tmp) return core::unexpected(tmp.error());
  ::close(tmp->fd);
  VideoWriter v;
  v.out_ = out;
  v.tmp_ = tmp->path;
  v.width_ = width;
  v.height_ = height;
  // "file:" keeps ffmpeg from reading a protocol or an image-sequence pattern into the name
  auto child = core::ChildProcess::spawn(ffmpeg,
                                         {"ffmpeg", "-nostdin", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgba", "-s",
                                          fmt::format("{}x{}", width, height), "-r", fmt::format("{}", fps), "-i", "pipe:0",
                                          "-c:v", "libx264", "-preset", "veryfast", "-pix_fmt", "yuv420p", "-crf", "22", "-f", "mp4",
                                          "file:" + v.tmp_.string()},
                                         true);
  if (!child) {
    ::unlink(v.tmp_.c_str());
    return core::unexpected(child.error());
  }
  v.ffmpeg_.emplace(std::move(*child));
  return v;
}

VideoWriter::~VideoWriter() {
  if (ffmpeg_) {  // never finished: the video is incomplete, so it is not kept
    ffmpeg_.reset();  // closes its input and reaps it; how it ended is only logged
    ::unlink(tmp_.c_str());
  }
}

core::Status VideoWriter::add_frame(const RgbaImage& frame) {
  if (!ffmpeg_) return core::fail(core::ErrorCode::internal, "{}: the video is finished", out_.string());
  if (frame.width != width_ || frame.height != height_ || frame.pixels.size() != std::size_t(width_) * height_ * 4)
    return core::fail(core::ErrorCode::invalid_argument, "{}: a {}x{} frame in a {}x{} video", out_.string(), frame.width, frame.height,
                      width_, height_);
  if (auto st = ffmpeg_->write(frame.pixels.data(), frame.pixels.size()); !st)
    return core::fail(core::ErrorCode::io_error, "{}: {}", out_.string(), st.error().message);
  return {};
}

core::Status VideoWriter::finish() {
  if (!ffmpeg_) return core::fail(core::ErrorCode::internal, "{}: the video is finished", out_.string());
  auto code = ffmpeg_->finish();
  ffmpeg_.reset();
  if (!code || *code != 0) {
    ::unlink(tmp_.c_str());
    return core::fail(core::ErrorCode::io_error, "{}: ffmpeg failed ({}); no video written", out_.string(),
                      code ? fmt::format("exit {}", *code) : code.error().message);
  }
  if (std::rename(tmp_.c_str(), out_.c_str()) != 0) {
    int err = errno;
    ::unlink(tmp_.c_str());
    return core::fail(core::ErrorCode::io_error, "{}: cannot rename the temp file over it: {}", out_.string(), std::strerror(err));
  }
  return {};
}

}  // namespace engine::render

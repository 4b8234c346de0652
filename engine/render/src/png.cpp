// PNG files through stb_image_write (Debian's libstb, which holds the implementation).
//
// stb's only knob for the deflate level is the library-wide stbi_write_png_compression_level.
// It is set once, the first time a PNG is written (a function-local static initialisation, so it
// is thread-safe and never written again), not on every call. 2 trades the last few percent of
// size for speed, which suits frame sequences. The setting is process-wide: tinygltf, the other
// stb user, would also use it when saving embedded images (tools/make_character writes none).

#include <engine/render/renderer.hpp>

#include <engine/core/fs.hpp>

#include <stb_image.h>
#include <stb_image_write.h>

#include <memory>

#include <string>

namespace engine::render {

namespace {
bool png_level_set_once() {
  static const bool set = [] {
    stbi_write_png_compression_level = 2;
    return true;
  }();
  return set;
}
}  // namespace

core::Status write_png(const std::filesystem::path& path, const RgbaImage& image) {
  png_level_set_once();
  std::string bytes;
  auto sink = [](void* ctx, void* data, int size) { static_cast<std::string*>(ctx)->append(static_cast<char*>(data), std::size_t(size)); };
  if (!stbi_write_png_to_func(sink, &bytes, int(image.width), int(image.height), 4, image.pixels.data(), int(image.width * 4)))
    return core::fail(core::ErrorCode::io_error, "{}: PNG encoding failed", path.string());
  return core::write_file_atomic(path, bytes);
}

core::Result<RgbaImage> read_png(const std::filesystem::path& path) {
  ENGINE_TRY(bytes, core::read_file(path));
  int w = 0, h = 0, comp = 0;
  std::unique_ptr<stbi_uc, void (*)(void*)> data(
      stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), int(bytes.size()), &w, &h, &comp, 4), stbi_image_free);
  if (!data) return core::fail(core::ErrorCode::parse_error, "{}: not a readable image ({})", path.string(), stbi_failure_reason());
  RgbaImage img;
  img.width = std::uint32_t(w);
  img.height = std::uint32_t(h);
  img.pixels.assign(data.get(), data.get() + std::size_t(w) * std::size_t(h) * 4);
  return img;
}

}  // namespace engine::render

#include "gltf_read.hpp"

#include <engine/assets/limits.hpp>
#include <engine/assets/text.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/log.hpp>

#include "json_depth.hpp"

#include <stb_image.h>

#include <cctype>
#include <cstdint>
#include <cstring>

namespace engine::assets::detail {
namespace {

struct FileAccess {
  std::filesystem::path base_dir;  ///< canonical; empty: no file may be read
};

// `abs` is base_dir joined with a URI by tinygltf; it must stay inside base_dir once '..' and links
// are resolved.
bool inside_base(const FileAccess& access, const std::string& abs) {
  if (access.base_dir.empty() || abs.find('\0') != std::string::npos) return false;
  std::error_code ec;
  const auto p = std::filesystem::weakly_canonical(std::filesystem::path(abs), ec);
  if (ec) return false;
  auto rel = p.lexically_relative(access.base_dir);
  return !rel.empty() && *rel.begin() != ".." && !rel.is_absolute();
}

bool file_exists(const std::string& abs, void* user) {
  const auto& access = *static_cast<const FileAccess*>(user);
  std::error_code ec;
  return inside_base(access, abs) && std::filesystem::is_regular_file(abs, ec);
}

// tinygltf's default expands environment variables and ~ (wordexp); a URI is only a relative path.
std::string expand_file_path(const std::string& path, void*) { return path; }

bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& abs, void* user) {
  const auto& access = *static_cast<const FileAccess*>(user);
  if (!inside_base(access, abs)) {
    if (err) *err += "external file '" + excerpt(abs, 120) + "' is outside the glTF file's folder (not read)\n";
    return false;
  }
  auto bytes = core::read_file(abs, kMaxExternalFileBytes);
  if (!bytes) {
    if (err) *err += excerpt(bytes.error().message, 200) + "\n";
    return false;
  }
  out->assign(bytes->begin(), bytes->end());
  return true;
}

bool write_whole_file(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is not supported while reading\n";
  return false;
}

bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

// stb's own limit is 2^24 pixels a side, so a few header bytes could ask for petabytes. And
// tinygltf hands an image's bufferView to the decoder as &buffer.data[byteOffset] with
// byteLength bytes, never checking them against the buffer's size (a GLB whose buffer says fewer
// bytes than its views reach made stb read past the buffer: found by the gltf_model fuzzer), so
// the view is checked here against the model being read (`user`), whose buffers and bufferViews
// are read before its images.
bool load_image_checked(tinygltf::Image* image, const int index, std::string* err, std::string* warn, int req_width,
                        int req_height, const unsigned char* bytes, int size, void* user) {
  const auto* model = static_cast<const tinygltf::Model*>(user);
  if (model && image && image->bufferView >= 0) {
    const auto view = std::size_t(image->bufferView);
    const tinygltf::BufferView* bv = view < model->bufferViews.size() ? &model->bufferViews[view] : nullptr;
    const tinygltf::Buffer* buffer =
        bv && bv->buffer >= 0 && std::size_t(bv->buffer) < model->buffers.size() ? &model->buffers[std::size_t(bv->buffer)] : nullptr;
    if (!buffer || bv->byteOffset > buffer->data.size() || bv->byteLength > buffer->data.size() - bv->byteOffset) {
      if (err)
        *err += "images[" + std::to_string(index) + "]: bufferViews[" + std::to_string(view) + "] runs past the end of its buffer (" +
                (buffer ? std::to_string(buffer->data.size()) + " bytes" : std::string("no such buffer")) + ")\n";
      return false;
    }
  }
  int w = 0, h = 0, comp = 0;
  if (stbi_info_from_memory(bytes, size, &w, &h, &comp) &&
      std::uint64_t(w) * std::uint64_t(h) > std::uint64_t(kMaxTexturePixels)) {
    if (err) *err += "images[" + std::to_string(index) + "] is " + std::to_string(w) + "x" + std::to_string(h) +
                     " pixels (more than " + std::to_string(kMaxTexturePixels) + ")\n";
    return false;
  }
  // (tinygltf reads its own user data as LoadImageDataOption: none, its defaults)
  return tinygltf::LoadImageData(image, index, err, warn, req_width, req_height, bytes, size, nullptr);
}

// The JSON part: the whole text, or a GLB's first chunk when it is the JSON chunk.
std::string_view json_part(std::string_view bytes, bool binary) {
  if (!binary) return bytes;
  if (bytes.size() < 20 || bytes.substr(16, 4) != "JSON") return {};
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  return bytes.substr(20, std::min<std::size_t>(length, bytes.size() - 20));
}

// tinygltf's error text: several lines, with URIs percent-decoded from the file (any bytes).
std::string first_line(const std::string& text) {
  std::string_view t = text;
  while (!t.empty() && (t.front() == '\n' || t.front() == ' ')) t.remove_prefix(1);
  return excerpt(t.substr(0, t.find('\n')), 200);
}

}  // namespace

core::Result<tinygltf::Model> gltf_read_bytes(std::string_view bytes, const std::string& file,
                                              const std::filesystem::path& base_dir, const GltfReadOptions& options) {
  const bool binary = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
  if (!binary) {
    // a glTF is a GLB (magic "glTF") or a JSON object: anything else (a BVH, a CSV, an image) is
    // named as not glTF at all, rather than by the JSON parser's first complaint
    std::string_view json = core::without_bom(bytes);
    while (!json.empty() && std::isspace(static_cast<unsigned char>(json.front()))) json.remove_prefix(1);
    if (json.empty() || json.front() != '{')
      return core::fail(core::ErrorCode::parse_error, "{}: not a glTF file (neither a GLB nor a JSON object; it begins '{}')", file,
                        excerpt(bytes.substr(0, std::min<std::size_t>(24, bytes.find_first_of("\r\n")))));
  }
  if (auto line = json_too_deep(json_part(bytes, binary), kMaxJsonDepth))
    return core::fail(core::ErrorCode::parse_error, "{}:{}: JSON nested more than {} deep", file, binary ? 1 : *line,
                      kMaxJsonDepth);
  if (bytes.size() > std::size_t(UINT32_MAX))
    return core::fail(core::ErrorCode::parse_error, "{}: {} bytes is more than tinygltf reads", file, bytes.size());
  FileAccess access;
  if (!base_dir.empty()) {
    std::error_code ec;
    access.base_dir = std::filesystem::weakly_canonical(base_dir, ec);
    if (ec) access.base_dir.clear();
  }
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&file_exists, &expand_file_path, &read_whole_file, &write_whole_file, &access});
  tinygltf::Model model;
  if (options.decode_images) loader.SetImageLoader(&load_image_checked, &model);
  else loader.SetImageLoader(&skip_image, nullptr);
  std::string err, warn;
  const std::string dir = access.base_dir.string();
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const auto size = static_cast<unsigned int>(bytes.size());
  bool ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, size, dir)
                   : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), size, dir);
  if (!ok)
    return core::fail(core::ErrorCode::parse_error, "{}: invalid glTF: {}", file, first_line(err.empty() ? warn : err));
  if (!warn.empty()) core::log_debug("{}: tinygltf: {}", file, first_line(warn));
  return model;
}

core::Result<tinygltf::Model> gltf_read_file(const std::filesystem::path& path, const GltfReadOptions& options) {
  auto bytes = core::read_file(path);
  if (!bytes) return core::unexpected(bytes.error());
  auto dir = path.parent_path();
  if (dir.empty()) dir = ".";
  return gltf_read_bytes(*bytes, path.string(), dir, options);
}

}  // namespace engine::assets::detail

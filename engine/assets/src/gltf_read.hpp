#pragma once
// The one way glTF/GLB bytes become a tinygltf::Model (for models, animations and the exporter):
// nesting depth checked before tinygltf's recursive JSON walk, external files only from inside
// the file's own folder (never through an absolute path, '..', a link out, a FIFO or /dev/zero,
// and never past kMaxExternalFileBytes), textures decoded only when asked and only up to
// kMaxTexturePixels. Private: tinygltf never leaks into a public header.

#include <engine/core/result.hpp>

#include <tiny_gltf.h>

#include <filesystem>
#include <string>
#include <string_view>

namespace engine::assets::detail {

struct GltfReadOptions {
  bool decode_images = true;  ///< false: images are left undecoded (animations need none)
};

/// Bytes of a .gltf (JSON) or .glb (told apart by the GLB magic). `base_dir` is where external
/// buffers and images are looked up; empty: none is read.
core::Result<tinygltf::Model> gltf_read_bytes(std::string_view bytes, const std::string& file_name,
                                              const std::filesystem::path& base_dir, const GltfReadOptions& options = {});
/// The file at `path`, its folder as base_dir.
core::Result<tinygltf::Model> gltf_read_file(const std::filesystem::path& path, const GltfReadOptions& options = {});

}  // namespace engine::assets::detail

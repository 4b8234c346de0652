#pragma once
// The one glTF accessor reader: honours byteStride, every componentType and `normalized`,
// sparse accessors excepted (reported as unsupported). Private: tinygltf never leaks into a
// public header.

#include <engine/core/result.hpp>

#include <tiny_gltf.h>

#include <vector>

namespace engine::assets::detail {

/// count x components floats (normalised integer types mapped to [0,1] / [-1,1]).
core::Result<std::vector<float>> gltf_read_floats(const tinygltf::Model& model, int accessor_index,
                                                  const std::string& file);
/// Integer data (indices, joint ids) as uint32.
core::Result<std::vector<std::uint32_t>> gltf_read_uints(const tinygltf::Model& model, int accessor_index,
                                                         const std::string& file);
int gltf_components(int type);
/// An animation sampler's key times (read from accessor `input`) against what that accessor
/// declares: glTF requires an input accessor's `min` and `max`, and a time past them is a damaged
/// or hostile file (the clip would be sampled over that whole span). Checked where they are
/// declared, with float rounding allowed for; `where` names the sampler in the message.
core::Status gltf_check_key_times(const tinygltf::Model& model, int input, const std::vector<float>& times,
                                  const std::string& file, const std::string& where);

}  // namespace engine::assets::detail

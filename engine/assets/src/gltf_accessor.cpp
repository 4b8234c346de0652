#include "gltf_accessor.hpp"

#include <engine/assets/limits.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace engine::assets::detail {

int gltf_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

namespace {
int component_size(int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

template <typename T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

double read_component(const unsigned char* p, int ct, bool normalized) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      double v = load<std::int8_t>(p);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      double v = load<std::uint8_t>(p);
      return normalized ? v / 255.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      double v = load<std::int16_t>(p);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      double v = load<std::uint16_t>(p);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return load<std::uint32_t>(p);
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return load<float>(p);
  }
  return 0.0;
}

template <typename Out, typename Convert>
core::Result<std::vector<Out>> read_accessor(const tinygltf::Model& model, int index, const std::string& file, Convert convert) {
  if (index < 0 || std::size_t(index) >= model.accessors.size())
    return core::fail(core::ErrorCode::parse_error, "{}: accessor {} does not exist", file, index);
  const auto& acc = model.accessors[std::size_t(index)];
  if (acc.sparse.isSparse)
    return core::fail(core::ErrorCode::unsupported, "{}: accessors[{}] is sparse (not supported)", file, index);
  const std::size_t comps = std::size_t(gltf_components(acc.type));
  const std::size_t csize = std::size_t(component_size(acc.componentType));
  if (comps == 0 || csize == 0)
    return core::fail(core::ErrorCode::parse_error, "{}: accessors[{}] has an invalid type or componentType", file, index);
  const std::size_t count = acc.count;
  if (acc.bufferView < 0) {  // all zeros per spec: nothing in the file bounds the count
    if (count > kMaxUnbackedAccessorElements / comps)
      return core::fail(core::ErrorCode::parse_error, "{}: accessors[{}] has no bufferView and count {} (at most {} values)", file,
                        index, count, kMaxUnbackedAccessorElements);
    return std::vector<Out>(count * comps);
  }
  if (std::size_t(acc.bufferView) >= model.bufferViews.size())
    return core::fail(core::ErrorCode::parse_error, "{}: accessors[{}].bufferView out of range", file, index);
  const auto& view = model.bufferViews[std::size_t(acc.bufferView)];
  if (view.buffer < 0 || std::size_t(view.buffer) >= model.buffers.size())
    return core::fail(core::ErrorCode::parse_error, "{}: bufferViews[{}].buffer out of range", file, acc.bufferView);
  const auto& buf = model.buffers[std::size_t(view.buffer)];
  const std::size_t elem = comps * csize;
  int stride_i = acc.ByteStride(view);
  if (stride_i < 0) return core::fail(core::ErrorCode::parse_error, "{}: accessors[{}] has a bad byteStride", file, index);
  const std::size_t stride = stride_i == 0 ? elem : std::size_t(stride_i);
  // The sizes come from the file: the view must lie inside its buffer and the accessor inside its
  // view, checked without a sum or product that could wrap, before anything is allocated.
  if (view.byteOffset > buf.data.size() || view.byteLength > buf.data.size() - view.byteOffset)
    return core::fail(core::ErrorCode::parse_error, "{}: bufferViews[{}] lies outside its buffer", file, acc.bufferView);
  if (acc.byteOffset > view.byteLength)
    return core::fail(core::ErrorCode::parse_error, "{}: accessors[{}].byteOffset is past the end of its bufferView", file, index);
  const std::size_t available = view.byteLength - acc.byteOffset;
  if (count > 0 && (elem > available || count - 1 > (available - elem) / stride))
    return core::fail(core::ErrorCode::parse_error, "{}: accessors[{}] reads past the end of its bufferView", file, index);
  const std::size_t start = view.byteOffset + acc.byteOffset;
  std::vector<Out> out(count * comps);
  for (std::size_t i = 0; i < count; ++i) {
    const unsigned char* p = buf.data.data() + start + i * stride;
    for (std::size_t c = 0; c < comps; ++c)
      out[i * comps + c] = convert(read_component(p + c * csize, acc.componentType, acc.normalized));
  }
  return out;
}
}  // namespace

core::Result<std::vector<float>> gltf_read_floats(const tinygltf::Model& model, int index, const std::string& file) {
  return read_accessor<float>(model, index, file, [](double v) { return float(v); });
}

core::Result<std::vector<std::uint32_t>> gltf_read_uints(const tinygltf::Model& model, int index, const std::string& file) {
  // indices and joint ids are unsigned integers; a float accessor here (say -1 or 1e20) would not convert
  if (index >= 0 && std::size_t(index) < model.accessors.size()) {
    const auto& acc = model.accessors[std::size_t(index)];
    const int ct = acc.componentType;
    if (acc.normalized || (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                           ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
      return core::fail(core::ErrorCode::parse_error, "{}: accessors[{}] must hold unsigned integers (componentType {})", file,
                        index, ct);
  }
  return read_accessor<std::uint32_t>(model, index, file, [](double v) { return std::uint32_t(v); });
}

core::Status gltf_check_key_times(const tinygltf::Model& model, int input, const std::vector<float>& times,
                                  const std::string& file, const std::string& where) {
  if (input < 0 || std::size_t(input) >= model.accessors.size() || times.empty()) return {};
  const auto& acc = model.accessors[std::size_t(input)];
  const auto [lo, hi] = std::minmax_element(times.begin(), times.end());
  // an exporter writes the float it stored, maybe printed to three decimals and rounded down
  auto slack = [](double v) { return 1e-3 * std::max(1.0, std::abs(v)); };
  if (acc.maxValues.size() == 1 && std::isfinite(acc.maxValues[0]) && double(*hi) > acc.maxValues[0] + slack(acc.maxValues[0]))
    return core::fail(core::ErrorCode::parse_error, "{}: {}: key time {} is past accessors[{}].max ({})", file, where, *hi, input,
                      acc.maxValues[0]);
  if (acc.minValues.size() == 1 && std::isfinite(acc.minValues[0]) && double(*lo) < acc.minValues[0] - slack(acc.minValues[0]))
    return core::fail(core::ErrorCode::parse_error, "{}: {}: key time {} is before accessors[{}].min ({})", file, where, *lo, input,
                      acc.minValues[0]);
  return {};
}

}  // namespace engine::assets::detail

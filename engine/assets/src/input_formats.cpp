#include <engine/assets/input_formats.hpp>

#include <algorithm>
#include <array>
#include <cctype>

namespace engine::assets {

namespace {

constexpr std::array<std::string_view, 1> kBvh = {".bvh"};
constexpr std::array<std::string_view, 3> kGltf = {".gltf", ".glb", ".vrm"};
constexpr std::array<std::string_view, 2> kDeepMimic = {".txt", ".json"};
constexpr std::array<std::string_view, 1> kText = {".txt"};
constexpr std::array<std::string_view, 1> kCsv = {".csv"};

const std::array<InputFormat, 6> kFormats = {{
    {"bvh", "BVH", kBvh, MotionFormat::bvh, std::nullopt},
    {"gltf", "glTF", kGltf, MotionFormat::gltf, std::nullopt},
    {"deepmimic", "DeepMimic", kDeepMimic, MotionFormat::deepmimic, std::nullopt},
    {"utkinect", "UTKinect-Action3D", kText, std::nullopt, KinectDataset::utkinect},
    {"msr3d", "MSR Action3D", kText, std::nullopt, KinectDataset::msr3d},
    {"msrc12", "MSRC-12", kCsv, std::nullopt, KinectDataset::msrc12},
}};

}  // namespace

std::span<const InputFormat> input_formats() { return kFormats; }

const InputFormat* input_format_find(std::string_view name) {
  auto it = std::find_if(kFormats.begin(), kFormats.end(), [&](const InputFormat& f) { return f.name == name; });
  return it == kFormats.end() ? nullptr : &*it;
}

std::string extension_lower(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::vector<std::string> input_format_names() {
  std::vector<std::string> names = {"auto"};
  for (const auto& f : kFormats) names.emplace_back(f.name);
  return names;
}

std::string motion_formats_text() {
  std::string text;
  for (const auto& f : kFormats) {
    if (!f.motion) continue;
    if (!text.empty()) text += ", ";
    text += f.title;
    for (std::size_t i = 0; i < f.extensions.size(); ++i) {
      text += i == 0 ? ' ' : '/';
      text += f.extensions[i];
    }
  }
  return text;
}

core::Result<std::vector<std::filesystem::path>> body_stream_files(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const auto& p = it->path();
    std::error_code type_ec;
    if (p.extension() == ".csv" && p.filename() != "labels.csv" && std::filesystem::is_regular_file(p, type_ec))
      files.push_back(p);
  }
  if (ec) return core::fail(core::ErrorCode::io_error, "{}: cannot list the body streams: {}", dir.string(), ec.message());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace engine::assets

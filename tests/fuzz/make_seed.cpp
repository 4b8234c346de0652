// fuzz_make_seed KIND IN OUT: small, valid seeds for the fuzz targets from real files (tools/fuzz.sh).
// A fuzzer mutating a small real file reaches far more of a parser than random bytes, and a small
// input runs many times faster than a whole capture.
//   index  -     OUT  a motion index of three embedded-library clips (two trees, no augmented copies)
//   gltf   IN    OUT  IN (.gltf with its files, .glb, .vrm) as one GLB; images dropped unless
//                     the GLB stays under 64 KiB with them
//   deepmimic IN OUT  a DeepMimic motion cut to its first three keyframes
#include <engine/assets/bvh.hpp>
#include <engine/core/fs.hpp>
#include <motion_search/motion_index.hpp>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

using namespace engine;

namespace {

int index_seed(const std::string& out) {
  std::vector<motion_search::ClipSource> sources;
  for (const char* stem : {"p1_walk", "p1_kick", "p2_wave"}) {
    const auto path = core::assets_dir() / "motion" / "clips" / (std::string(stem) + ".bvh");
    auto clip = assets::bvh_load(path);
    if (!clip) return std::fprintf(stderr, "fuzz_make_seed: %s\n", clip.error().message.c_str()), 1;
    sources.push_back({std::move(*clip), motion_search::label_from_file_name(path), "1", path.string()});
  }
  motion_search::IndexSettings settings;
  settings.alpha = 2;
  settings.mirror = false;
  settings.sensor_copies = 0;
  settings.forest.trees = 2;
  settings.forest.threads = 1;
  auto index = motion_search::index_build(std::move(sources), settings);
  if (!index) return std::fprintf(stderr, "fuzz_make_seed: %s\n", index.error().message.c_str()), 1;
  if (auto st = motion_search::index_save(out, *index); !st)
    return std::fprintf(stderr, "fuzz_make_seed: %s\n", st.error().message.c_str()), 1;
  return 0;
}

int gltf_seed(const std::string& in, const std::string& out) {
  tinygltf::TinyGLTF gltf;
  tinygltf::Model model;
  std::string err, warn;
  const auto ext = std::filesystem::path(in).extension().string();
  const bool binary = ext == ".glb" || ext == ".vrm";
  bool ok = binary ? gltf.LoadBinaryFromFile(&model, &err, &warn, in) : gltf.LoadASCIIFromFile(&model, &err, &warn, in);
  if (!ok) return std::fprintf(stderr, "fuzz_make_seed: %s: %s\n", in.c_str(), err.c_str()), 1;
  for (auto& b : model.buffers) b.uri.clear();  // into the GLB's BIN chunk
  if (!gltf.WriteGltfSceneToFile(&model, out, true, true, false, true))
    return std::fprintf(stderr, "fuzz_make_seed: cannot write %s\n", out.c_str()), 1;
  std::error_code ec;
  if (std::filesystem::file_size(out, ec) > 64 * 1024 && !model.images.empty()) {
    model.images.clear();
    model.textures.clear();
    for (auto& m : model.materials) m.pbrMetallicRoughness.baseColorTexture.index = -1;
    if (!gltf.WriteGltfSceneToFile(&model, out, true, true, false, true))
      return std::fprintf(stderr, "fuzz_make_seed: cannot write %s\n", out.c_str()), 1;
  }
  return 0;
}

int deepmimic_seed(const std::string& in, const std::string& out) {
  auto text = core::read_file(in);
  if (!text) return std::fprintf(stderr, "fuzz_make_seed: %s\n", text.error().message.c_str()), 1;
  auto j = nlohmann::json::parse(*text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("Frames") || !j["Frames"].is_array())
    return std::fprintf(stderr, "fuzz_make_seed: %s: not a DeepMimic motion\n", in.c_str()), 1;
  auto& frames = j["Frames"];
  if (frames.size() > 3) frames.erase(frames.begin() + 3, frames.end());
  if (auto st = core::write_file_atomic(out, j.dump()); !st)
    return std::fprintf(stderr, "fuzz_make_seed: %s\n", st.error().message.c_str()), 1;
  return 0;
}

int fail(const std::string& message) { return std::fprintf(stderr, "fuzz_make_seed: %s\n", message.c_str()), 1; }

// An OpenNI recording cut after its last whole record within 64 KiB: the header and the first
// records (the nodes, their properties, the first frames), a chain oni_check accepts.
int oni_seed(const char* in, const char* out) {
  auto bytes = engine::core::read_file(in);
  if (!bytes) return fail(bytes.error().to_string());
  const std::string& b = *bytes;
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, b.data() + at, 4);
    return std::size_t(v);
  };
  std::size_t end = 24;
  while (end + 28 <= b.size() && b.compare(end, 4, std::string("NIR\0", 4)) == 0) {
    const std::size_t next = end + u32(end + 12) + u32(end + 16);
    if (next > b.size() || next > 65536) break;
    end = next;
  }
  if (end == 24) return fail(std::string(in) + ": no whole record within 64 KiB");
  if (auto st = engine::core::write_file_atomic(out, b.substr(0, end)); !st) return fail(st.error().to_string());
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: fuzz_make_seed index|gltf|deepmimic|oni IN OUT\n");
    return 2;
  }
  const std::string kind = argv[1];
  if (kind == "index") return index_seed(argv[3]);
  if (kind == "gltf") return gltf_seed(argv[2], argv[3]);
  if (kind == "deepmimic") return deepmimic_seed(argv[2], argv[3]);
  if (kind == "oni") return oni_seed(argv[2], argv[3]);
  std::fprintf(stderr, "fuzz_make_seed: unknown kind '%s'\n", kind.c_str());
  return 2;
}

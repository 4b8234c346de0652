// Where an index's clips come from: motion files found in files and folders, with labels and
// subjects from labels.csv files or the file names (load_clip_sources), and loading an indexed
// clip back for playback (load_index_clip).

#include <motion_search/motion_index.hpp>

#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/labels.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/log.hpp>
#include <engine/core/text.hpp>

#include <fmt/format.h>
#include <engine/assets/motion_import.hpp>

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

namespace motion_search {
namespace {
using engine::core::ErrorCode;
using engine::core::fail;
}  // namespace

std::string label_from_file_name(const std::filesystem::path& path) {
  std::string stem = path.stem().string();
  std::vector<std::string> keep;
  std::string tok;
  auto flush = [&] {
    if (tok.empty()) return;
    bool digits = std::all_of(tok.begin(), tok.end(), [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)); });
    bool subject = tok.size() >= 2 && (tok[0] == 'p' || tok[0] == 's' || tok[0] == 'P' || tok[0] == 'S') &&
                   std::all_of(tok.begin() + 1, tok.end(), [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)); });
    if (!digits && !subject) {
      std::string low;
      for (char ch : tok) low += char(std::tolower(static_cast<unsigned char>(ch)));
      keep.push_back(low);
    }
    tok.clear();
  };
  for (char ch : stem) {
    if (ch == '_' || ch == '-' || ch == ' ' || ch == '.') flush();
    else tok += ch;
  }
  flush();
  if (keep.empty()) return stem;
  std::string out;
  for (const auto& k : keep) out += (out.empty() ? "" : "_") + k;
  return out;
}

engine::core::Result<std::vector<ClipSource>> load_clip_sources(const std::vector<std::filesystem::path>& inputs,
                                                                const std::vector<std::filesystem::path>& label_files) {
  std::map<std::string, engine::assets::LabelRow> explicit_labels;
  std::error_code ec;
  for (const auto& lf : label_files) {
    auto rows = engine::assets::labels_load(lf);
    if (!rows) return engine::core::unexpected(rows.error());
    for (auto& r : *rows) {
      // a motion file takes one class: the first row that names it, and no other row may disagree
      auto [it, fresh] = explicit_labels.emplace(std::filesystem::weakly_canonical(r.file, ec).string(), r);
      if (!fresh && it->second.label != r.label)
        return fail(ErrorCode::parse_error, "{}:{}: '{}' is labelled '{}' here and '{}' on line {}", lf.string(), r.line,
                    r.file.filename().string(), r.label, it->second.label, it->second.line);
    }
  }
  std::vector<std::filesystem::path> files;
  for (const auto& in : inputs) {
    if (std::filesystem::is_directory(in, ec)) {
      std::vector<std::filesystem::path> found;
      for (auto& e : std::filesystem::recursive_directory_iterator(in, ec))
        if (e.is_regular_file() && engine::assets::motion_format_detect(e.path())) found.push_back(e.path());
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (std::filesystem::exists(in, ec)) {
      files.push_back(in);
    } else {
      return fail(ErrorCode::not_found, "{}: {}", in.string(), ec ? ec.message() : "no such file or folder");
    }
  }
  if (files.empty()) return fail(ErrorCode::not_found, "no motion files (bvh, gltf, glb, DeepMimic) in the inputs");
  // each file as it resolves: a file given twice (a folder and a file in it, the same folder
  // twice, a link beside its target) is one clip, indexed once (twice, its windows would count
  // double in every vote), and the explicit labels name files as they resolve
  std::vector<std::string> resolved;
  {
    std::set<std::string> seen;
    std::vector<std::filesystem::path> once;
    for (auto& f : files)
      if (auto key = std::filesystem::weakly_canonical(f, ec).string(); seen.insert(key).second)
        resolved.push_back(std::move(key)), once.push_back(std::move(f));
    files = std::move(once);
  }
  std::vector<ClipSource> out;
  std::set<std::string> labelled;  // the explicit labels' files that name an input
  std::size_t by_name = 0;         // inputs labelled by their file name while --labels was given
  for (std::size_t fi = 0; fi < files.size(); ++fi) {
    const auto& f = files[fi];
    std::optional<engine::assets::LabelRow> row;
    if (auto it = explicit_labels.find(resolved[fi]); it != explicit_labels.end()) {
      row = it->second;
      labelled.insert(it->first);
    } else if (auto rows = engine::assets::labels_for_file(f); !rows) {
      return engine::core::unexpected(rows.error());
    } else if (!rows->empty()) {
      row = rows->front();
      for (const auto& other : *rows)
        if (other.label != row->label)
          return fail(ErrorCode::parse_error, "{}: its labels.csv gives it class '{}' on line {} and '{}' on line {}; a motion file takes one",
                      f.string(), row->label, row->line, other.label, other.line);
    } else if (!label_files.empty()) {
      ++by_name;
    }
    engine::assets::MotionLoadOptions o;
    if (row) {
      // a labels.csv that gives the true capture rate overrides a wrong Frame Time (CMU subject 16)
      for (const char* col : {"capture_fps", "cmu_capture_fps"})
        if (auto it = row->columns.find(col); it != row->columns.end() && !it->second.empty()) {
          double fps = std::atof(it->second.c_str());
          auto ft = row->columns.find("frame_time");
          double file_fps = ft != row->columns.end() ? 1.0 / std::max(1e-9, std::atof(ft->second.c_str())) : fps;
          if (fps > 0 && std::abs(fps - file_fps) > 0.05 * fps) o.bvh.fps = fps;
        }
    }
    auto clips = engine::assets::motion_load(f, o);
    if (!clips) return engine::core::unexpected(clips.error());
    for (auto& c : *clips) {
      ClipSource s;
      s.path = f.string();
      s.label = row ? row->label : (clips->size() > 1 ? label_from_file_name(c.name) : label_from_file_name(f));
      if (row)
        if (auto it = row->columns.find("subject"); it != row->columns.end()) s.subject = it->second;
      if (clips->size() > 1) c.name = f.stem().string() + "/" + c.name;
      s.clip = std::move(c);
      out.push_back(std::move(s));
    }
  }
  if (!label_files.empty() && labelled.empty() && !explicit_labels.empty())
    return fail(ErrorCode::invalid_argument,
                "{}: none of its {} names one of the {} given (its 'file' column is read relative to the labels file's own folder)",
                label_files.front().string(), engine::core::counted(explicit_labels.size(), "row"),
                engine::core::counted(files.size(), "motion file"));
  if (by_name)
    engine::core::log_warn("{} not in the labels files given: labelled by {} file name", engine::core::counted(by_name, "motion file"),
                           by_name == 1 ? "its" : "their");
  return out;
}

}  // namespace motion_search

namespace motion_search {

std::string clip_sources_fingerprint(const std::vector<ClipSource>& sources) {
  std::string list;
  for (const auto& src : sources) {
    std::error_code ec;
    list += fmt::format("{}|{}|{};", std::filesystem::path(src.path).filename().string(), src.clip.name, std::filesystem::file_size(src.path, ec));
  }
  return fmt::format("library {:016x} ({} clips)", engine::core::fnv1a64(list), sources.size());
}

std::string sensed_copy_key(const std::filesystem::path& clip_file, const std::string& clip_name) {
  // the file as it lies ("clips/." and a bare file name resolve to their folder), its folder's and
  // its own name; a clip without a name is named by its file, as the index names it; names
  // trimmed of spaces, as a body stream's comments are read back
  std::error_code ec;
  const std::filesystem::path resolved = std::filesystem::weakly_canonical(clip_file, ec);
  const std::filesystem::path& f = ec ? clip_file : resolved;
  std::string_view name = clip_name;
  while (!name.empty() && name.front() == ' ') name.remove_prefix(1);
  while (!name.empty() && name.back() == ' ') name.remove_suffix(1);
  return (f.parent_path().filename() / f.filename()).generic_string() + "|" + (name.empty() ? f.stem().string() : std::string(name));
}

engine::core::Result<SensedCopies> sensed_copies_attach(std::vector<ClipSource>& sources, const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return fail(ErrorCode::not_found, "{}: not a folder", dir.string());
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".csv") files.push_back(e.path());
  if (ec) return fail(ErrorCode::io_error, "{}: {}", dir.string(), ec.message());
  std::sort(files.begin(), files.end());
  if (files.empty()) return fail(ErrorCode::not_found, "{}: no sensed copies (.csv body streams) in the folder", dir.string());
  std::map<std::string, std::size_t> source_of;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    auto [it, fresh] = source_of.emplace(sensed_copy_key(sources[i].path, sources[i].clip.name), i);
    if (!fresh)
      return fail(ErrorCode::invalid_argument,
                  "{} and {}: the same folder name, file name and clip name ('{}'), so a sensed copy cannot tell them apart",
                  sources[it->second].path, sources[i].path, sources[i].clip.name);
  }
  SensedCopies out;
  std::vector<bool> given(sources.size(), false);
  std::map<std::string, std::string> file_hash;  // clip file -> its bytes' hash, read when a copy names one
  for (const auto& f : files) {
    auto stream = engine::assets::body_stream_load(f);
    if (!stream) return fail(stream.error().code, "not a sensed copy (a body stream naming its clip): {}", stream.error().message);
    const std::string clip = stream->meta_value("clip"), animation = stream->meta_value("animation");
    if (clip.empty() || animation.empty())
      return fail(ErrorCode::parse_error, "{}: a sensed copy names its clip in '# clip: FILE' and '# animation: NAME' lines; this file has {}",
                  f.string(), clip.empty() && animation.empty() ? "neither" : clip.empty() ? "no clip line" : "no animation line");
    ++out.files;
    auto it = source_of.find(sensed_copy_key(clip, animation));
    if (it == source_of.end()) {
      ++out.unmatched;
      continue;
    }
    // a copy of an earlier version of the clip file is refused, not trained on as this one
    if (const std::string made_of = stream->meta_value("clip_fnv1a64"); !made_of.empty()) {
      auto& known = file_hash[sources[it->second].path];
      if (known.empty()) {
        auto bytes = engine::core::read_file(sources[it->second].path);
        if (!bytes) return engine::core::unexpected(bytes.error());
        known = fmt::format("{:016x}", engine::core::fnv1a64(*bytes));
      }
      if (known != made_of)
        return fail(ErrorCode::invalid_argument, "{}: a copy of another version of {} (the clip file changed since; make the copies again)",
                    f.string(), sources[it->second].path);
    }
    stream->set_meta("file", f.string());  // for index_build's errors
    sources[it->second].sensed.push_back(std::move(*stream));
    ++out.attached;
    given[it->second] = true;
  }
  out.clips = std::size_t(std::count(given.begin(), given.end(), true));
  return out;
}

engine::core::Result<engine::anim::Clip> load_index_clip(const IndexClip& ic) {
  auto clips = engine::assets::motion_load(ic.path);
  if (!clips) return engine::core::unexpected(clips.error());
  // index names are "stem" for one-clip files and "stem/animation" for several
  for (auto& c : *clips)
    if (ic.name == c.name || (ic.name.size() > c.name.size() && ic.name.compare(ic.name.size() - c.name.size(), c.name.size(), c.name) == 0 &&
                              ic.name[ic.name.size() - c.name.size() - 1] == '/'))
      return std::move(c);
  if (clips->size() == 1) return std::move(clips->front());
  return engine::core::fail(engine::core::ErrorCode::not_found, "{}: no animation for index clip '{}'", ic.path, ic.name);
}

}  // namespace motion_search

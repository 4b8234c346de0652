#pragma once
// Body stream CSV, version 1, exactly as ../shared/formats/body-stream.md: '#' comments anywhere
// (provenance as '# key: value'), a header naming the columns, `time` strictly increasing,
// J_x,J_y,J_z,J_c for the 15 joints, optional `weight`. A reader reports the file and line of the
// first problem and reads nothing more.

#include <engine/anim/body.hpp>
#include <engine/core/result.hpp>

#include <filesystem>
#include <string>
#include <string_view>

namespace engine::assets {

core::Result<anim::BodyStream> body_stream_parse(std::string_view text, const std::string& file_name);
core::Result<anim::BodyStream> body_stream_load(const std::filesystem::path& path);

/// CSV text: meta as '# key: value' comments, then header and rows (missing joints as nan).
std::string body_stream_write(const anim::BodyStream& stream);
core::Status body_stream_save(const std::filesystem::path& path, const anim::BodyStream& stream);

}  // namespace engine::assets

#pragma once
// A structural check of an OpenNI .oni recording before OpenNI's file driver opens it: Debian's
// libOniFile trusts every size in the file, and a truncated or corrupted recording makes it read
// past its buffers (a blind mutation test crashed it on 19 of 150 damaged copies of a real
// recording). This walks the record chain only; it does not interpret the records.
//
// Layout (OpenNI2's ONI format, little-endian): a 24-byte header ("NI10", an 8-byte version,
// the 8-byte largest timestamp, the 4-byte largest node id), then records, each a 28-byte header
// ("NIR\0", type, node id, fields size (which counts the header itself), payload size, the
// 8-byte position of the record it undoes) followed by its fields and payload.

#include <engine/core/result.hpp>

#include <filesystem>

namespace engine::input {

/// An error naming the file and the byte offset of the first record that is not well formed.
core::Status oni_check(const std::filesystem::path& path);

/// Reads the whole recording through OpenNI's file driver in a child process (the helper
/// `engine_oni_probe`): an error when the driver crashed or hung on it, or a frame was smaller
/// than its own size says, which is damage inside records that oni_check cannot see. OpenNI
/// refusing the file is not an error here (the caller's own open says why). The helper is looked
/// for at $ENGINE_ONI_PROBE, beside the running executable, then where the build put it; when it
/// is nowhere, the recording is opened unprobed with one warning.
core::Status oni_probe(const std::filesystem::path& path);

}  // namespace engine::input

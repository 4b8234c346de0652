#pragma once
// The importers' names for the text helpers of engine/core/text.hpp (file text going into error
// messages, logs and names: valid UTF-8, no control characters).

#include <engine/core/text.hpp>

namespace engine::assets {
using core::excerpt;
using core::name_sanitize;
using core::utf8_valid;
}  // namespace engine::assets

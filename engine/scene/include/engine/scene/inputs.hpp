#pragma once
// A performer's inputs from the command line's usual options: body stream files, a clip the
// Kinect simulator performs, an OpenNI2 sensor, as one input::BodyPlaylist played in turn.

#include <engine/core/result.hpp>
#include <engine/input/body_input.hpp>

#include <string>
#include <vector>

namespace engine::scene {

/// The simulated performance of `simulate` (empty: none) first, then each stream file in the
/// order given; with `openni_uri` (a device URI, '' for any, or a .oni file) the sensor alone.
/// Errors name the file that could not be read or the sensor that could not be opened.
core::Result<input::BodyPlaylist> playlist_load(const std::vector<std::string>& streams, const std::string& simulate,
                                                const std::string* openni_uri = nullptr);

}  // namespace engine::scene

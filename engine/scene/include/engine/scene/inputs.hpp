#pragma once
// A performer's inputs from the command line's usual options: body stream files, a clip the
// Kinect simulator performs, an OpenNI2 sensor, as one input::BodyPlaylist played in turn.

#include <engine/core/result.hpp>
#include <engine/input/body_input.hpp>
#include <engine/input/openni_source.hpp>

#include <string>
#include <vector>

namespace engine::scene {

/// The engine's depth body tracker (engine/bodytrack) as the tracking function a sensor's
/// TrackedBodySource runs, made when a sensor needs it: the model (`model`, empty for
/// BodyTracker::default_model_path()) is checked first, so its absence is one error naming it.
input::DepthTrackerFactory depth_tracker_factory(const std::string& model = "");

/// The simulated performance of `simulate` (empty: none) first, then each stream file in the
/// order given; with `openni_uri` (a device URI, '' for any, or a .oni file) the sensor alone,
/// its bodies from NiTE2 when installed, else from the depth tracker when its model is there,
/// else depth only (input::openni_body_source, automatic).
/// Errors name the file that could not be read or the sensor that could not be opened.
core::Result<input::BodyPlaylist> playlist_load(const std::vector<std::string>& streams, const std::string& simulate,
                                                const std::string* openni_uri = nullptr);

}  // namespace engine::scene

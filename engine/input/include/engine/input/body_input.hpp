#pragma once
// Bodies in the world: a BodyInput component holds a body source (a recorded stream, the Kinect
// simulator, a sensor) on an entity, and the input phase's system polls every one of them each
// frame into `recent`. Anything that wants a body (a live puppet, a capture window, a gesture
// detector) reads `recent` and needs nothing but engine::input; the motion-search module is one
// such reader. A BodyPlaylist plays body streams (or a live source) one after another on its
// entity's BodyInput.
//
//   input phase "input.poll_bodies": every BodyInput polls its source for the frames due by now
//   (install adds it; apps that want a playlist to move on by itself add update_body_playlists)

#include <engine/core/result.hpp>
#include <engine/core/time.hpp>
#include <engine/ecs/registry.hpp>
#include <engine/ecs/schedule.hpp>
#include <engine/input/body_source.hpp>

#include <memory>
#include <string>
#include <vector>

namespace engine::input {

/// A body source on an entity (the performer). Replacing `source` (or the component) is how an
/// app switches performers; readers that follow who is in front of the sensor see the new object.
struct BodyInput {
  std::unique_ptr<BodySource> source;
  std::vector<anim::BodyFrame> recent;  ///< frames polled this frame, oldest first
  bool lost = false;                     ///< the source disconnected (or failed); not polled again
  std::string lost_reason;
  /// The performer's id as the source reports it (sensor user id), set by the app.
  std::uint32_t user = 0;
};

/// Polls every BodyInput: `recent` gets the frames due by t.time_s; a failed poll or a source
/// that reports itself disconnected marks the input lost (with the reason, logged once).
void update_body_inputs(ecs::Registry& registry, const core::FrameTime& t);

/// One entry of a playlist: a body stream played once from its start, or a live source
/// (a sensor, a simulator) used as it is.
struct PlaylistEntry {
  std::string name;
  anim::BodyStream stream;
  std::unique_ptr<BodySource> live;  ///< when set, `stream` is ignored
};

/// Body streams played in turn on the entity's BodyInput.
struct BodyPlaylist {
  std::vector<PlaylistEntry> entries;
  std::size_t current = 0;  ///< the entry playing; entries.size() once all have played
  double started_s = 0.0;   ///< frame-clock time the current entry started
  bool done() const { return current >= entries.size(); }
};

/// Starts entry `playlist.current` at now_s on the entity (a new BodyInput: a new performer for
/// every reader); the entity must hold a BodyPlaylist. False when the playlist is done.
bool body_playlist_start(ecs::Registry& registry, ecs::Entity entity, double now_s);

/// Moves every playlist whose current source has finished to its next entry (at t.time_s).
void update_body_playlists(ecs::Registry& registry, const core::FrameTime& t);

/// Adds the body polling system to the "input" phase; a second call changes nothing, so every
/// module that reads bodies can call it from its own install.
core::Status install(ecs::Registry& registry, ecs::Schedule& schedule);

}  // namespace engine::input

#pragma once
// Training copies for what a person in front of a sensor does differently from a mocap actor.
//
// On the spot: a Kinect user has no room to travel, so a walk or a run is performed on the spot,
// feet stepping under the hips instead of reaching forward and back. For a clip whose performer
// travels (the torso's 1-second moving average moves faster than kMinTravelSpeed), the copy
// removes the travel and swings each leg mostly up and down: the hip-to-foot vector keeps its
// length and its sideways part, its part along the direction of travel is scaled by
// kOnTheSpotSwing, and the knee is placed by two-bone IK (thigh and shank lengths kept, bending
// forward). A foot that swings through with a bent knee therefore rises, as a stepping foot does.

#include <engine/anim/body.hpp>

#include <span>
#include <vector>

namespace motion_search {

inline constexpr double kMinTravelSpeed = 0.3;  ///< m/s, mean over the clip
inline constexpr float kOnTheSpotSwing = 0.5f;

/// Mean horizontal speed of the torso's 1-second moving average (m/s); 0 for fewer than 2 frames.
double body_travel_speed(std::span<const engine::anim::BodyFrame> frames);

/// The stream performed on the spot, or empty when the performer does not travel.
std::vector<engine::anim::BodyFrame> on_the_spot(std::span<const engine::anim::BodyFrame> frames);

}  // namespace motion_search

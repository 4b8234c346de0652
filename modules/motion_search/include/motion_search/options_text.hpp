#pragma once
// The text forms of the confidence options, parsed in one place for the command line and any app:
//   time confidence  "A-B=W,..."    seconds A to B of a window weighted W in [0, 1] (eq. 3)
//   part confidence  "PART=W,..."   a preset confidence per body part (head, torso, left_arm,
//                                   right_arm, left_leg, right_leg), W in [0, 1]
// Errors name the option (`option`) and the offending item.

#include <motion_search/feature_layout.hpp>

#include <engine/core/result.hpp>

#include <array>
#include <string_view>
#include <vector>

namespace motion_search {

engine::core::Result<std::vector<TimeConfidence>> time_confidence_parse(std::string_view text,
                                                                        std::string_view option = "--time-confidence");

/// Sets the parts the text names in `out`; the others keep their value.
engine::core::Status part_confidence_parse(std::string_view text, std::array<float, kParts>& out,
                                           std::string_view option = "--part-confidence");

}  // namespace motion_search

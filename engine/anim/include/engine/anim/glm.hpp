#pragma once
// One place that configures GLM for the whole engine (quaternions stored w,x,y,z in glm::quat;
// glTF stores x,y,z,w: use glm::make_quat on glTF data, never the constructor).
#ifndef GLM_ENABLE_EXPERIMENTAL
#define GLM_ENABLE_EXPERIMENTAL
#endif
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/gtx/quaternion.hpp>

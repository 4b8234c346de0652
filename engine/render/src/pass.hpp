#pragma once
// What every pass is given while a frame is recorded. A pass is one struct in its own file
// (mesh_pass, line_pass; the UI overlay in ui_layer) that owns its pipeline and its data, gathers
// the frame's draws from the Renderer's draw_* calls, copies them into GPU memory in prepare()
// and records them in record(). To add one: a struct of that shape, a member and a draw_* call on
// Renderer, and one line each in end_frame's prepare and record lists (renderer.cpp).

#include "resources.hpp"

#include <cstdint>
#include <vector>

namespace engine::render {

struct FrameContext {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  std::uint32_t slot = 0;                    ///< frame slot index (per-slot buffers)
  VkDescriptorSet scene_set = VK_NULL_HANDLE;  ///< set 0: Scene UBO (binding 0), joint palette SSBO (binding 1)
  std::vector<Buffer>* garbage = nullptr;    ///< freed once this slot's fence next signals
};

/// Something drawn last inside the frame's render pass (the ImGui layer). The renderer holds a
/// non-owning pointer and the two may go in either order: an overlay that goes first takes itself
/// off the renderer; a renderer that goes first calls detach(), after which the overlay frees
/// what it made on the device and never touches the renderer again.
class Overlay {
 public:
  virtual ~Overlay() = default;
  virtual void record(const FrameContext& frame) = 0;
  /// The renderer is going (its device still alive, idle): release everything made on it.
  virtual void detach() = 0;
};

}  // namespace engine::render

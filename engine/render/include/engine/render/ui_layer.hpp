#pragma once
// A Dear ImGui overlay drawn on top of each frame of a Renderer: the optional part of the
// renderer that links ImGui and, for a window's input, GLFW (CMake target engine::render_ui).
// The layer owns its ImGui context; new_frame makes it current, so two layers (two renderers)
// do not share state. With a GLFW surface it takes the window's input; headless it draws at the
// target's size (so panels show in the written frames). After new_frame() the app calls ImGui::
// functions (include <imgui.h>); the renderer's end_frame draws them.

#include <engine/core/result.hpp>
#include <engine/platform/surface.hpp>
#include <engine/render/renderer.hpp>

#include <memory>

struct ImGuiContext;

namespace engine::render {

class UiLayer {
 public:
  /// `window` null: headless. The layer and the renderer may be destroyed in either order: when
  /// the renderer goes first it detaches the layer (which frees its device objects then, and
  /// draws nothing after); the window, like the renderer's surface, must outlive the renderer.
  static core::Result<std::unique_ptr<UiLayer>> create(Renderer& renderer, platform::GlfwSurface* window);
  ~UiLayer();
  UiLayer(const UiLayer&) = delete;
  UiLayer& operator=(const UiLayer&) = delete;

  /// Starts an ImGui frame for the renderer's frame in progress (call after begin_frame); nothing
  /// once the renderer has gone.
  void new_frame(float dt_s);
  /// False once its renderer has been destroyed.
  bool attached() const;
  /// This layer's context (current after new_frame).
  ImGuiContext* context() const;

  struct Impl;

 private:
  explicit UiLayer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace engine::render

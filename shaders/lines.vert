#version 450
// Debug lines (ground grid, 15-joint body skeletons), coloured per vertex.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_color;
layout(set = 0, binding = 0) uniform Scene {
  mat4 view_proj;
  vec4 light_dir;
  vec4 light_color;
  vec4 ambient;
} scene;
layout(location = 0) out vec3 v_color;
void main() {
  v_color = in_color;
  gl_Position = scene.view_proj * vec4(in_position, 1.0);
}

#version 450
layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec2 v_uv;
layout(location = 0) out vec4 out_color;

layout(set = 0, binding = 0) uniform Scene {
  mat4 view_proj;
  vec4 light_dir;
  vec4 light_color;
  vec4 ambient;
} scene;
layout(set = 1, binding = 0) uniform sampler2D base_texture;

layout(push_constant) uniform Push {
  mat4 model;
  vec4 base_color;
  uint palette_offset;
  uint skinned;
  uint flags;
  uint has_texture;
} pc;

void main() {
  vec4 base = pc.base_color;
  if (pc.has_texture != 0u) base *= texture(base_texture, v_uv);
  if ((pc.flags & 1u) != 0u) {
    out_color = vec4(base.rgb, 1.0);
    return;
  }
  vec3 n = normalize(v_normal);
  float diffuse = abs(dot(n, -normalize(scene.light_dir.xyz)));  // two-sided: glTF meshes are often open
  vec3 lit = scene.ambient.rgb + scene.light_color.rgb * diffuse;
  out_color = vec4(base.rgb * lit, 1.0);
}

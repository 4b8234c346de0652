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
  uint flags;          // bit 0: unlit; bit 1: depth and part output
  uint has_texture;
} pc;

void main() {
  if ((pc.flags & 2u) != 0u) {
    // depth and body part (render::decode_depth_parts): window depth in 24 bits over r, g, b;
    // the part, carried as the vertex's u coordinate (one value per triangle), in a
    uint q = uint(clamp(gl_FragCoord.z, 0.0, 1.0) * 16777215.0 + 0.5);
    out_color = vec4(float(q >> 16) / 255.0, float((q >> 8) & 255u) / 255.0, float(q & 255u) / 255.0,
                     clamp(floor(v_uv.x + 0.5), 0.0, 255.0) / 255.0);
    return;
  }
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

#version 450
// GPU skinning from a joint-matrix palette (up to 4 weights per vertex), then a simple lit material.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in uvec4 in_joints;
layout(location = 4) in vec4 in_weights;

layout(set = 0, binding = 0) uniform Scene {
  mat4 view_proj;
  vec4 light_dir;     // xyz: direction the light travels
  vec4 light_color;
  vec4 ambient;
} scene;
layout(std430, set = 0, binding = 1) readonly buffer Palette { mat4 joints[]; } palette;

layout(push_constant) uniform Push {
  mat4 model;          // node global matrix (unskinned meshes)
  vec4 base_color;
  uint palette_offset; // first joint matrix of this skin in the palette
  uint skinned;
  uint flags;          // bit 0: unlit (flat base colour)
  uint has_texture;
} pc;

layout(location = 0) out vec3 v_normal;
layout(location = 1) out vec2 v_uv;

void main() {
  mat4 m = pc.model;
  if (pc.skinned != 0u) {
    m = in_weights.x * palette.joints[pc.palette_offset + in_joints.x] +
        in_weights.y * palette.joints[pc.palette_offset + in_joints.y] +
        in_weights.z * palette.joints[pc.palette_offset + in_joints.z] +
        in_weights.w * palette.joints[pc.palette_offset + in_joints.w];
  }
  vec4 world = m * vec4(in_position, 1.0);
  v_normal = normalize(mat3(m) * in_normal);
  v_uv = in_uv;
  gl_Position = scene.view_proj * world;
}

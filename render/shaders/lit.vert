#version 330 core
// Lit triangle meshes (terrain, helicopters, markers): world-space normal and position.
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in float a_tint;

uniform mat4 u_model;
uniform mat4 u_view_proj;
uniform vec3 u_tint;

out vec3 v_normal;
out vec3 v_color;
out vec3 v_world;

void main() {
  vec4 world = u_model * vec4(a_pos, 1.0);
  v_world = world.xyz;
  v_normal = mat3(u_model) * a_normal;  // model matrices are rotation * uniform scale
  v_color = mix(a_color, a_color * u_tint, a_tint);
  gl_Position = u_view_proj * world;
}

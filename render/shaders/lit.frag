#version 330 core
// One directional sun + sky ambient, two-sided, with distance fog towards the sky colour.
in vec3 v_normal;
in vec3 v_color;
in vec3 v_world;

uniform vec3 u_light_dir;   // towards the sun, unit
uniform vec3 u_eye;
uniform vec3 u_fog_color;
uniform float u_fog_density;  // 1/m
uniform float u_ambient;

out vec4 frag_color;

void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  float diffuse = max(dot(n, u_light_dir), 0.0);
  float sky = 0.5 + 0.5 * n.z;
  vec3 color = v_color * (u_ambient * (0.7 + 0.3 * sky) + (1.0 - u_ambient) * diffuse);
  float dist = length(v_world - u_eye);
  float fog = 1.0 - exp(-u_fog_density * dist);
  frag_color = vec4(mix(color, u_fog_color, clamp(fog, 0.0, 0.6)), 1.0);
}

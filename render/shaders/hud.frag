#version 330 core
// Text from the bitmap-font atlas (one byte per texel, 255 = ink) or solid panels.
in vec2 v_uv;
in vec4 v_color;

uniform sampler2D u_font;

out vec4 frag_color;

void main() {
  float ink = v_uv.x < 0.0 ? 1.0 : texture(u_font, v_uv).r;
  if (ink < 0.5) discard;
  frag_color = v_color;
}

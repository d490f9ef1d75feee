#version 330 core
// Nearest texel, no filtering, no blending: at a whole-number scale each
// window pixel shows exactly one texel of the library's offscreen result.
uniform sampler2D u_picture;
in vec2 v_uv;
out vec4 o_color;
void main() {
    o_color = vec4(texture(u_picture, v_uv).rgb, 1.0);
}

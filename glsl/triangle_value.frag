// §3.2/§3.3, Figure 6 rows 6 and 15 (the paper's separate value pass,
// `--passes 2`): shade each triangle with the data values at its vertices;
// the GL interpolates them across the triangle. Into R32F the value goes as
// is; into an 8-bit target (a 2004 card's framebuffer) it is first
// normalised to the scalar range [lo, hi].
// Composed after glsl/id_encoding.glsl and glsl/cell_filter.glsl (see
// peel::passes).
in float v_value;
flat in uint v_id;

uniform int u_normalise;   // 0: R32F, 1: 8-bit
uniform vec2 u_range;      // (lo, 1 / (hi − lo)), used when normalising

layout(location = 1) out vec4 o_value;

void main() {
    DISCARD_FILTERED(v_id)
    float v = u_normalise != 0 ? clamp((v_value - u_range.x) * u_range.y, 0.0, 1.0) : v_value;
    o_value = vec4(v, 0.0, 0.0, 1.0);
}

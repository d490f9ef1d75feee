// Rows 12 and 15 in one draw (the default, `--passes 1`): the triangle ID
// into colour attachment 0 (RGBA8, read as BGRA, as triangle_id.frag) and
// the data value into attachment 1 (R32F or R8, as triangle_value.frag),
// under one depth test: the fragment that wins the depth test writes both,
// so the two readbacks describe the same triangle by construction. A test
// (tests/render_passes.rs) checks that this gives the same bits as the
// paper's two passes.
// Composed after glsl/id_encoding.glsl and glsl/cell_filter.glsl (see
// peel::passes).
in float v_value;
flat in uint v_id;

uniform int u_normalise;   // 0: R32F, 1: 8-bit
uniform vec2 u_range;      // (lo, 1 / (hi − lo)), used when normalising

layout(location = 0) out vec4 o_id;
layout(location = 1) out vec4 o_value;

void main() {
    DISCARD_FILTERED(v_id)
    o_id = encode_id(v_id);
    float v = u_normalise != 0 ? clamp((v_value - u_range.x) * u_range.y, 0.0, 1.0) : v_value;
    o_value = vec4(v, 0.0, 0.0, 1.0);
}

#version 450 core
// §3.2/§3.3, Figure 6 rows 6 and 15: shade each triangle with the data
// values at its vertices; the GL interpolates them across the triangle.
// Into R32F the value goes as is; into an 8-bit target (a 2004 card's
// framebuffer) it is first normalised to the scalar range [lo, hi].
// The cell filter discards fragments as in the ID shader.
in float v_value;
flat in uint v_id;

uniform int u_normalise;   // 0: R32F, 1: 8-bit
uniform vec2 u_range;      // (lo, 1 / (hi − lo)), used when normalising
uniform bool u_cell_filter;
layout(binding = 0) uniform usampler2D u_held_cells;
layout(binding = 1) uniform sampler2D u_depth_floor;

layout(location = 0) out vec4 o_value;

void main() {
    if (u_cell_filter) {
        ivec2 pixel = ivec2(gl_FragCoord.xy);
        uint held = texelFetch(u_held_cells, pixel, 0).r;
        // 0xFFFFFFFE: any cell, depth floor only (the hull entry peel).
        if (held != 0xFFFFFFFFu
            && ((held != 0xFFFFFFFEu && held != v_id / 12u)
                || gl_FragCoord.z <= texelFetch(u_depth_floor, pixel, 0).r)) {
            discard;
        }
    }
    float v = u_normalise != 0 ? clamp((v_value - u_range.x) * u_range.y, 0.0, 1.0) : v_value;
    o_value = vec4(v, 0.0, 0.0, 1.0);
}

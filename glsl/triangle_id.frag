#version 450 core
// §3.2/§3.3, Figure 6 rows 3 and 12: shade each triangle with its unique
// Triangle_ID, packed so that glReadPixels(GL_BGRA, GL_UNSIGNED_BYTE)
// yields it as a little-endian u32: R = byte 2, G = byte 1, B = byte 0,
// A = byte 3. (The ID comes from a flat vertex attribute, not from
// gl_PrimitiveID: on llvmpipe, Mesa 22.3, gl_PrimitiveID without a geometry
// shader is wrong for some triangles once face culling is on.)
//
// Cell filter (re-passes only, see peel::stuck): a pixel whose entry in the
// held-cell texture is a cell keeps only that cell's fragments (Cell_ID =
// Triangle_ID / 12) beyond its depth floor; 0xFFFFFFFF leaves it unfiltered.
flat in uint v_id;

uniform bool u_cell_filter;
layout(binding = 0) uniform usampler2D u_held_cells;
layout(binding = 1) uniform sampler2D u_depth_floor;

layout(location = 0) out vec4 o_id;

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
    o_id = unpackUnorm4x8(v_id).zyxw;
}

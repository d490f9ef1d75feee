// §3.2/§3.3, Figure 6 rows 3 and 12: shade each triangle with its unique
// Triangle_ID, packed so that glReadPixels(GL_BGRA, GL_UNSIGNED_BYTE)
// yields it as a little-endian u32: R = byte 2, G = byte 1, B = byte 0,
// A = byte 3. (The ID comes from the provoking vertex's index, not from
// gl_PrimitiveID: on llvmpipe, Mesa 22.3, gl_PrimitiveID without a geometry
// shader is wrong for some triangles once face culling is on.)
// Composed after glsl/id_encoding.glsl and glsl/cell_filter.glsl (see
// peel::passes).
flat in uint v_id;

layout(location = 0) out vec4 o_id;

void main() {
    DISCARD_FILTERED(v_id)
    o_id = encode_id(v_id);
}

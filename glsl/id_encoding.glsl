// §3.1: the Triangle_ID as a colour, packed so that glReadPixels(GL_BGRA,
// GL_UNSIGNED_BYTE) yields it as a little-endian u32: R = byte 2,
// G = byte 1, B = byte 0, A = byte 3. Each byte b is written as b / 255,
// which the RGBA8 target stores as round(255 · b / 255) = b exactly
// (tests/gl_context.rs reads back IDs that use all four bytes). The same
// bytes as GLSL 4.00's unpackUnorm4x8(id).zyxw, with shifts and masks so
// that the shaders stay at GLSL 3.30.
vec4 encode_id(uint id) {
    return vec4(uvec4((id >> 16) & 0xFFu, (id >> 8) & 0xFFu, id & 0xFFu, id >> 24)) / 255.0;
}

#version 450 core
// Every pass (IDs, data values, line mode) draws a streamed list of whole
// triangles, three vertices each: node position (re-centred, f32), the
// node's scalar, and the triangle's ID as an integer attribute, flat (the
// same at all three corners). `invariant` makes the ID pass and the value
// pass of one iteration rasterise the very same depths, so the value read
// at a pixel belongs to the triangle whose ID was read there.
layout(location = 0) in vec3 a_position;
layout(location = 1) in float a_value;
layout(location = 2) in uint a_id;

uniform mat4 u_view_projection;

out float v_value;
flat out uint v_id;
invariant gl_Position;

void main() {
    gl_Position = u_view_projection * vec4(a_position, 1.0);
    v_value = a_value;
    v_id = a_id;
}

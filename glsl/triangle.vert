#version 330 core
// Every pass draws triangles of the static vertex buffer built once per grid
// in pre-processing (§3.1): cell c owns the 12 vertices 12c … 12c+11, each a
// copy of one cell corner (node position re-centred to f32, the node's
// scalar). Vertex 12c+r is the provoking (last) vertex of the cell's
// triangle r, so its index *is* that triangle's ID (Triangle_ID = 12·cell +
// r, §3.1): the ID is gl_VertexID, passed on flat. (`u_id_offset` is 0 in
// every pass of the renderer; the ID-encoding tests set it to reach IDs
// beyond any vertex buffer.) `invariant` makes every
// pass of one iteration rasterise the very same depths, so the value read at
// a pixel belongs to the triangle whose ID was read there.
layout(location = 0) in vec3 a_position;
layout(location = 1) in float a_value;

uniform mat4 u_view_projection;
uniform uint u_id_offset;

out float v_value;
flat out uint v_id;
invariant gl_Position;

void main() {
    gl_Position = u_view_projection * vec4(a_position, 1.0);
    v_value = a_value;
    v_id = uint(gl_VertexID) + u_id_offset;
}

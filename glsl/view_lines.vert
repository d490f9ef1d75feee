#version 330 core
// `curvipeel view`: the active cells' edges, with the renderer's own
// view-projection (positions re-centred on the grid's centre, as the
// renderer's static vertex buffer).
uniform mat4 u_view_projection;
layout(location = 0) in vec3 a_position;
void main() {
    gl_Position = u_view_projection * vec4(a_position, 1.0);
}

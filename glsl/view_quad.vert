#version 330 core
// `curvipeel view`: a full-window quad showing one of the trace's pictures.
// The picture's first row is its top row, so texture row 0 goes to the top
// of the window (y = +1 in NDC).
out vec2 v_uv;
void main() {
    vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));
    v_uv = vec2(corner.x, 1.0 - corner.y);
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}

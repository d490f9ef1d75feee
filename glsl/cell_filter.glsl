// The cell filter of the re-passes (peel::repairs::filtered), shared
// by every fragment shader: each program is compiled twice, with
// CELL_FILTER 0 for ordinary passes (no discard, no texture fetch) and 1 for
// the re-passes. A pixel whose entry in the held-cell texture is a cell
// keeps only that cell's fragments (Cell_ID = Triangle_ID / 12) beyond its
// depth floor; 0xFFFFFFFF leaves the pixel unfiltered; 0xFFFFFFFE keeps any
// cell beyond the floor (the hull entry peel).
// The samplers read texture units 0 and 1 (set with glUniform1i after
// linking: GLSL 3.30 has no layout(binding)).
#if CELL_FILTER
uniform usampler2D u_held_cells;
uniform sampler2D u_depth_floor;

bool filtered_out(uint id) {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    uint held = texelFetch(u_held_cells, pixel, 0).r;
    return held != 0xFFFFFFFFu
        && ((held != 0xFFFFFFFEu && held != id / 12u)
            || gl_FragCoord.z <= texelFetch(u_depth_floor, pixel, 0).r);
}
#define DISCARD_FILTERED(id) if (filtered_out(id)) { discard; }
#else
#define DISCARD_FILTERED(id)
#endif

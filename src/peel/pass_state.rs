//! The fixed-function state of a pass (Figure 2 and Figure 6): which faces
//! are culled, which depth test, filled or line mode; and how many draws
//! one pass takes.

/// Which faces the rasteriser drops (Figure 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cull {
    /// Back-face culling: the faces turned toward the eye remain, entry
    /// faces (Figure 2(b); §3.2 rows 1–7).
    Back,
    /// Front-face culling: the faces turned away remain, exit faces
    /// (Figure 2(c); §3.3 rows 8–19).
    Front,
    /// No culling (line-mode illustrations, re-passes).
    None,
}

/// The depth test of a pass and the depth it clears to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DepthTest {
    /// GL_LESS, depth cleared to 1: the nearest surface.
    Less,
    /// GL_GREATER, depth cleared to 0: the farthest surface (§3.2 re-entry).
    Greater,
}

/// Filled triangles or their edges (glPolygonMode GL_LINE, Figure 4(a)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fill {
    Solid,
    Lines,
}

/// Everything a pass's result depends on besides the triangles and camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PassState {
    pub cull: Cull,
    pub depth: DepthTest,
    pub fill: Fill,
}

impl PassState {
    /// §3.2 entry passes: back-face culling; LESS for the first entry,
    /// GREATER for the potential re-entry.
    pub const ENTRY: PassState = PassState {
        cull: Cull::Back,
        depth: DepthTest::Less,
        fill: Fill::Solid,
    };
    pub const REENTRY: PassState = PassState {
        cull: Cull::Back,
        depth: DepthTest::Greater,
        fill: Fill::Solid,
    };
    /// §3.3 peeling passes: front-face culling, LESS: the nearest exit face.
    pub const EXIT: PassState = PassState {
        cull: Cull::Front,
        depth: DepthTest::Less,
        fill: Fill::Solid,
    };
    /// Re-passes (`repairs::edge_ties`, `repairs::no_progress`): no
    /// culling, LESS, with the cell filter: the nearest crossing of the
    /// ray's own cell boundary beyond its position.
    pub const OWN_CELL: PassState = PassState {
        cull: Cull::None,
        depth: DepthTest::Less,
        fill: Fill::Solid,
    };
}

/// How the IDs (rows 12–14) and the data values (rows 15–16) of one pass
/// are drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum PassCount {
    /// One draw into two colour attachments (IDs RGBA8, values R32F) under
    /// one depth test (the default).
    #[default]
    One,
    /// The paper's two passes: the triangle list drawn twice, first shaded
    /// with IDs, then with data values, each with its own clear and
    /// readback (`--passes 2`).
    Two,
}

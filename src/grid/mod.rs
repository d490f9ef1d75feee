//! Grid input: the curvilinear grid model shared by every part of the renderer.
//!
//! A curvilinear grid is a rectilinear index space (ni × nj × nk nodes, i
//! fastest) mapped to arbitrary positions in space; every node carries one
//! scalar. Cells are the (ni−1)(nj−1)(nk−1) hexahedra between neighbouring
//! nodes. Positions are kept in f64 so that grids far from the origin can be
//! re-centred exactly before they go to the GPU in f32 (see `gl_positions`).

pub mod datasets;
pub mod deltawing;
pub mod formats;
pub mod geometric;
pub mod iblank;
pub mod multiblock;
pub mod plot3d;
pub mod pvts;
pub mod q_functions;
pub mod raw;
pub mod stiff;
pub mod synthetic;
pub mod vtk_legacy;
pub mod vtk_xml;
pub mod vts;
pub mod vts_samples;

use crate::error::{Error, Result};
use glam::DVec3;

/// How the grid's positions were given. Rectilinear volumes (Neghip) have
/// implicit positions; the renderer treats both kinds the same way.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum GridKind {
    Curvilinear,
    Rectilinear,
}

impl GridKind {
    pub fn as_str(self) -> &'static str {
        match self {
            GridKind::Curvilinear => "curvilinear",
            GridKind::Rectilinear => "rectilinear",
        }
    }
}

/// Axis-aligned bounds of the node positions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub min: DVec3,
    pub max: DVec3,
}

impl Bounds {
    pub fn center(&self) -> DVec3 {
        0.5 * (self.min + self.max)
    }
    pub fn diagonal(&self) -> f64 {
        (self.max - self.min).length()
    }
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
    pub fn corners(&self) -> [DVec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            DVec3::new(a.x, a.y, a.z),
            DVec3::new(b.x, a.y, a.z),
            DVec3::new(a.x, b.y, a.z),
            DVec3::new(b.x, b.y, a.z),
            DVec3::new(a.x, a.y, b.z),
            DVec3::new(b.x, a.y, b.z),
            DVec3::new(a.x, b.y, b.z),
            DVec3::new(b.x, b.y, b.z),
        ]
    }
}

/// A structured grid: node positions and one scalar per node, i fastest.
///
/// A multi-block grid ([`multiblock`]) is one lattice too: its blocks sit in
/// boxes of the lattice's index space, and every cell outside them is a
/// *void* cell that belongs to no block (`blocks` lists the boxes; empty for
/// a single-block grid, whose every cell is real).
#[derive(Clone, Debug)]
pub struct CurvilinearGrid {
    name: String,
    kind: GridKind,
    node_dims: [usize; 3],
    positions: Vec<DVec3>,
    scalars: Vec<f32>,
    scalar_name: String,
    iblank: Option<Vec<i32>>,
    blocks: Vec<GridBlock>,
    /// Whether some node's iblank marks a hole ([`iblank`]): cells with a
    /// hole node are void, as the cells between blocks are.
    has_holes: bool,
    coordinate_precision: CoordinatePrecision,
    welded: NodeWeld,
}

/// How precisely the node coordinates were stored: the round-off by which
/// two copies of one node, written with separate blocks, may differ
/// (`preprocess::seams` joins faces within a few of its ulps).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CoordinatePrecision {
    Float32,
    Float64,
}

impl CoordinatePrecision {
    /// Machine epsilon: one ulp of a coordinate in [1, 2).
    pub fn epsilon(self) -> f64 {
        match self {
            CoordinatePrecision::Float32 => f32::EPSILON as f64,
            CoordinatePrecision::Float64 => f64::EPSILON,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            CoordinatePrecision::Float32 => "float32",
            CoordinatePrecision::Float64 => "float64",
        }
    }
    /// Float32 when every coordinate is a float32 value (what a reader that
    /// does not say gets: a grid computed in f64 is rarely f32-exact).
    pub fn of_positions(positions: &[DVec3]) -> CoordinatePrecision {
        let f32_exact = |v: f64| (v as f32) as f64 == v;
        if positions
            .iter()
            .all(|p| f32_exact(p.x) && f32_exact(p.y) && f32_exact(p.z))
        {
            CoordinatePrecision::Float32
        } else {
            CoordinatePrecision::Float64
        }
    }
}

/// Nodes moved onto the node they were joined with (`preprocess::seams::weld`):
/// how many, and the farthest any moved.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct NodeWeld {
    pub nodes: usize,
    pub max_distance: f64,
}

/// Where one block of a multi-block grid sits in the lattice: its node dims
/// and the lattice index of its node (0, 0, 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GridBlock {
    pub node_dims: [usize; 3],
    pub node_offset: [usize; 3],
}

impl GridBlock {
    /// Whether lattice cell `c` is one of this block's cells.
    pub fn holds_cell(&self, c: [usize; 3]) -> bool {
        (0..3).all(|a| {
            c[a] >= self.node_offset[a] && c[a] + 1 < self.node_offset[a] + self.node_dims[a]
        })
    }
    /// (ni−1)(nj−1)(nk−1).
    pub fn cell_count(&self) -> usize {
        self.node_dims.iter().map(|d| d - 1).product()
    }
}

/// Upper bound on the number of nodes a grid may have: a guard against dims
/// read from a corrupt header that would otherwise ask for terabytes.
pub const MAX_NODES: usize = 1 << 28;

impl CurvilinearGrid {
    /// Builds a grid and checks that it can be rendered: at least one cell
    /// along every axis, one position and one scalar per node, every position
    /// finite. Scalars may be any finite value.
    pub fn new(
        name: impl Into<String>,
        kind: GridKind,
        node_dims: [usize; 3],
        positions: Vec<DVec3>,
        scalars: Vec<f32>,
        scalar_name: impl Into<String>,
        iblank: Option<Vec<i32>>,
    ) -> Result<Self> {
        let name = name.into();
        let nodes = checked_node_count(&name, node_dims)?;
        if positions.len() != nodes {
            return Err(Error::grid(
                &name,
                format!("{nodes} node positions for dims {node_dims:?}"),
                format!("{}", positions.len()),
            ));
        }
        if scalars.len() != nodes {
            return Err(Error::grid(
                &name,
                format!("{nodes} scalars for dims {node_dims:?}"),
                format!("{}", scalars.len()),
            ));
        }
        if let Some(bad) = positions.iter().position(|p| !p.is_finite()) {
            return Err(Error::grid(
                &name,
                "finite node coordinates",
                format!("{:?} at node {bad}", positions[bad]),
            ));
        }
        if let Some(bad) = scalars.iter().position(|s| !s.is_finite()) {
            return Err(Error::grid(
                &name,
                "finite scalar values",
                format!("{} at node {bad}", scalars[bad]),
            ));
        }
        if let Some(ib) = &iblank {
            if ib.len() != nodes {
                return Err(Error::grid(
                    &name,
                    format!("{nodes} iblank values"),
                    format!("{}", ib.len()),
                ));
            }
        }
        let has_holes = iblank.as_ref().is_some_and(|ib| {
            ib.iter()
                .any(|&v| iblank::classify(v) == iblank::NodeBlank::Hole)
        });
        let coordinate_precision = CoordinatePrecision::of_positions(&positions);
        Ok(CurvilinearGrid {
            name,
            kind,
            node_dims,
            positions,
            scalars,
            scalar_name: scalar_name.into(),
            iblank,
            blocks: Vec::new(),
            has_holes,
            coordinate_precision,
            welded: NodeWeld::default(),
        })
    }

    /// Says how precisely the coordinates were stored (a reader that knows:
    /// PLOT3D's precision); otherwise inferred from the values.
    pub fn with_coordinate_precision(mut self, precision: CoordinatePrecision) -> Self {
        self.coordinate_precision = precision;
        self
    }

    pub fn coordinate_precision(&self) -> CoordinatePrecision {
        self.coordinate_precision
    }

    /// Moves each `(node, onto)`'s node to the position of `onto` (the
    /// weld of joined nodes, `preprocess::seams::weld`); counted in
    /// [`CurvilinearGrid::welded`]. Positions stay finite: they are copies.
    pub fn weld_nodes(&mut self, moves: &[(usize, usize)]) -> NodeWeld {
        let mut done = NodeWeld::default();
        for &(node, onto) in moves {
            let target = self.positions[onto];
            let d = (self.positions[node] - target).length();
            if d > 0.0 {
                self.positions[node] = target;
                done.nodes += 1;
                done.max_distance = done.max_distance.max(d);
            }
        }
        self.welded.nodes += done.nodes;
        self.welded.max_distance = self.welded.max_distance.max(done.max_distance);
        done
    }

    /// What [`CurvilinearGrid::weld_nodes`] moved so far.
    pub fn welded(&self) -> NodeWeld {
        self.welded
    }

    /// Marks the grid as multi-block: `blocks` are the boxes of the lattice
    /// that hold cells; every other cell is void (see [`multiblock`]). Each
    /// box must lie inside the lattice and have a cell along every axis.
    pub fn with_blocks(mut self, blocks: Vec<GridBlock>) -> Result<Self> {
        for (b, block) in blocks.iter().enumerate() {
            let fits = (0..3).all(|a| {
                block.node_dims[a] >= 2
                    && block.node_offset[a] + block.node_dims[a] <= self.node_dims[a]
            });
            if !fits {
                return Err(Error::grid(
                    &self.name,
                    format!(
                        "blocks of at least 2 nodes per axis inside the lattice {:?}",
                        self.node_dims
                    ),
                    format!("block {b}: {block:?}"),
                ));
            }
        }
        self.blocks = blocks;
        Ok(self)
    }

    /// The blocks of a multi-block grid; empty for a single-block grid.
    pub fn blocks(&self) -> &[GridBlock] {
        &self.blocks
    }

    /// Whether lattice cell `c` holds no volume of the scene: it belongs to
    /// no block of a multi-block grid, or one of its nodes is a hole of the
    /// iblank (OVERFLOW's blanking, [`iblank`]). Never for a single-block
    /// grid without holes.
    pub fn is_void_cell(&self, c: [usize; 3]) -> bool {
        (!self.blocks.is_empty() && !self.blocks.iter().any(|b| b.holds_cell(c)))
            || (self.has_holes && self.is_blanked_cell(c))
    }

    /// Whether some node of cell `c` is a hole of the iblank.
    pub fn is_blanked_cell(&self, c: [usize; 3]) -> bool {
        let Some(ib) = self.iblank.as_deref().filter(|_| self.has_holes) else {
            return false;
        };
        (0..8).any(|n| {
            let node = self.node_index(c[0] + (n & 1), c[1] + ((n >> 1) & 1), c[2] + (n >> 2));
            iblank::classify(ib[node]) == iblank::NodeBlank::Hole
        })
    }

    /// Whether some cell is void ([`CurvilinearGrid::is_void_cell`]): the
    /// grid is multi-block or has holes.
    pub fn has_void_cells(&self) -> bool {
        !self.blocks.is_empty() || self.has_holes
    }

    /// The block holding lattice cell `c` (0 for a single-block grid).
    pub fn block_of_cell(&self, c: [usize; 3]) -> Option<usize> {
        if self.blocks.is_empty() {
            return Some(0);
        }
        self.blocks.iter().position(|b| b.holds_cell(c))
    }

    /// The cells of the blocks: `cell_count()` less the void cells.
    pub fn block_cell_count(&self) -> usize {
        if self.blocks.is_empty() {
            self.cell_count()
        } else {
            self.blocks.iter().map(GridBlock::cell_count).sum()
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn kind(&self) -> GridKind {
        self.kind
    }
    pub fn node_dims(&self) -> [usize; 3] {
        self.node_dims
    }
    /// Cells along each axis: one fewer than nodes.
    pub fn cell_dims(&self) -> [usize; 3] {
        [
            self.node_dims[0] - 1,
            self.node_dims[1] - 1,
            self.node_dims[2] - 1,
        ]
    }
    pub fn node_count(&self) -> usize {
        self.positions.len()
    }
    /// (ni−1)(nj−1)(nk−1): the number the paper's Table 2 lists.
    pub fn cell_count(&self) -> usize {
        let c = self.cell_dims();
        c[0] * c[1] * c[2]
    }
    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }
    pub fn scalars(&self) -> &[f32] {
        &self.scalars
    }
    pub fn scalar_name(&self) -> &str {
        &self.scalar_name
    }
    pub fn iblank(&self) -> Option<&[i32]> {
        self.iblank.as_deref()
    }
    /// Linear node index, i fastest.
    pub fn node_index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.node_dims[0] * (j + self.node_dims[1] * k)
    }
    pub fn position(&self, i: usize, j: usize, k: usize) -> DVec3 {
        self.positions[self.node_index(i, j, k)]
    }
    pub fn bounds(&self) -> Bounds {
        let mut min = DVec3::splat(f64::INFINITY);
        let mut max = DVec3::splat(f64::NEG_INFINITY);
        for p in &self.positions {
            min = min.min(*p);
            max = max.max(*p);
        }
        Bounds { min, max }
    }
    /// (min, max) of the scalar field.
    pub fn scalar_range(&self) -> (f32, f32) {
        self.scalars
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &s| {
                (lo.min(s), hi.max(s))
            })
    }
    /// Replaces the scalar field (e.g. another PLOT3D function on the same grid).
    pub fn with_scalars(
        mut self,
        scalars: Vec<f32>,
        scalar_name: impl Into<String>,
    ) -> Result<Self> {
        if scalars.len() != self.positions.len() {
            return Err(Error::grid(
                &self.name,
                format!("{} scalars", self.positions.len()),
                format!("{}", scalars.len()),
            ));
        }
        self.scalars = scalars;
        self.scalar_name = scalar_name.into();
        Ok(self)
    }
    /// Moves every node by `offset` (used by precision tests far from the origin).
    pub fn translated(mut self, offset: DVec3) -> Self {
        for p in &mut self.positions {
            *p += offset;
        }
        self
    }

    /// Positions for the GPU: re-centred on the bounds' centre in f64, then
    /// rounded to f32. A grid at 1e6 with cells of 1e-3 would lose every digit
    /// of its cell size in f32 without the re-centring (the precision lost
    /// far from the origin). The camera is re-centred by the same `origin`.
    pub fn gl_positions(&self) -> (DVec3, Vec<[f32; 3]>) {
        let origin = self.bounds().center();
        let local = self
            .positions
            .iter()
            .map(|p| {
                let q = *p - origin;
                [q.x as f32, q.y as f32, q.z as f32]
            })
            .collect();
        (origin, local)
    }
}

/// ni·nj·nk with every check a corrupt header needs: each dim ≥ 2 (a grid
/// needs a cell along every axis), no overflow, at most `MAX_NODES`.
pub fn checked_node_count(name: &str, dims: [usize; 3]) -> Result<usize> {
    if dims.iter().any(|&d| d < 2) {
        return Err(Error::grid(
            name,
            "at least 2 nodes along every axis",
            format!("node dims {dims:?}"),
        ));
    }
    let nodes = dims[0]
        .checked_mul(dims[1])
        .and_then(|n| n.checked_mul(dims[2]))
        .ok_or_else(|| {
            Error::grid(
                name,
                "a node count that fits in memory",
                format!("{}×{}×{} overflows", dims[0], dims[1], dims[2]),
            )
        })?;
    if nodes > MAX_NODES {
        return Err(Error::grid(
            name,
            format!("at most {MAX_NODES} nodes"),
            format!("{nodes} nodes for dims {dims:?}"),
        ));
    }
    Ok(nodes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_cube() -> CurvilinearGrid {
        let mut p = Vec::new();
        for k in 0..2 {
            for j in 0..2 {
                for i in 0..2 {
                    p.push(DVec3::new(i as f64, j as f64, k as f64));
                }
            }
        }
        CurvilinearGrid::new(
            "cube",
            GridKind::Rectilinear,
            [2, 2, 2],
            p,
            vec![1.0; 8],
            "one",
            None,
        )
        .unwrap()
    }

    #[test]
    fn one_cell_counts() {
        let g = unit_cube();
        assert_eq!(g.cell_count(), 1);
        assert_eq!(g.node_index(1, 1, 1), 7);
        assert_eq!(g.bounds().center(), DVec3::splat(0.5));
    }

    #[test]
    fn rejects_degenerate_dims_and_overflow() {
        assert!(checked_node_count("x", [1, 5, 5]).is_err());
        assert!(checked_node_count("x", [0, 5, 5]).is_err());
        assert!(checked_node_count("x", [usize::MAX, 2, 2]).is_err());
        assert!(checked_node_count("x", [1 << 20, 1 << 20, 2]).is_err());
    }

    #[test]
    fn rejects_nan_positions() {
        let mut p = vec![DVec3::ZERO; 8];
        p[3].y = f64::NAN;
        let e = CurvilinearGrid::new(
            "n",
            GridKind::Curvilinear,
            [2, 2, 2],
            p,
            vec![0.0; 8],
            "s",
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("finite node coordinates") && e.contains("node 3"),
            "{e}"
        );
    }
}

//! iblank: PLOT3D's per-node blanking, read with OVERFLOW's overset
//! conventions (the Chimera codes that write it):
//!
//! | value        | node          | here                                      |
//! |--------------|---------------|-------------------------------------------|
//! | 1 (and 2–100, > 101) | field point | rendered                        |
//! | 0            | hole          | every cell with a hole node is void       |
//! | < 0          | fringe (−donor grid) | rendered, as LOX Post's −1 planes |
//! | 101          | orphan        | rendered, counted (no donor was found)    |
//!
//! A hole is cut where another block covers the volume, so its cells are
//! left out like the void cells between blocks (`grid::multiblock`): their
//! neighbours' faces toward them are block boundary faces, joined by
//! `preprocess::seams` to the face of the covering block where the two
//! coincide. Fringe points carry values interpolated from the donor; they
//! are data like any other (LOX Post marks its periodic planes j = 0, 74,
//! 75 with −1, reference/data/PROVENANCE.md). The overlap of fringe cells
//! with their donor's cells stays, and is reported
//! (`preprocess::overlap`), not silently drawn twice.

/// What one iblank value says about its node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeBlank {
    Field,
    Hole,
    Fringe,
    Orphan,
}

/// OVERFLOW's mark of an orphan point (a fringe point without a donor).
pub const ORPHAN: i32 = 101;

/// The class of an iblank value (module table).
pub fn classify(value: i32) -> NodeBlank {
    match value {
        0 => NodeBlank::Hole,
        v if v < 0 => NodeBlank::Fringe,
        ORPHAN => NodeBlank::Orphan,
        _ => NodeBlank::Field,
    }
}

/// Nodes of each class.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct IblankCounts {
    pub field: usize,
    pub holes: usize,
    pub fringes: usize,
    pub orphans: usize,
}

/// Counts the classes of `iblank`.
pub fn count(iblank: &[i32]) -> IblankCounts {
    let mut c = IblankCounts::default();
    for &v in iblank {
        match classify(v) {
            NodeBlank::Field => c.field += 1,
            NodeBlank::Hole => c.holes += 1,
            NodeBlank::Fringe => c.fringes += 1,
            NodeBlank::Orphan => c.orphans += 1,
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overflow_conventions() {
        assert_eq!(classify(1), NodeBlank::Field);
        assert_eq!(classify(2), NodeBlank::Field);
        assert_eq!(classify(0), NodeBlank::Hole);
        assert_eq!(classify(-1), NodeBlank::Fringe);
        assert_eq!(classify(-7), NodeBlank::Fringe);
        assert_eq!(classify(101), NodeBlank::Orphan);
        let c = count(&[1, 0, -1, 101, 1, -3]);
        assert_eq!(
            c,
            IblankCounts {
                field: 2,
                holes: 1,
                fringes: 2,
                orphans: 1
            }
        );
    }
}

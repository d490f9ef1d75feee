//! What is fuzzed: one kind per kind of file `render` reads, its valid seed
//! files, and the code a file of that kind goes through in `render` (the
//! reader, then what the renderer derives from it first). The kinds of the
//! grid formats are their entries' (`grid::formats::FORMATS`); the camera
//! and transfer-function JSON and the face matcher are the harness's own
//! ([`OWN`]). Every reader takes bytes, so the driver mutates in memory.

use super::mutate::Flavor;
use crate::error::Result;
pub use crate::grid::formats::{garbage, FuzzKind, GARBAGE};
use crate::grid::{formats, Bounds, CurvilinearGrid};
use crate::preprocess::PeelingMesh;
use crate::scene::camera::{Camera, CameraSpec};
use crate::scene::transfer::TransferFunction;
use glam::DVec3;
use std::path::Path;
use std::str::FromStr;

/// An input kind `curvipeel fuzz --input` names: a grid format's
/// ([`formats::fuzz_kinds`]) or one of [`OWN`].
#[derive(Clone, Copy, Debug)]
pub struct InputKind(pub &'static FuzzKind);

impl PartialEq for InputKind {
    fn eq(&self, other: &Self) -> bool {
        self.0.name == other.0.name
    }
}
impl Eq for InputKind {}
impl std::hash::Hash for InputKind {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.0.name.hash(state)
    }
}

/// The kinds that are not grid formats: the JSON files of the view, and
/// the face matcher on two blocks decoded from the bytes ([`super::seams`]).
pub static OWN: [FuzzKind; 3] = [
    FuzzKind {
        // Camera JSON (`--camera`).
        name: "camera",
        file_name: "fuzz.camera.json",
        binary: false,
        stream: 11,
        seeds: || {
            [
                include_str!("../../../reference/views/a_bluntfin.json"),
                include_str!("../../../reference/views/b_post.json"),
                include_str!("../../../reference/neghip_184.camera.json"),
                "{\"position\": [0, 0, 5], \"focal_point\": [0, 0, 0], \"view_up\": [0, 1, 0], \
                 \"parallel_projection\": true, \"parallel_scale\": 2.0}",
            ]
            .iter()
            .map(|s| s.as_bytes().to_vec())
            .collect()
        },
        read: read_camera,
    },
    FuzzKind {
        // Transfer-function JSON (`--tf`, ParaView preset).
        name: "tf",
        file_name: "fuzz.tf.json",
        binary: false,
        stream: 12,
        seeds: || {
            [
                include_str!("../../../reference/tf/bluntfin.json"),
                include_str!("../../../reference/tf/neghip.json"),
                "{\"RGBPoints\": [0, 0, 0, 1, 1, 1, 0, 0]}",
            ]
            .iter()
            .map(|s| s.as_bytes().to_vec())
            .collect()
        },
        read: read_tf,
    },
    FuzzKind {
        // The face matcher (`preprocess::seams`): two blocks sharing a face.
        name: "seams",
        file_name: "fuzz.seams",
        binary: true,
        stream: 13,
        seeds: super::seams::seeds,
        read: |_, bytes| super::seams::run(bytes).map(|()| None),
    },
];

impl InputKind {
    /// Every kind: the formats' in the table's order, then [`OWN`].
    pub fn all() -> Vec<InputKind> {
        formats::fuzz_kinds()
            .chain(OWN.iter())
            .map(InputKind)
            .collect()
    }
    /// The kind called `name`.
    pub fn named(name: &str) -> Option<InputKind> {
        InputKind::all().into_iter().find(|k| k.as_str() == name)
    }
    /// Every kind's name, for help and errors (`xyz, q, …`).
    pub fn names() -> String {
        let names: Vec<&str> = InputKind::all().iter().map(|k| k.as_str()).collect();
        names.join(", ")
    }
    pub fn as_str(self) -> &'static str {
        self.0.name
    }
    /// Its stream of mutations (`FuzzKind::stream`).
    pub fn index(self) -> u64 {
        self.0.stream
    }
    pub fn flavor(self) -> Flavor {
        match self.0.binary {
            true => Flavor::Binary,
            false => Flavor::Text,
        }
    }
    /// The file name errors carry (and that a finding is written as).
    pub fn file_name(self) -> &'static str {
        self.0.file_name
    }

    /// Valid files of this kind, the mutation seeds. Each is accepted by
    /// [`InputKind::run`] (tested).
    pub fn seeds(self) -> Vec<Vec<u8>> {
        (self.0.seeds)()
    }

    /// Reads `bytes` as a file of this kind and derives what `render` derives
    /// first. `Ok` means accepted with a usable result; a clean refusal is
    /// `Err`. A result that is accepted but not usable (non-finite, out of
    /// range) is an `Err` whose message starts with [`GARBAGE`], a finding.
    pub fn run(self, bytes: &[u8]) -> Result<()> {
        match (self.0.read)(Path::new(self.file_name()), bytes)? {
            Some(grid) => check_grid(&grid),
            None => Ok(()),
        }
    }
}

impl FromStr for InputKind {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        InputKind::named(&s.to_ascii_lowercase())
            .ok_or_else(|| format!("expected all or one of {}, found {s:?}", InputKind::names()))
    }
}

/// A camera as both renderers check it before a frame, and its matrices.
fn read_camera(path: &Path, bytes: &[u8]) -> Result<Option<CurvilinearGrid>> {
    let spec = CameraSpec::from_bytes(bytes, path)?;
    let bounds = Bounds {
        min: DVec3::new(-1.0, -1.0, -1.0),
        max: DVec3::new(1.0, 1.0, 1.0),
    };
    let camera = Camera::new(spec, 32, 32, &bounds, DVec3::ZERO);
    camera.check("camera")?;
    let m = camera.view_projection();
    if !m.to_cols_array().iter().all(|v| v.is_finite()) {
        return Err(garbage(format!(
            "a non-finite view-projection matrix {m:?}"
        )));
    }
    Ok(None)
}

/// A transfer function's colour and opacity, within 0..1 everywhere.
fn read_tf(path: &Path, bytes: &[u8]) -> Result<Option<CurvilinearGrid>> {
    let tf = TransferFunction::from_bytes(bytes, path)?;
    for v in [-1e30, -1.0, 0.0, 0.5, 1.0, 2.5, 1e30] {
        let (c, a) = (tf.color(v), tf.opacity(v));
        if !c.iter().chain([&a]).all(|x| (0.0..=1.0).contains(x)) {
            return Err(garbage(format!("colour {c:?} opacity {a} at {v}")));
        }
    }
    Ok(None)
}

/// What the renderer derives from a grid before the GL sees it: bounds,
/// scalar range and the §3.1 mesh (triangles, IDs, LUT, outer cells). All
/// must be finite and the triangle IDs fit in 32 bits.
fn check_grid(grid: &CurvilinearGrid) -> Result<()> {
    let b = grid.bounds();
    let (lo, hi) = grid.scalar_range();
    if !(b.min.is_finite() && b.max.is_finite() && lo.is_finite() && hi.is_finite()) {
        return Err(garbage(format!("bounds {b:?}, scalar range {lo}..{hi}")));
    }
    let mesh = PeelingMesh::new(grid);
    if mesh.triangle_count() != 12 * grid.cell_count() {
        return Err(garbage(format!(
            "{} triangles for {} cells",
            mesh.triangle_count(),
            grid.cell_count()
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_seed_is_accepted() {
        for kind in InputKind::all() {
            let seeds = kind.seeds();
            assert!(!seeds.is_empty(), "{kind:?}");
            for (i, s) in seeds.iter().enumerate() {
                if let Err(e) = kind.run(s) {
                    panic!("{} seed {i} refused: {e}", kind.as_str());
                }
            }
        }
    }

    /// Names and streams are distinct (a seed's inputs never shift when a
    /// kind is added), and every kind parses by its name.
    #[test]
    fn kinds_parse_by_name_and_streams_are_distinct() {
        let all = InputKind::all();
        for kind in &all {
            assert_eq!(kind.as_str().parse::<InputKind>(), Ok(*kind));
            let same = all.iter().filter(|k| k.index() == kind.index()).count();
            assert_eq!(
                same,
                1,
                "stream {} of {} shared",
                kind.index(),
                kind.as_str()
            );
        }
        assert!("json".parse::<InputKind>().is_err());
        // The streams of the kinds fuzzed before they were made from the
        // format table: a seed's inputs stay those documented (hardening.md).
        for (name, stream) in [("xyz", 0), ("vts", 4), ("p3d", 10), ("seams", 13)] {
            assert_eq!(InputKind::named(name).map(InputKind::index), Some(stream));
        }
    }
}

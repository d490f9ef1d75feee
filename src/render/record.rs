//! What repeats a `render` run, written into its `--stats` JSON beside the
//! frame's statistics (whose keys stay as they are), under keys a script
//! can find:
//!
//! - `curvipeel`: the crate's `version` and the git `commit` it was built
//!   from ("unknown" for a build without git, scripts/build.rs);
//! - `inputs`: every file the run read, each with its `role`, `path`,
//!   `bytes` and `sha256` (a named dataset's files as the data lookup found
//!   them, a `.p3d`'s and a `.pvts`'s own files, the camera and transfer
//!   function files);
//! - `camera`: the frame's camera in VTK's terms, after `--azimuth`,
//!   `--elevation` and `--zoom`; `transfer_function`: the one integrated;
//!   `size`: `[width, height]`;
//! - `options`: every flag of the command with its value (defaults
//!   included, paths made absolute) and `options_given`: those on the
//!   command line; `environment`: the variables the run reads;
//! - `gl`: vendor, renderer, version and what the driver offered and the
//!   renderer used (`gl::GlInfo`; null for the CPU reference);
//! - `image`: the `sha256` of the image's f32 RGBA bits (little endian,
//!   row 0 first, as tests/pinned_renders.rs hashes them), and the PNG's.
//!
//! `render --repeat STATS.json` reads them back: [`check_inputs`] before it
//! renders, [`compare`] after.

use crate::error::{Error, Result};
use crate::frame::{FrameStats, Image};
use crate::gl::GlInfo;
use crate::grid::datasets::{DataLookup, Dataset};
use crate::grid::{deltawing, synthetic};
use crate::scene::input::{GridInput, InputValue, ViewInput, DEFAULT_DATASET};
use crate::scene::{CameraSpec, TransferFunction};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The git commit this build came from (scripts/build.rs), or "unknown".
pub const COMMIT: &str = env!("CURVIPEEL_COMMIT");
/// The crate's version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
/// `curvipeel --version`'s text: the version and the commit.
pub const VERSION_AND_COMMIT: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (commit ",
    env!("CURVIPEEL_COMMIT"),
    ")"
);

/// The environment variables a run reads (the data lookup, Mesa's driver
/// and threads, the GL floor), recorded where set.
pub const ENVIRONMENT: [&str; 7] = [
    "CURVIPEEL_DATA_DIR",
    "CURVIPEEL_DATA_URL",
    "CURVIPEEL_GL_FLOOR",
    "GALLIUM_DRIVER",
    "LIBGL_ALWAYS_SOFTWARE",
    "LP_NUM_THREADS",
    "RAYON_NUM_THREADS",
];

/// The counts a repeat compares: every count of the peeling loop and its
/// repairs, and the rays. Not `band_passes`: how the exit passes were
/// split between GL contexts, which the memory free for a second context
/// can change, and which never changes the image.
pub const COUNTS: [&str; 21] = [
    "iterations",
    "rendered_cells",
    "distinct_cells",
    "loop_end",
    "stuck_rays",
    "stuck_resolutions",
    "edge_tie_rays",
    "edge_tie_passes",
    "deadlocked_rays",
    "cpu_steps",
    "watchdog_steps",
    "reentries",
    "entry_peels",
    "cycled_rays",
    "off_grid_rays",
    "drawn_triangles",
    "culled_triangles",
    "pass_pixels",
    "rays",
    "rays_with_reentry",
    "unfinished_rays",
];

/// One file a run read.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputFile {
    /// What it is to the run: `--xyz`, `--camera`, `bluntfin`, `.p3d xyz`, …
    pub role: String,
    pub path: PathBuf,
    pub bytes: u64,
    pub sha256: String,
}

impl InputFile {
    /// Hashes the file at `path` (streamed, not held in memory).
    pub fn hash(role: impl Into<String>, path: &Path) -> Result<InputFile> {
        let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let mut hasher = Sha256::new();
        let bytes = std::io::copy(&mut file, &mut hasher).map_err(|e| Error::io(path, e))?;
        Ok(InputFile {
            role: role.into(),
            path: std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()),
            bytes,
            sha256: hex(&hasher.finalize()),
        })
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The sha256 of an image's f32 RGBA bits (little endian, pixel order).
pub fn image_sha256(image: &Image) -> String {
    let mut h = Sha256::new();
    for px in &image.rgba {
        for c in px {
            h.update(c.to_bits().to_le_bytes());
        }
    }
    hex(&h.finalize())
}

/// The sha256 of a file's bytes, as lowercase hex.
pub fn file_sha256(path: &Path) -> Result<String> {
    Ok(InputFile::hash("", path)?.sha256)
}

/// Every file a run of `input` seen through `view` reads, hashed: a
/// dataset's files, or the input file (its role its flag, `--vts`), the
/// files it names (`grid::formats::Format::companions`) and the files of
/// its options (`--q`), then the camera and transfer-function files.
pub fn input_files(input: &GridInput, view: &ViewInput) -> Result<Vec<InputFile>> {
    let mut files: Vec<(String, PathBuf)> = Vec::new();
    let named = input
        .dataset
        .clone()
        .or_else(|| (!input.names_a_file()).then(|| DEFAULT_DATASET.to_string()));
    if let Some(name) = named.filter(|n| n != deltawing::KEY && n != synthetic::SHELL_KEY) {
        if let Ok(dataset) = name.parse::<Dataset>() {
            let lookup = DataLookup::from_flag(input.data_dir.as_deref());
            for path in dataset.paths(&lookup)? {
                files.push((dataset.key().to_string(), path));
            }
        }
    }
    if let Some((format, path)) = &input.file {
        files.push((format!("--{}", format.file.name), path.clone()));
        files.extend((format.companions)(path));
    }
    for (name, value) in &input.options {
        if let InputValue::File(path) = value {
            files.push((format!("--{name}"), path.clone()));
        }
    }
    for (flag, path) in [("--camera", &view.camera), ("--tf", &view.tf)] {
        files.extend(path.clone().map(|p| (flag.to_string(), p)));
    }
    files
        .iter()
        .map(|(role, path)| InputFile::hash(role.as_str(), path))
        .collect()
}

/// The crate that rendered.
#[derive(Clone, Debug, Serialize)]
pub struct BuildInfo {
    pub version: &'static str,
    pub commit: &'static str,
}

/// The transfer function as integrated.
#[derive(Clone, Debug, Serialize)]
pub struct TransferRecord {
    /// (scalar, r, g, b)
    pub rgb_points: Vec<[f64; 4]>,
    /// (scalar, opacity per unit length)
    pub opacity_points: Vec<[f64; 2]>,
    pub unit_length: f64,
}

impl From<&TransferFunction> for TransferRecord {
    fn from(tf: &TransferFunction) -> Self {
        TransferRecord {
            rgb_points: tf
                .rgb_points
                .iter()
                .map(|&(x, [r, g, b])| [x, r, g, b])
                .collect(),
            opacity_points: tf.opacity_points.iter().map(|&(x, a)| [x, a]).collect(),
            unit_length: tf.unit_length,
        }
    }
}

/// The image written.
#[derive(Clone, Debug, Serialize)]
pub struct ImageRecord {
    pub width: usize,
    pub height: usize,
    /// sha256 of the f32 RGBA bits ([`image_sha256`]).
    pub sha256: String,
    /// The PNG written, and its bytes' sha256 (8 bits per channel).
    pub png: Option<PathBuf>,
    pub png_sha256: Option<String>,
}

/// Everything of a run that repeats it (the module's keys).
#[derive(Clone, Debug, Serialize)]
pub struct RunRecord {
    pub curvipeel: BuildInfo,
    pub inputs: Vec<InputFile>,
    pub camera: CameraSpec,
    pub transfer_function: TransferRecord,
    pub size: [usize; 2],
    pub options: BTreeMap<String, Value>,
    pub options_given: Vec<String>,
    pub environment: BTreeMap<String, String>,
    pub gl: Option<GlInfo>,
    pub image: ImageRecord,
}

impl RunRecord {
    /// The record of a frame: `options` and `options_given` as the front
    /// end parsed them, `png` the file written (if any).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        inputs: Vec<InputFile>,
        camera: CameraSpec,
        transfer: &TransferFunction,
        image: &Image,
        png: Option<&Path>,
        options: BTreeMap<String, Value>,
        options_given: Vec<String>,
        gl: Option<GlInfo>,
    ) -> Result<RunRecord> {
        let png_sha256 = png.map(file_sha256).transpose()?;
        Ok(RunRecord {
            curvipeel: BuildInfo {
                version: VERSION,
                commit: COMMIT,
            },
            inputs,
            camera,
            transfer_function: transfer.into(),
            size: [image.width, image.height],
            options,
            options_given,
            environment: ENVIRONMENT
                .iter()
                .filter_map(|&k| std::env::var(k).ok().map(|v| (k.to_string(), v)))
                .collect(),
            gl,
            image: ImageRecord {
                width: image.width,
                height: image.height,
                sha256: image_sha256(image),
                png: png.map(|p| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())),
                png_sha256,
            },
        })
    }

    /// The `--stats` JSON: the frame's statistics with this record's keys
    /// beside them.
    pub fn stats_json(&self, stats: &FrameStats) -> Value {
        let mut v = serde_json::to_value(stats).expect("FrameStats serialises");
        let record = serde_json::to_value(self).expect("RunRecord serialises");
        if let (Value::Object(out), Value::Object(keys)) = (&mut v, record) {
            out.extend(keys);
        }
        v
    }
}

/// A stats file's value at `key`, or an error naming the file and the key.
pub fn required<'a>(stats: &'a Value, key: &str, path: &Path) -> Result<&'a Value> {
    stats.get(key).filter(|v| !v.is_null()).ok_or_else(|| {
        Error::format(
            path,
            format!("a `render --stats` JSON with the key `{key}` (curvipeel {VERSION} writes it)"),
            format!("no `{key}`"),
        )
    })
}

/// Fails unless every input the stats file at `path` records is the one
/// the repeat reads now (the same role, file and sha256), naming the file
/// that changed, went missing or is new.
pub fn check_inputs(recorded: &Value, now: &[InputFile], path: &Path) -> Result<()> {
    let recorded: Vec<InputFile> =
        serde_json::from_value(required(recorded, "inputs", path)?.clone()).map_err(|e| {
            Error::format(
                path,
                "`inputs`: a list of {role, path, bytes, sha256}",
                e.to_string(),
            )
        })?;
    for r in &recorded {
        match now.iter().find(|n| n.role == r.role && n.path == r.path) {
            Some(n) if n.sha256 == r.sha256 => {}
            Some(n) => {
                return Err(Error::format(
                    &n.path,
                    format!(
                        "the input ({}) recorded in {}: sha256 {} ({} bytes)",
                        r.role,
                        path.display(),
                        r.sha256,
                        r.bytes
                    ),
                    format!("sha256 {} ({} bytes): the file changed", n.sha256, n.bytes),
                ))
            }
            None => {
                return Err(Error::format(
                    path,
                    format!("its input {} ({}) read again", r.path.display(), r.role),
                    "the repeated run does not read it",
                ))
            }
        }
    }
    if let Some(n) = now.iter().find(|n| !recorded.contains(n)) {
        return Err(Error::format(
            path,
            "the inputs it records",
            format!("the repeat also reads {} ({})", n.path.display(), n.role),
        ));
    }
    Ok(())
}

/// A repeated frame against its record.
#[derive(Clone, Debug)]
pub struct Comparison {
    pub recorded_sha256: String,
    pub sha256: String,
    /// (count, recorded, now) for every count of [`COUNTS`] that differs.
    pub differing: Vec<(&'static str, Value, Value)>,
}

impl Comparison {
    pub fn same(&self) -> bool {
        self.recorded_sha256 == self.sha256 && self.differing.is_empty()
    }
}

/// Compares the `--stats` JSON of a repeat (`now`) with the recorded one
/// (read from `path`): the image bits and every count of [`COUNTS`].
pub fn compare(recorded: &Value, now: &Value, path: &Path) -> Result<Comparison> {
    let sha = |v: &Value, p: &Path| -> Result<String> {
        required(v, "image", p)?
            .get("sha256")
            .and_then(Value::as_str)
            .map(str::to_string)
            .ok_or_else(|| Error::format(p, "`image.sha256`, a string", "none"))
    };
    Ok(Comparison {
        recorded_sha256: sha(recorded, path)?,
        sha256: sha(now, Path::new("(the repeated run)"))?,
        differing: COUNTS
            .iter()
            .filter_map(|&k| {
                let (r, n) = (recorded.get(k), now.get(k));
                (r != n).then(|| {
                    (
                        k,
                        r.cloned().unwrap_or(Value::Null),
                        n.cloned().unwrap_or(Value::Null),
                    )
                })
            })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_commit_is_a_hash_or_unknown() {
        assert!(
            COMMIT == "unknown"
                || (COMMIT.len() == 40 && COMMIT.bytes().all(|b| b.is_ascii_hexdigit())),
            "{COMMIT}"
        );
    }

    /// The record's keys only add to `--stats`: none of them is a key of
    /// the frame's statistics (which other tools and tests read).
    #[test]
    fn the_record_adds_keys_and_replaces_none() {
        let stats = serde_json::to_value(FrameStats::default()).unwrap();
        let record = RunRecord::new(
            Vec::new(),
            CameraSpec::framing(&crate::grid::Bounds {
                min: glam::DVec3::ZERO,
                max: glam::DVec3::ONE,
            }),
            &TransferFunction::default_for_range(0.0, 1.0, 1.0, 1.0),
            &Image::new(1, 1),
            None,
            BTreeMap::new(),
            Vec::new(),
            None,
        )
        .unwrap();
        let keys = serde_json::to_value(&record).unwrap();
        for key in keys.as_object().unwrap().keys() {
            assert!(stats.get(key).is_none(), "{key} is a FrameStats key");
        }
        let merged = record.stats_json(&FrameStats::default());
        assert_eq!(
            merged.as_object().unwrap().len(),
            stats.as_object().unwrap().len() + keys.as_object().unwrap().len()
        );
    }

    /// Image hashes see every bit: a one-ulp change of one channel moves it.
    #[test]
    fn the_image_hash_sees_one_ulp() {
        let mut a = Image::new(2, 1);
        a.rgba[1] = [0.5, 0.25, 0.0, 1.0];
        let mut b = a.clone();
        b.rgba[1][2] = f32::from_bits(1);
        assert_ne!(image_sha256(&a), image_sha256(&b));
        assert_eq!(image_sha256(&a), image_sha256(&a.clone()));
    }

    /// Every count differing is named; the same JSON compares equal.
    #[test]
    fn comparison_names_the_counts_that_differ() {
        let a = serde_json::json!({"image": {"sha256": "x"}, "iterations": 75, "rays": 10});
        let mut b = a.clone();
        let p = Path::new("s.json");
        assert!(compare(&a, &b, p).unwrap().same());
        b["iterations"] = 76.into();
        let c = compare(&a, &b, p).unwrap();
        assert!(!c.same());
        assert_eq!(c.differing.len(), 1);
        assert_eq!(c.differing[0].0, "iterations");
        let e = compare(&serde_json::json!({}), &b, p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.json") && e.contains("image"), "{e}");
    }

    /// A changed input is named with both hashes; a missing record names
    /// the stats file.
    #[test]
    fn a_changed_input_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("cam.json");
        std::fs::write(&f, "{}").unwrap();
        let before = InputFile::hash("--camera", &f).unwrap();
        let stats = serde_json::json!({ "inputs": [before] });
        let p = Path::new("stats.json");
        check_inputs(&stats, std::slice::from_ref(&before), p).unwrap();
        std::fs::write(&f, "{ }").unwrap();
        let after = InputFile::hash("--camera", &f).unwrap();
        let e = check_inputs(&stats, &[after], p).unwrap_err().to_string();
        assert!(e.contains("cam.json") && e.contains(&before.sha256), "{e}");
        assert!(e.contains("the file changed"), "{e}");
        let e = check_inputs(&serde_json::json!({}), &[], p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("stats.json") && e.contains("inputs"), "{e}");
    }
}

//! The search space from its text form, as `fit-view`'s flags give it: the
//! angle ranges (`LO:HI:STEP`, [`Steps::parse`]), the zoom factors and the
//! projections; each error names the flag, what was expected and what was
//! found.

use super::{SearchSpace, Steps};
use crate::error::{Error, Result};

impl SearchSpace {
    /// `--azimuth`, `--elevation` (`LO:HI:STEP`), `--zoom` (factors > 0,
    /// comma-separated) and `--projection` (`persp`, `ortho`).
    pub fn parse(
        azimuth: &str,
        elevation: &str,
        zooms: &str,
        projections: &str,
    ) -> Result<SearchSpace> {
        Ok(SearchSpace {
            azimuth: Steps::parse(azimuth, "--azimuth")?,
            elevation: Steps::parse(elevation, "--elevation")?,
            zooms: parse_list::<f64>(zooms, "--zoom", "zoom factors > 0, comma-separated")
                .and_then(|z| {
                    if z.iter().all(|&z| z > 0.0 && z.is_finite()) {
                        Ok(z)
                    } else {
                        Err(Error::argument("--zoom", "zoom factors > 0", zooms))
                    }
                })?,
            projections: parse_projections(projections)?,
        })
    }
}

/// A comma-separated list of `T` for `flag` (at least one).
pub fn parse_list<T: std::str::FromStr>(text: &str, flag: &str, expected: &str) -> Result<Vec<T>> {
    text.split(',')
        .map(|p| p.trim().parse::<T>().ok())
        .collect::<Option<Vec<T>>>()
        .filter(|v| !v.is_empty())
        .ok_or_else(|| Error::argument(flag, expected, text))
}

/// `persp`, `ortho` or both: `false` perspective, `true` parallel.
fn parse_projections(text: &str) -> Result<Vec<bool>> {
    text.split(',')
        .map(|p| match p.trim() {
            "persp" => Ok(false),
            "ortho" => Ok(true),
            _ => Err(Error::argument(
                "--projection",
                "persp, ortho or persp,ortho",
                text,
            )),
        })
        .collect()
}

/// The CSV path of one search: `path` itself for one seam mode of `modes`,
/// else its stem + `_seams_on` / `_seams_off`.
pub fn csv_path(
    path: &std::path::Path,
    mode: crate::preprocess::seams::SeamMode,
    modes: usize,
) -> std::path::PathBuf {
    if modes == 1 {
        return path.to_path_buf();
    }
    let stem = path.file_stem().unwrap_or_default().to_string_lossy();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    path.with_file_name(format!("{stem}_seams_{mode}{ext}"))
}

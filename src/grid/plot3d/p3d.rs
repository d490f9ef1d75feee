//! VTK's `.p3d` file (`vtkPlot3DMetaReader`): a JSON file that names a
//! PLOT3D set and how it is written. Keys, as VTK reads them:
//! `auto-detect-format` (bool), `format` (`binary`; `ascii` is refused
//! here), `byte-order` (`big`|`little`), `precision` (32|64), `multi-grid`
//! (bool), `language` (`C`: no record markers, `fortran`: markers),
//! `blanking` (bool), `2D` (bool; refused), `R`, `gamma`, `filenames` (a
//! list of `{time, xyz, q, function}`, or one such object; the first time
//! step is read), `function-names`. With `auto-detect-format` true the
//! layout keys are ignored and detected from the files; otherwise each
//! given key pins that property (VTK's defaults: big-endian, 32-bit, single
//! grid, C, no blanking). File names are relative to the `.p3d` file.

use super::{Endian, Plot3dOverrides, Precision};
use crate::error::{Error, Result};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// What a `.p3d` file names.
#[derive(Clone, Debug, PartialEq)]
pub struct P3dSet {
    pub xyz: PathBuf,
    pub q: Option<PathBuf>,
    pub function: Option<PathBuf>,
    pub overrides: Plot3dOverrides,
    pub function_names: Vec<String>,
    pub time: Option<f64>,
}

pub fn read_p3d(path: &Path) -> Result<P3dSet> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    p3d_from_bytes(path, &bytes)
}

pub fn p3d_from_bytes(path: &Path, bytes: &[u8]) -> Result<P3dSet> {
    let bad = |expected: &str, found: String| {
        Error::format(path, format!("a VTK .p3d file: {expected}"), found)
    };
    let v: Value = serde_json::from_slice(bytes).map_err(|e| bad("JSON", e.to_string()))?;
    let obj = v
        .as_object()
        .ok_or_else(|| bad("a JSON object", format!("{v}")))?;
    let flag = |key: &str| -> Result<Option<bool>> {
        match obj.get(key) {
            None => Ok(None),
            Some(Value::Bool(b)) => Ok(Some(*b)),
            Some(other) => Err(bad(&format!("{key:?} true or false"), other.to_string())),
        }
    };
    let text = |key: &str| -> Result<Option<String>> {
        match obj.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.to_ascii_lowercase())),
            Some(other) => Err(bad(&format!("{key:?} as a string"), other.to_string())),
        }
    };
    if let Some(f) = text("format")? {
        if f != "binary" {
            return Err(bad(
                "\"format\": \"binary\" (ASCII PLOT3D is not read)",
                format!("{f:?}"),
            ));
        }
    }
    if flag("2D")? == Some(true) {
        return Err(bad("a 3-D set (\"2D\": false)", "\"2D\": true".into()));
    }
    let auto = flag("auto-detect-format")?.unwrap_or(false);
    let overrides = if auto {
        Plot3dOverrides::default()
    } else {
        let endian = match text("byte-order")?.as_deref() {
            None | Some("big") => Endian::Big,
            Some("little") => Endian::Little,
            Some(o) => return Err(bad("\"byte-order\" big or little", format!("{o:?}"))),
        };
        let precision = match obj.get("precision") {
            None => Precision::F32,
            Some(p) if p.as_u64() == Some(32) => Precision::F32,
            Some(p) if p.as_u64() == Some(64) => Precision::F64,
            Some(p) => return Err(bad("\"precision\" 32 or 64", p.to_string())),
        };
        let markers = match text("language")?.as_deref() {
            None | Some("c") => false,
            Some("fortran") => true,
            Some(o) => return Err(bad("\"language\" C or fortran", format!("{o:?}"))),
        };
        Plot3dOverrides {
            endian: Some(endian),
            precision: Some(precision),
            record_markers: Some(markers),
            multi_block: Some(flag("multi-grid")?.unwrap_or(false)),
            iblank: Some(flag("blanking")?.unwrap_or(false)),
        }
    };
    let first = match obj.get("filenames") {
        Some(Value::Array(a)) => a
            .first()
            .ok_or_else(|| bad("at least one entry in \"filenames\"", "[]".into()))?,
        Some(o @ Value::Object(_)) => o,
        other => {
            return Err(bad(
                "\"filenames\": a list of {\"xyz\": …}",
                format!("{other:?}"),
            ))
        }
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = |key: &str| -> Result<Option<PathBuf>> {
        match first.get(key) {
            None => Ok(None),
            Some(Value::String(s)) if !s.is_empty() => Ok(Some(dir.join(s))),
            Some(other) => Err(bad(&format!("{key:?} as a file name"), other.to_string())),
        }
    };
    let xyz =
        name("xyz")?.ok_or_else(|| bad("an \"xyz\" file name in \"filenames\"", "none".into()))?;
    let function_names = match obj.get("function-names") {
        None => Vec::new(),
        Some(Value::Array(a)) => a
            .iter()
            .map(|n| n.as_str().unwrap_or("").to_string())
            .collect(),
        Some(other) => return Err(bad("\"function-names\" as a list", other.to_string())),
    };
    Ok(P3dSet {
        xyz,
        q: name("q")?,
        function: name("function")?,
        overrides,
        function_names,
        time: first.get("time").and_then(Value::as_f64),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The example of VTK's vtkPlot3DMetaReader documentation, in short.
    #[test]
    fn vtk_example_reads() {
        let text = br#"{
            "auto-detect-format": false, "format": "binary", "byte-order": "little",
            "precision": 64, "multi-grid": true, "language": "fortran", "blanking": true,
            "2D": false, "R": 8.314, "gamma": 1.4,
            "filenames": [{"time": 3.5, "xyz": "combxyz.bin", "q": "combq.bin", "function": "combf.bin"},
                          {"time": 4.5, "xyz": "combxyz.bin", "q": "combq2.bin"}],
            "function-names": ["density", "velocity_x"]}"#;
        let s = p3d_from_bytes(Path::new("d/set.p3d"), text).unwrap();
        assert_eq!(s.xyz, Path::new("d/combxyz.bin"));
        assert_eq!(s.q.as_deref(), Some(Path::new("d/combq.bin")));
        assert_eq!(s.function.as_deref(), Some(Path::new("d/combf.bin")));
        assert_eq!(s.time, Some(3.5));
        assert_eq!(
            s.overrides,
            Plot3dOverrides {
                endian: Some(Endian::Little),
                precision: Some(Precision::F64),
                record_markers: Some(true),
                multi_block: Some(true),
                iblank: Some(true),
            }
        );
        assert_eq!(s.function_names, ["density", "velocity_x"]);
        let auto = p3d_from_bytes(
            Path::new("a.p3d"),
            br#"{"auto-detect-format": true, "filenames": [{"xyz": "x"}]}"#,
        )
        .unwrap();
        assert_eq!(auto.overrides, Plot3dOverrides::default());
        for bad in [
            &b"{"[..],
            br#"{"format": "ascii", "filenames": [{"xyz": "x"}]}"#,
            br#"{"filenames": []}"#,
            br#"{"precision": 16, "filenames": [{"xyz": "x"}]}"#,
        ] {
            let e = p3d_from_bytes(Path::new("bad.p3d"), bad)
                .unwrap_err()
                .to_string();
            assert!(e.contains("bad.p3d") && e.contains("expected"), "{e}");
        }
    }
}

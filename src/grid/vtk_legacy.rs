//! VTK's legacy format (`.vtk`) for structured grids: `DATASET
//! STRUCTURED_GRID`, ASCII or BINARY (big-endian), file versions up to 5.1
//! (VTK 9's default; 4.2 is what `SetFileVersion(42)` writes). The header
//! lines, `DIMENSIONS`, `POINTS n type`, then `POINT_DATA n` with
//! `SCALARS`/`LOOKUP_TABLE`, `FIELD` arrays, `VECTORS`, `NORMALS`,
//! `TENSORS` or `TEXTURE_COORDINATES`; `CELL_DATA` and the `METADATA`
//! blocks of 5.1 (ended by an empty line) are read past. One point-data
//! array of one component is the scalar, chosen by name as for `.vts`;
//! without point data the scalar is geometric.
//!
//! No count is trusted before it is checked against the bytes left in the
//! file; every error names the file, what was expected and what was found.

use super::vts::{grid_from_pieces, PieceData};
use super::{checked_node_count, CurvilinearGrid};
use crate::error::{Error, Result};
use glam::DVec3;
use std::path::Path;

const WHAT: &str = "a VTK legacy structured grid (.vtk, DATASET STRUCTURED_GRID)";

/// Reads `path` and its point-data array `array` (None: its only
/// one-component point array; none at all: the geometric scalar).
pub fn read_vtk(path: &Path, array: Option<&str>) -> Result<CurvilinearGrid> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    vtk_from_bytes(path, &bytes, array)
}

/// [`read_vtk`] for bytes in memory (what `harness::fuzz` mutates).
pub fn vtk_from_bytes(path: &Path, bytes: &[u8], array: Option<&str>) -> Result<CurvilinearGrid> {
    let piece = Reader {
        path,
        bytes,
        at: 0,
        binary: false,
    }
    .read(array)?;
    grid_from_pieces(&path.display().to_string(), path, vec![piece])
}

struct Reader<'a> {
    path: &'a Path,
    bytes: &'a [u8],
    at: usize,
    binary: bool,
}

/// A point-data array: name, components, values.
struct Array {
    name: String,
    components: usize,
    values: Vec<f64>,
}

impl Reader<'_> {
    fn error(&self, expected: impl Into<String>, found: impl Into<String>) -> Error {
        Error::format(
            self.path,
            format!("{WHAT}: {}", expected.into()),
            found.into(),
        )
    }

    /// The rest of the current line (without its '\n').
    fn line(&mut self) -> String {
        let rest = &self.bytes[self.at..];
        let end = rest.iter().position(|&c| c == b'\n').unwrap_or(rest.len());
        self.at += (end + 1).min(rest.len());
        String::from_utf8_lossy(&rest[..end])
            .trim_end_matches('\r')
            .to_string()
    }

    /// The next whitespace-separated word; None at the end of the file.
    fn word(&mut self) -> Option<String> {
        while self.at < self.bytes.len() && self.bytes[self.at].is_ascii_whitespace() {
            self.at += 1;
        }
        let start = self.at;
        while self.at < self.bytes.len() && !self.bytes[self.at].is_ascii_whitespace() {
            self.at += 1;
        }
        (self.at > start).then(|| String::from_utf8_lossy(&self.bytes[start..self.at]).into_owned())
    }

    fn need_word(&mut self, what: &str) -> Result<String> {
        self.word()
            .ok_or_else(|| self.error(what.to_string(), "the end of the file"))
    }

    fn number(&mut self, what: &str) -> Result<usize> {
        let w = self.need_word(what)?;
        w.parse()
            .map_err(|_| self.error(what.to_string(), format!("{w:?}")))
    }

    fn read(mut self, array: Option<&str>) -> Result<PieceData> {
        let magic = self.line();
        if !magic.starts_with("# vtk DataFile Version") {
            return Err(self.error(
                "a first line \"# vtk DataFile Version x.y\"",
                format!("{magic:?}"),
            ));
        }
        let _title = self.line();
        self.binary = match self.line().trim().to_ascii_uppercase().as_str() {
            "ASCII" => false,
            "BINARY" => true,
            other => return Err(self.error("ASCII or BINARY on line 3", format!("{other:?}"))),
        };
        let (kw, kind) = (
            self.need_word("DATASET")?,
            self.need_word("a data set type")?,
        );
        if kw != "DATASET" || kind != "STRUCTURED_GRID" {
            return Err(self.error("DATASET STRUCTURED_GRID", format!("{kw} {kind}")));
        }
        let mut dims = None;
        let mut positions = None;
        let mut point_arrays: Vec<Array> = Vec::new();
        let mut section_points = false;
        let mut n_points = 0;
        // The tuples of the current POINT_DATA or CELL_DATA section.
        let mut tuples_here = 0;
        while let Some(kw) = self.word() {
            match kw.as_str() {
                "DIMENSIONS" => {
                    let d = [
                        self.number("DIMENSIONS nx")?,
                        self.number("ny")?,
                        self.number("nz")?,
                    ];
                    n_points = checked_node_count(&self.path.display().to_string(), d)
                        .map_err(|e| self.error("DIMENSIONS of a grid", e.to_string()))?;
                    dims = Some(d);
                }
                "POINTS" => {
                    let n = self.number("POINTS n")?;
                    let ty = self.need_word("the POINTS type")?;
                    if dims.is_none() || n != n_points {
                        return Err(self.error(
                            format!("POINTS {n_points} after DIMENSIONS (one per node)"),
                            format!(
                                "POINTS {n}{}",
                                if dims.is_none() {
                                    " before DIMENSIONS"
                                } else {
                                    ""
                                }
                            ),
                        ));
                    }
                    let c = self.values(3 * n, &ty, "POINTS")?;
                    if let Some(bad) = c.iter().position(|v| !v.is_finite()) {
                        return Err(self.error(
                            "finite point coordinates",
                            format!("{} at node {}", c[bad], bad / 3),
                        ));
                    }
                    positions = Some(
                        c.chunks_exact(3)
                            .map(|p| DVec3::new(p[0], p[1], p[2]))
                            .collect::<Vec<_>>(),
                    );
                }
                "METADATA" => self.skip_metadata(),
                "POINT_DATA" | "CELL_DATA" => {
                    let n = self.number(&format!("{kw} n"))?;
                    section_points = kw == "POINT_DATA";
                    tuples_here = n;
                    if section_points && n != n_points {
                        return Err(
                            self.error(format!("POINT_DATA {n_points}"), format!("POINT_DATA {n}"))
                        );
                    }
                }
                "FIELD" => {
                    let _name = self.need_word("the FIELD name")?;
                    let count = self.number("the FIELD array count")?;
                    for _ in 0..count {
                        let name = self.need_word("a FIELD array name")?;
                        if name == "NULL_ARRAY" {
                            continue;
                        }
                        let comps = self.number("the array's components")?;
                        let tuples = self.number("the array's tuples")?;
                        let ty = self.need_word("the array's type")?;
                        let n = comps
                            .checked_mul(tuples)
                            .ok_or_else(|| self.error("a FIELD array size", "an overflow"))?;
                        let values = self.values(n, &ty, &name)?;
                        self.maybe_metadata();
                        if section_points && tuples == n_points {
                            point_arrays.push(Array {
                                name,
                                components: comps,
                                values,
                            });
                        }
                    }
                }
                "SCALARS" => {
                    let line = self.line();
                    let w: Vec<&str> = line.split_whitespace().collect();
                    let (name, ty) = match w[..] {
                        [n, t, ..] => (n.to_string(), t.to_string()),
                        _ => {
                            return Err(
                                self.error("SCALARS name type [components]", format!("{line:?}"))
                            )
                        }
                    };
                    let comps: usize = w
                        .get(2)
                        .and_then(|c| c.parse().ok())
                        .filter(|&c| (1..=4).contains(&c))
                        .unwrap_or(1);
                    let lt = self.need_word("LOOKUP_TABLE after SCALARS")?;
                    if lt != "LOOKUP_TABLE" {
                        return Err(self.error("LOOKUP_TABLE after SCALARS", lt));
                    }
                    let _table = self.line();
                    let array = self.array(name, comps, tuples_here, &ty)?;
                    if section_points {
                        point_arrays.push(array);
                    }
                }
                "VECTORS" | "NORMALS" | "TENSORS" | "TEXTURE_COORDINATES" => {
                    let name = self.need_word("the array name")?;
                    let comps = match kw.as_str() {
                        "TENSORS" => 9,
                        "TEXTURE_COORDINATES" => self.number("the dimension")?.clamp(1, 3),
                        _ => 3,
                    };
                    let ty = self.need_word("the array type")?;
                    let array = self.array(name, comps, tuples_here, &ty)?;
                    if section_points {
                        point_arrays.push(array);
                    }
                }
                other => return Err(self.error(
                    "a section keyword (POINTS, POINT_DATA, CELL_DATA, FIELD, SCALARS, VECTORS, …)",
                    format!("{other:?} at byte {}", self.at),
                )),
            }
        }
        let dims = dims.ok_or_else(|| self.error("DIMENSIONS", "none"))?;
        let positions = positions.ok_or_else(|| self.error("POINTS", "none"))?;
        let scalar = self.choose(point_arrays, array)?;
        Ok(PieceData {
            extent: dims.map(|d| [0, d as i64 - 1]),
            dims,
            positions,
            scalar,
        })
    }

    /// 5.1 writes a METADATA block after an array (ended by an empty line).
    /// An attribute array's `tuples` × `components` values of type `ty`,
    /// and the METADATA block that may follow them.
    fn array(&mut self, name: String, components: usize, tuples: usize, ty: &str) -> Result<Array> {
        let values = self.values(components.saturating_mul(tuples), ty, &name)?;
        self.maybe_metadata();
        Ok(Array {
            name,
            components,
            values,
        })
    }

    fn maybe_metadata(&mut self) {
        let save = self.at;
        match self.word() {
            Some(w) if w == "METADATA" => self.skip_metadata(),
            _ => self.at = save,
        }
    }

    fn skip_metadata(&mut self) {
        self.line();
        while self.at < self.bytes.len() {
            if self.line().trim().is_empty() {
                break;
            }
        }
    }

    /// `n` values of VTK legacy type `ty`, ASCII or big-endian binary.
    fn values(&mut self, n: usize, ty: &str, what: &str) -> Result<Vec<f64>> {
        let size = match ty {
            "bit" => return Err(self.error(format!("a numeric type for {what}"), "bit")),
            "unsigned_char" | "char" => 1,
            "unsigned_short" | "short" => 2,
            "unsigned_int" | "int" | "float" => 4,
            "unsigned_long" | "long" | "double" | "vtktypeint64" | "vtktypeuint64"
            | "vtkIdType" => 8,
            other => {
                return Err(self.error(format!("a numeric type for {what}"), format!("{other:?}")))
            }
        };
        let left = self.bytes.len() - self.at;
        // ASCII needs at least two bytes a value (a digit and a separator).
        let need = if self.binary {
            n.checked_mul(size)
        } else {
            n.checked_mul(2).map(|b| b.saturating_sub(1))
        };
        if need.is_none_or(|b| b > left) {
            return Err(self.error(
                format!("{n} values of {what}"),
                format!("{left} bytes left in the file"),
            ));
        }
        if !self.binary {
            let mut out = Vec::with_capacity(n);
            for _ in 0..n {
                let w = self.need_word(&format!("{n} values of {what}"))?;
                out.push(
                    w.parse::<f64>()
                        .map_err(|_| self.error(format!("numbers in {what}"), format!("{w:?}")))?,
                );
            }
            return Ok(out);
        }
        // The binary block starts after the header line's newline.
        if self.bytes.get(self.at) == Some(&b'\r') {
            self.at += 1;
        }
        if self.bytes.get(self.at) == Some(&b'\n') {
            self.at += 1;
        }
        let block = self.bytes.get(self.at..self.at + n * size).ok_or_else(|| {
            self.error(
                format!("{} bytes of {what}", n * size),
                format!("{} bytes left", self.bytes.len() - self.at),
            )
        })?;
        self.at += n * size;
        Ok(block
            .chunks_exact(size)
            .map(|c| match (ty, size) {
                ("float", _) => f32::from_be_bytes(c.try_into().unwrap()) as f64,
                ("double", _) => f64::from_be_bytes(c.try_into().unwrap()),
                ("char", _) => c[0] as i8 as f64,
                ("unsigned_char", _) => c[0] as f64,
                ("short", _) => i16::from_be_bytes(c.try_into().unwrap()) as f64,
                ("unsigned_short", _) => u16::from_be_bytes(c.try_into().unwrap()) as f64,
                ("int", _) => i32::from_be_bytes(c.try_into().unwrap()) as f64,
                ("unsigned_int", _) => u32::from_be_bytes(c.try_into().unwrap()) as f64,
                (t, _) if t.starts_with("unsigned") || t == "vtktypeuint64" => {
                    u64::from_be_bytes(c.try_into().unwrap()) as f64
                }
                _ => i64::from_be_bytes(c.try_into().unwrap()) as f64,
            })
            .collect())
    }

    fn choose(
        &self,
        arrays: Vec<Array>,
        array: Option<&str>,
    ) -> Result<Option<(String, Vec<f32>)>> {
        let list = || {
            if arrays.is_empty() {
                "no point-data array".to_string()
            } else {
                let n: Vec<String> = arrays
                    .iter()
                    .map(|a| format!("{:?} ({} components)", a.name, a.components))
                    .collect();
                format!("the point-data arrays {}", n.join(", "))
            }
        };
        let i = match array {
            Some(name) => arrays.iter().position(|a| a.name == name).ok_or_else(|| {
                self.error(
                    format!("a point-data array named {name:?} (--array)"),
                    list(),
                )
            })?,
            None if arrays.is_empty() => return Ok(None),
            None => {
                let ones: Vec<usize> = (0..arrays.len())
                    .filter(|&i| arrays[i].components == 1)
                    .collect();
                match ones[..] {
                    [one] => one,
                    _ => {
                        return Err(self.error(
                            "an array named to pick the point-data scalar, or exactly one one-component point-data array",
                            list(),
                        ))
                    }
                }
            }
        };
        let a = &arrays[i];
        if a.components != 1 {
            return Err(self.error(
                format!("a one-component (scalar) point-data array {:?}", a.name),
                format!("{} components", a.components),
            ));
        }
        Ok(Some((
            a.name.clone(),
            a.values.iter().map(|&v| v as f32).collect(),
        )))
    }
}

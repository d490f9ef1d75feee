//! The five properties of a PLOT3D binary file that the file does not
//! state (byte order, real precision, record markers, block-count word,
//! iblank), as [`layout`](super::layout) detects them. Plain types, used by
//! the readers, the writer and the solution they give.

use std::fmt;
use std::str::FromStr;

/// Byte order of every int and real in the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Endian {
    Big,
    Little,
}

impl Endian {
    pub fn other(self) -> Endian {
        match self {
            Endian::Big => Endian::Little,
            Endian::Little => Endian::Big,
        }
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Endian::Big => "big-endian",
            Endian::Little => "little-endian",
        }
    }
}

impl FromStr for Endian {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "big" | "be" | "big-endian" => Ok(Endian::Big),
            "little" | "le" | "little-endian" => Ok(Endian::Little),
            _ => Err(format!("expected big or little, found {s:?}")),
        }
    }
}

/// Size of every real in the file (coordinates, Q header and Q arrays).
/// Ints (dims, block count, iblank, record markers) are 4 bytes in both.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Precision {
    F32,
    F64,
}

impl Precision {
    pub fn bytes(self) -> usize {
        match self {
            Precision::F32 => 4,
            Precision::F64 => 8,
        }
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Precision::F32 => "float32",
            Precision::F64 => "float64",
        }
    }
}

impl FromStr for Precision {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "f32" | "float32" | "single" => Ok(Precision::F32),
            "f64" | "float64" | "double" => Ok(Precision::F64),
            _ => Err(format!("expected f32 or f64, found {s:?}")),
        }
    }
}

/// The five properties of a PLOT3D binary file that the file does not state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Plot3dLayout {
    pub endian: Endian,
    pub precision: Precision,
    /// Fortran unformatted records: a 4-byte length before and after each record.
    pub record_markers: bool,
    /// The file starts with a block-count word (even when it holds one block).
    pub multi_block: bool,
    /// An int32 iblank array follows Z in every XYZ block (XYZ files only).
    pub iblank: bool,
}

impl fmt::Display for Plot3dLayout {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} {}, {}, {}, {}",
            self.endian.as_str(),
            self.precision.as_str(),
            if self.multi_block {
                "block-count word"
            } else {
                "single block"
            },
            if self.record_markers {
                "Fortran record markers"
            } else {
                "no record markers"
            },
            if self.iblank { "iblank" } else { "no iblank" },
        )
    }
}

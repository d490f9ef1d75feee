//! The input formats, in one table ([`FORMATS`]): per format its name, the
//! flag naming its file and the options it takes, how a file of it is
//! recognised (by the ending of its name), its reader, and the kinds of
//! file `curvipeel fuzz` and the cargo-fuzz targets mutate for it with
//! their seeds. The CLI's input flags (one group), `scene::input`, the fuzz
//! kinds and the cargo-fuzz targets are all made from this table: a new
//! format is its reader file plus one entry here.
//!
//! The readers themselves are the modules of `grid` (`plot3d`, `raw`,
//! `vts`, …); the adapters below only turn a [`GridInput`]'s options into
//! their arguments, and the seeds are in [`seeds`].

pub mod input;
pub mod seeds;
mod vtk_seeds;

use super::plot3d::{self, Plot3dOverrides};
use super::raw::{self, slc, RawType};
use super::{datasets, pvts, vtk_legacy, vts, CurvilinearGrid};
use crate::error::{Error, Result};
pub use input::{GridInput, InputValue};
use std::path::{Path, PathBuf};

/// What an input flag takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Takes {
    /// A file (made absolute in a run's record).
    File,
    /// A whole number ≥ 0.
    Number,
    /// Any text (a name, `X,Y,Z`, a type).
    Text,
}

/// One flag of an input: its name (the CLI's long flag, and the key of
/// its value in [`GridInput`]), what it takes, and what it means.
#[derive(Debug, PartialEq, Eq)]
pub struct InputFlag {
    pub name: &'static str,
    pub value_name: &'static str,
    pub takes: Takes,
    pub help: &'static str,
}

/// One kind of file the fuzzers mutate: its seed files (valid files) and
/// the bytes entry point of its reader. `read` returns the grid a file
/// makes, for the checks `render` makes first (`harness::fuzz`), or `None`
/// when the kind is checked here already (a Q file's functions, a `.p3d`).
#[derive(Debug)]
pub struct FuzzKind {
    /// Its name (`curvipeel fuzz --input NAME`, the cargo-fuzz corpus folder).
    pub name: &'static str,
    /// The file name errors carry (and a finding is written as).
    pub file_name: &'static str,
    /// Binary (bytes mutated) or text (mutations that keep it mostly text).
    pub binary: bool,
    /// The number of its stream of mutations (input i of a run seeded s is
    /// a function of s, this and i): distinct for every kind, and never
    /// renumbered, so that a seed gives the same inputs after a kind is
    /// added (a new kind takes the next free number; tested).
    pub stream: u64,
    pub seeds: fn() -> Vec<Vec<u8>>,
    pub read: fn(&Path, &[u8]) -> Result<Option<CurvilinearGrid>>,
}

/// One input format (see the module doc).
#[derive(Debug)]
pub struct Format {
    /// What the format is called (docs, errors).
    pub name: &'static str,
    /// The flag that names its file: one of the CLI's input group.
    pub file: InputFlag,
    /// The options it takes besides (shared ones are the same constant).
    pub options: &'static [&'static InputFlag],
    /// The endings of its files' names, lower case (`.vts`): what
    /// [`detect`] recognises it by.
    pub endings: &'static [&'static str],
    /// Reads the file at the path with the input's options.
    pub read: fn(&Path, &GridInput) -> Result<CurvilinearGrid>,
    /// The other files its file names (a `.p3d`'s set, a `.pvts`'s pieces),
    /// each with its role, for the run's record.
    pub companions: fn(&Path) -> Vec<(String, PathBuf)>,
    pub fuzz: &'static [FuzzKind],
}

/// PLOT3D function number of the scalar (shared by the PLOT3D inputs and
/// the paper's PLOT3D datasets).
pub const FUNCTION: InputFlag = InputFlag {
    name: "function",
    value_name: "N",
    takes: Takes::Number,
    help: "PLOT3D function number of the scalar (VTK's numbering, e.g. 100 density).",
};

/// Which variable of a function file.
pub const VARIABLE: InputFlag = InputFlag {
    name: "variable",
    value_name: "N",
    takes: Takes::Number,
    help: "Which variable of the function file (--function-file, or a .p3d's): 1 is the first.",
};

/// The point-data array of the VTK formats.
pub const ARRAY: InputFlag = InputFlag {
    name: "array",
    value_name: "NAME",
    takes: Takes::Text,
    help: "The point-data scalar array of a VTK file (default: the only one-component point-data array).",
};

const Q: InputFlag = InputFlag {
    name: "q",
    value_name: "FILE",
    takes: Takes::File,
    help: "The PLOT3D solution (Q) file of the grid (standard or OVERFLOW).",
};

const FUNCTION_FILE: InputFlag = InputFlag {
    name: "function-file",
    value_name: "FILE",
    takes: Takes::File,
    help: "A PLOT3D function file (.f) of the grid: its variable --variable N (default 1) is the scalar.",
};

const DIMS: InputFlag = InputFlag {
    name: "dims",
    value_name: "X,Y,Z",
    takes: Takes::Text,
    help: "Node dimensions of the raw volume.",
};

const RAW_TYPE: InputFlag = InputFlag {
    name: "type",
    value_name: "TYPE",
    takes: Takes::Text,
    help: "Voxel type of the raw volume: u8 | u16 | f32 (little-endian; default u8).",
};

/// Every input format, in the order the CLI's help lists them.
pub static FORMATS: [Format; 7] = [
    Format {
        name: "PLOT3D",
        file: InputFlag {
            name: "xyz",
            value_name: "FILE",
            takes: Takes::File,
            help: "A PLOT3D grid (XYZ) file; every block of a multi-block file is rendered, as one scene.",
        },
        options: &[&Q, &FUNCTION, &FUNCTION_FILE, &VARIABLE],
        endings: &[".xyz", ".x", ".g", ".bin"],
        read: read_plot3d,
        companions: no_companions,
        fuzz: &seeds::PLOT3D,
    },
    Format {
        name: "VTK .p3d",
        file: InputFlag {
            name: "p3d",
            value_name: "F.p3d",
            takes: Takes::File,
            help: "VTK's .p3d JSON naming a PLOT3D set: its xyz, q and function files and their layout.",
        },
        options: &[&FUNCTION, &VARIABLE],
        endings: &[".p3d"],
        read: read_p3d,
        companions: p3d_files,
        fuzz: &seeds::P3D,
    },
    Format {
        name: "raw volume",
        file: InputFlag {
            name: "raw",
            value_name: "FILE",
            takes: Takes::File,
            help: "A raw rectilinear volume (with --dims).",
        },
        options: &[&DIMS, &RAW_TYPE],
        endings: &[".raw"],
        read: read_raw,
        companions: no_companions,
        fuzz: &seeds::RAW,
    },
    Format {
        name: "VolVis SLC",
        file: InputFlag {
            name: "slc",
            value_name: "F.slc",
            takes: Takes::File,
            help: "A VolVis SLC volume (Neghip's format, RLE or uncompressed): its voxels as a rectilinear grid.",
        },
        options: &[],
        endings: &[".slc"],
        read: read_slc,
        companions: no_companions,
        fuzz: &seeds::SLC,
    },
    Format {
        name: "VTK XML structured grid",
        file: InputFlag {
            name: "vts",
            value_name: "F.vts",
            takes: Takes::File,
            help: "A VTK XML structured grid (.vts: every encoding VTK writes: ASCII, binary, appended raw or base64, uncompressed, zlib, LZ4 or LZMA).",
        },
        options: &[&ARRAY],
        endings: &[".vts"],
        read: |path, input| vts::read_vts(path, input.text(&ARRAY)),
        companions: no_companions,
        fuzz: &seeds::VTS,
    },
    Format {
        name: "VTK legacy structured grid",
        file: InputFlag {
            name: "vtk",
            value_name: "F.vtk",
            takes: Takes::File,
            help: "A VTK legacy structured grid (.vtk: DATASET STRUCTURED_GRID, ASCII or binary, versions up to 5.1).",
        },
        options: &[&ARRAY],
        endings: &[".vtk"],
        read: |path, input| vtk_legacy::read_vtk(path, input.text(&ARRAY)),
        companions: no_companions,
        fuzz: &seeds::VTK,
    },
    Format {
        name: "ParaView parallel structured grid",
        file: InputFlag {
            name: "pvts",
            value_name: "F.pvts",
            takes: Takes::File,
            help: "A ParaView parallel structured grid (.pvts): its .vts pieces rendered as one scene.",
        },
        options: &[&ARRAY],
        endings: &[".pvts"],
        read: |path, input| pvts::read_pvts(path, input.text(&ARRAY)),
        companions: |path| {
            pvts::piece_paths(path)
                .into_iter()
                .map(|p| (".pvts piece".to_string(), p))
                .collect()
        },
        fuzz: &seeds::PVTS,
    },
];

/// The options a named dataset (`GridInput::dataset`) takes.
pub const DATASET_OPTIONS: [&InputFlag; 1] = [&FUNCTION];

/// The format whose file flag is `name`.
pub fn by_flag(name: &str) -> Option<&'static Format> {
    FORMATS.iter().find(|f| f.file.name == name)
}

/// The format a file's name says it is in (its ending), if one does.
pub fn detect(path: &Path) -> Option<&'static Format> {
    let name = path.file_name()?.to_string_lossy().to_ascii_lowercase();
    FORMATS
        .iter()
        .find(|f| f.endings.iter().any(|e| name.ends_with(e)))
}

/// Every option flag of the formats and the datasets, each once, in the
/// table's order.
pub fn all_options() -> Vec<&'static InputFlag> {
    let mut out: Vec<&'static InputFlag> = Vec::new();
    let listed = FORMATS.iter().flat_map(|f| f.options.iter().copied());
    for flag in DATASET_OPTIONS.into_iter().chain(listed) {
        if !out.iter().any(|o| o.name == flag.name) {
            out.push(flag);
        }
    }
    out
}

/// The inputs that take option `name`, in words (`xyz, p3d or a dataset`).
pub fn takers(name: &str) -> String {
    let mut who: Vec<String> = FORMATS
        .iter()
        .filter(|f| f.options.iter().any(|o| o.name == name))
        .map(|f| f.file.name.to_string())
        .collect();
    if DATASET_OPTIONS.iter().any(|o| o.name == name) {
        who.push("a dataset".into());
    }
    match who.split_last() {
        None => "no input".into(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

/// Every fuzz kind of the formats, in the table's order.
pub fn fuzz_kinds() -> impl Iterator<Item = &'static FuzzKind> {
    FORMATS.iter().flat_map(|f| f.fuzz.iter())
}

/// The prefix of an error that marks an accepted but unusable result (a
/// fuzzing finding).
pub const GARBAGE: &str = "accepted but unusable:";

/// An accepted but unusable result, as an error (see [`GARBAGE`]).
pub fn garbage(what: String) -> Error {
    Error::Other(format!("{GARBAGE} {what}"))
}

fn no_companions(_: &Path) -> Vec<(String, PathBuf)> {
    Vec::new()
}

/// A PLOT3D grid with its Q file (`--function` picks the scalar) or its
/// function file (`--variable` picks it), or alone (a geometric scalar).
fn read_plot3d(xyz: &Path, input: &GridInput) -> Result<CurvilinearGrid> {
    let function = input.number::<u32>(&FUNCTION)?;
    let variable = input.number::<usize>(&VARIABLE)?;
    let ov = Plot3dOverrides::default();
    match (input.path(&Q), input.path(&FUNCTION_FILE)) {
        (_, Some(f)) => {
            if let Some(other) = [
                (&Q, input.path(&Q).is_some()),
                (&FUNCTION, function.is_some()),
            ]
            .into_iter()
            .find_map(|(flag, given)| given.then_some(flag.name))
            {
                return Err(Error::setting(
                    other,
                    "a Q file's scalar or a function file's, not both",
                    "a function-file too",
                ));
            }
            let name = xyz.display().to_string();
            plot3d::read_grid_function_file(&name, xyz, f, variable.unwrap_or(1), &[], &ov)
        }
        (q, None) => {
            if variable.is_some() {
                return Err(Error::setting(
                    VARIABLE.name,
                    "a function file to pick it from (a function-file, or a .p3d that names one)",
                    "none",
                ));
            }
            plot3d::read_grid(xyz, q, function, &ov)
        }
    }
}

/// The PLOT3D set a `.p3d` names: with `variable` its function file, else
/// its Q file (`function`), else its function file's first variable, else
/// the grid alone (a geometric scalar).
fn read_p3d(path: &Path, input: &GridInput) -> Result<CurvilinearGrid> {
    let function = input.number::<u32>(&FUNCTION)?;
    let variable = input.number::<usize>(&VARIABLE)?;
    let set = plot3d::p3d::read_p3d(path)?;
    let name = path.display().to_string();
    let from_function_file = match (&set.q, &set.function, variable) {
        (_, Some(f), Some(v)) => Some((f, v)),
        (None, Some(f), None) => Some((f, 1)),
        _ => None,
    };
    if let Some((f, v)) = from_function_file {
        if function.is_some() {
            return Err(Error::setting(
                FUNCTION.name,
                "a Q file in the .p3d",
                "its function file only",
            ));
        }
        return plot3d::read_grid_function_file(
            &name,
            &set.xyz,
            f,
            v,
            &set.function_names,
            &set.overrides,
        );
    }
    if variable.is_some() {
        return Err(Error::setting(
            VARIABLE.name,
            format!("a function file in {}", path.display()),
            "none",
        ));
    }
    plot3d::read_grid_named(&name, &set.xyz, set.q.as_deref(), function, &set.overrides)
}

/// The files a `.p3d` names (none when it does not parse: the reader says
/// why).
fn p3d_files(path: &Path) -> Vec<(String, PathBuf)> {
    let Ok(set) = plot3d::p3d::read_p3d(path) else {
        return Vec::new();
    };
    let mut files = vec![(".p3d xyz".to_string(), set.xyz)];
    files.extend(set.q.map(|q| (".p3d q".to_string(), q)));
    files.extend(set.function.map(|f| (".p3d function".to_string(), f)));
    files
}

/// A raw volume of `dims` nodes of `type` (u8 unless given).
fn read_raw(path: &Path, input: &GridInput) -> Result<CurvilinearGrid> {
    let dims_text = input.text(&DIMS).ok_or_else(|| {
        Error::setting(
            DIMS.name,
            "the node dimensions X,Y,Z of the raw volume",
            "none",
        )
    })?;
    let dims = parse_dims(dims_text)?;
    let ty: RawType = match input.text(&RAW_TYPE) {
        None => RawType::U8,
        Some(t) => t
            .parse()
            .map_err(|e: String| Error::setting("raw_type", "u8, u16 or f32", e))?,
    };
    raw::read_raw(path, dims, ty, [1.0; 3])
}

/// Parses `X,Y,Z` node dimensions.
pub fn parse_dims(s: &str) -> Result<[usize; 3]> {
    let bad = || Error::setting(DIMS.name, "three node counts X,Y,Z, e.g. 64,64,64", s);
    let v: Vec<usize> = s
        .split(',')
        .map(|p| p.trim().parse::<usize>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| bad())?;
    match v[..] {
        [x, y, z] => Ok([x, y, z]),
        _ => Err(bad()),
    }
}

/// An SLC volume's voxels as a rectilinear grid (all of them: Neghip's
/// one-voxel border is the dataset's, `datasets`).
fn read_slc(path: &Path, _: &GridInput) -> Result<CurvilinearGrid> {
    let vol = slc::read_slc(path)?;
    datasets::slc_grid(&path.display().to_string(), &vol, 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Flags are unique across the table (a shared option is one constant),
    /// every format's file flag ending is lower case and recognised, and
    /// no two formats claim an ending.
    #[test]
    fn the_table_is_consistent() {
        let mut names: Vec<&str> = FORMATS.iter().map(|f| f.file.name).collect();
        names.extend(all_options().iter().map(|o| o.name));
        let count = names.len();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), count, "a flag named twice: {names:?}");
        for f in &FORMATS {
            assert_eq!(f.file.takes, Takes::File, "{}", f.name);
            for e in f.endings {
                assert_eq!(*e, e.to_ascii_lowercase());
                let p = PathBuf::from(format!("dir/Grid{}", e.to_ascii_uppercase()));
                assert_eq!(detect(&p).map(|d| d.name), Some(f.name), "{e}");
            }
        }
        for o in all_options() {
            let same: Vec<&&InputFlag> = FORMATS
                .iter()
                .flat_map(|f| f.options.iter())
                .filter(|x| x.name == o.name)
                .collect();
            assert!(same.iter().all(|x| ***x == *o), "{} defined twice", o.name);
        }
        assert!(detect(Path::new("notes.txt")).is_none());
    }

    #[test]
    fn takers_name_the_inputs() {
        assert_eq!(takers("function"), "xyz, p3d or a dataset");
        assert_eq!(takers("array"), "vts, vtk or pvts");
        assert_eq!(takers("dims"), "raw");
        assert_eq!(takers("nothing"), "no input");
    }

    #[test]
    fn dims_parse_and_bad_ones_name_the_setting() {
        assert_eq!(parse_dims("64,64,64").unwrap(), [64, 64, 64]);
        for bad in ["64,64", "a,b,c", "", "1,2,3,4"] {
            let e = parse_dims(bad).unwrap_err().to_string();
            assert!(e.starts_with("dims:"), "{e}");
        }
    }
}

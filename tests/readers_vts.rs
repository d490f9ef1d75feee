//! `render --vts F --array NAME`: VTK XML structured grids (our reader).
//! Files written by vtkio (an independent writer) (float64 and float32 points), hand-written
//! samples in the three encodings of the format (ASCII, inline base64
//! binary, appended raw), and bad input: every error names the file, what
//! was expected and what was found. The CLI test needs EGL + Mesa.

mod common;

use curvipeel::grid::{synthetic, vts, vts_samples, CurvilinearGrid};
use std::path::{Path, PathBuf};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataArray, DataSet, Extent, IOBuffer, Piece,
    StructuredGridPiece, Version, Vtk,
};

/// A small warped grid and a closed-form scalar, to write and read back.
fn sample_grid() -> CurvilinearGrid {
    synthetic::warped(4, 3, 2, 0.15)
}

/// `grid` as a vtkio model: points in f64 or f32, point data "density"
/// (the grid's scalars) and a 3-component "velocity", cell data "cellid".
fn as_vtk(grid: &CurvilinearGrid, f32_points: bool) -> Vtk {
    let [nx, ny, nz] = grid.node_dims().map(|d| d as i32);
    let extent = Extent::Ranges([0..=nx - 1, 0..=ny - 1, 0..=nz - 1]);
    let coords: Vec<f64> = grid.positions().iter().flat_map(|p| p.to_array()).collect();
    let points = if f32_points {
        IOBuffer::F32(coords.iter().map(|&c| c as f32).collect())
    } else {
        IOBuffer::F64(coords)
    };
    let velocity: Vec<f32> = grid
        .positions()
        .iter()
        .flat_map(|p| p.as_vec3().to_array())
        .collect();
    Vtk {
        version: Version::new((1, 0)),
        title: String::new(),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::StructuredGrid {
            extent: extent.clone(),
            meta: None,
            pieces: vec![Piece::Inline(Box::new(StructuredGridPiece {
                extent,
                points,
                data: Attributes {
                    point: vec![
                        Attribute::DataArray(
                            DataArray::scalars("density", 1).with_data(grid.scalars().to_vec()),
                        ),
                        Attribute::DataArray(DataArray::vectors("velocity").with_data(velocity)),
                    ],
                    cell: vec![Attribute::DataArray(
                        DataArray::scalars("cellid", 1)
                            .with_data((0..grid.cell_count() as i32).collect::<Vec<_>>()),
                    )],
                },
            }))],
        },
    }
}

fn write(dir: &Path, name: &str, text: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn assert_mentions(e: &str, parts: &[&str]) {
    for p in parts {
        assert!(e.contains(p), "{p:?} missing from: {e}");
    }
}

#[test]
fn files_written_by_vtkio_read_back_exactly() {
    let dir = common::scratch_dir("vts_vtkio");
    let g = sample_grid();
    for f32_points in [false, true] {
        let path = dir.join(format!("grid_{f32_points}.vts"));
        as_vtk(&g, f32_points).export(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("StructuredGrid"), "{text}");
        let r = vts::read_vts(&path, Some("density")).unwrap();
        assert_eq!(r.node_dims(), g.node_dims());
        assert_eq!(r.scalars(), g.scalars(), "f32 scalars round-trip exactly");
        if f32_points {
            let rounded: Vec<_> = g
                .positions()
                .iter()
                .map(|p| p.as_vec3().as_dvec3())
                .collect();
            assert_eq!(r.positions(), &rounded[..]);
        } else {
            assert_eq!(r.positions(), g.positions());
        }
        assert_eq!(r.scalar_name(), "density (point data)");
        // The only one-component point array is the default.
        assert_eq!(vts::read_vts(&path, None).unwrap().scalars(), g.scalars());
        // A vector array is not a scalar; a cell array is not point data.
        let e = vts::read_vts(&path, Some("velocity"))
            .unwrap_err()
            .to_string();
        assert_mentions(
            &e,
            &[
                path.to_str().unwrap(),
                "one-component",
                "found 3 components",
            ],
        );
        let e = vts::read_vts(&path, Some("cellid"))
            .unwrap_err()
            .to_string();
        assert_mentions(
            &e,
            &["\"cellid\" only as cell data", "\"density\" (1 components)"],
        );
        let e = vts::read_vts(&path, Some("nope")).unwrap_err().to_string();
        assert_mentions(
            &e,
            &[
                "point-data array named \"nope\"",
                "\"velocity\" (3 components)",
            ],
        );
    }
}

/// 3×2×2 nodes at (i, j, k) with scalar i + 10 j + 100 k: the closed form
/// every hand-written sample encodes.
fn expected_grid() -> (Vec<[f64; 3]>, Vec<f32>) {
    let mut p = Vec::new();
    let mut s = Vec::new();
    for k in 0..2 {
        for j in 0..2 {
            for i in 0..3 {
                p.push([i as f64, j as f64 * 0.5, k as f64 * 2.0]);
                s.push((i + 10 * j + 100 * k) as f32);
            }
        }
    }
    (p, s)
}

fn check_expected(g: &CurvilinearGrid) {
    let (p, s) = expected_grid();
    assert_eq!(g.node_dims(), [3, 2, 2]);
    let got: Vec<[f64; 3]> = g.positions().iter().map(|v| v.to_array()).collect();
    assert_eq!(got, p);
    assert_eq!(g.scalars(), &s[..]);
}

/// The VTKFile document of the 3×2×2 samples around a piece's `body`.
fn header(body: &str, appended: &str) -> String {
    vts_samples::document([3, 2, 2], body, appended)
}

#[test]
fn hand_written_ascii_sample() {
    let dir = common::scratch_dir("vts_ascii");
    let (p, s) = expected_grid();
    let path = write(&dir, "ascii.vts", &vts_samples::ascii([3, 2, 2], &p, &s));
    check_expected(&vts::read_vts(&path, Some("T")).unwrap());
}

#[test]
fn hand_written_binary_sample() {
    let dir = common::scratch_dir("vts_binary");
    let (p, s) = expected_grid();
    let path = write(&dir, "binary.vts", &vts_samples::binary([3, 2, 2], &p, &s));
    check_expected(&vts::read_vts(&path, Some("T")).unwrap());
}

#[test]
fn hand_written_appended_raw_sample() {
    let dir = common::scratch_dir("vts_appended");
    let (p, s) = expected_grid();
    let path = write(
        &dir,
        "appended.vts",
        &vts_samples::appended_raw([3, 2, 2], &p, &s),
    );
    check_expected(&vts::read_vts(&path, None).unwrap());
}

#[test]
fn bad_files_name_the_file_the_expectation_and_the_finding() {
    let dir = common::scratch_dir("vts_bad");
    let missing = dir.join("missing.vts");
    let e = vts::read_vts(&missing, None).unwrap_err().to_string();
    // An unreadable file is an I/O error naming it, as everywhere in the crate.
    assert_mentions(&e, &["missing.vts", "No such file"]);

    let junk = write(&dir, "junk.vts", b"this is not xml");
    let e = vts::read_vts(&junk, None).unwrap_err().to_string();
    assert_mentions(
        &e,
        &[
            "junk.vts",
            "expected a VTK XML StructuredGrid file",
            "found",
        ],
    );

    let image = write(
        &dir,
        "image.vti",
        b"<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\">\n\
          <ImageData WholeExtent=\"0 1 0 1 0 1\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n\
          <Piece Extent=\"0 1 0 1 0 1\"><PointData></PointData><CellData></CellData></Piece>\n</ImageData>\n</VTKFile>\n",
    );
    let e = vts::read_vts(&image, None).unwrap_err().to_string();
    assert_mentions(
        &e,
        &[
            "image.vti",
            "StructuredGrid data set",
            "found data set type ImageData",
        ],
    );

    // Too few points for the extent.
    let body = "<PointData><DataArray type=\"Float32\" Name=\"T\" format=\"ascii\">0 1 2</DataArray></PointData>\n\
                <Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0</DataArray></Points>\n";
    let short = write(&dir, "short.vts", header(body, "").as_bytes());
    let e = vts::read_vts(&short, Some("T")).unwrap_err().to_string();
    assert_mentions(
        &e,
        &["short.vts", "expected 36 values in the points", "found 6"],
    );

    // A piece without points (vtkio 0.6 panicked on it).
    let no_points = write(&dir, "no_points.vts", header("", "").as_bytes());
    let e = vts::read_vts(&no_points, None).unwrap_err().to_string();
    assert_mentions(
        &e,
        &[
            "no_points.vts",
            "<Points> element in every <Piece>",
            "found 1 <Piece> and 0 <Points>",
        ],
    );

    // A one-node-thick extent has no cells.
    let body = "<PointData><DataArray type=\"Float32\" Name=\"T\" format=\"ascii\">0 1 2 3 4 5</DataArray></PointData>\n\
                <Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">\
                0 0 0 1 0 0 2 0 0 0 1 0 1 1 0 2 1 0</DataArray></Points>\n";
    let flat = header(body, "").replace("0 2 0 1 0 1", "0 2 0 1 0 0");
    let flat = write(&dir, "flat.vts", flat.as_bytes());
    let e = vts::read_vts(&flat, None).unwrap_err().to_string();
    assert_mentions(
        &e,
        &[
            "flat.vts",
            "at least 2 nodes along every axis",
            "the piece's extent",
        ],
    );
}

#[test]
fn the_cli_renders_a_vts_file() {
    let dir = common::scratch_dir("vts_cli");
    let path = dir.join("grid.vts");
    as_vtk(&sample_grid(), false).export(&path).unwrap();
    let png = dir.join("vts.png");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(["render", "--vts"])
        .arg(&path)
        .args(["--array", "density", "--size", "32", "--out"])
        .arg(&png)
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stderr}");
    assert!(
        stdout.contains("grid.vts") && stdout.contains("iterations"),
        "{stdout}"
    );
    // Some pixel is lit: the grid is in view and its field is visible.
    let img = image::open(&png).unwrap().to_rgba8();
    assert!(img.pixels().any(|p| p.0[3] > 0), "an empty image");
    // --array without a VTK input is refused by name, naming the inputs
    // that take it.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(["render", "--array", "density"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--array") && stderr.contains("vts, vtk or pvts"),
        "{stderr}"
    );
}

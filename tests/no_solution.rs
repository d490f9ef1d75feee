//! A grid given without a solution (PLOT3D XYZ without a Q file, a VTK
//! structured grid without point data) renders a geometric scalar a user
//! can see, named in the output, with a line saying no solution was given,
//! instead of a black image. Needs EGL + Mesa: fails loudly when missing.

mod common;

use curvipeel::grid::plot3d::write::{encode_xyz, XyzBlockData};
use curvipeel::grid::plot3d::{Endian, Plot3dLayout, Precision};
use curvipeel::grid::synthetic;
use std::path::Path;

const BIN: &str = env!("CARGO_BIN_EXE_curvipeel");

/// Renders `args` at 48² into `dir/out.png`: (stdout, the PNG's RGBA).
pub fn render(dir: &Path, args: &[&str]) -> (String, Vec<u8>) {
    let png = dir.join("out.png");
    let out = std::process::Command::new(BIN)
        .arg("render")
        .args(args)
        .args(["--size", "48", "--out", png.to_str().unwrap()])
        .output()
        .expect("runs the binary");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (stdout, image::open(&png).unwrap().to_rgba8().into_raw())
}

/// Pixels whose colour is not black: what a user sees.
pub fn lit_pixels(rgba: &[u8]) -> usize {
    rgba.chunks_exact(4)
        .filter(|p| p[..3].iter().any(|&c| c > 0))
        .count()
}

#[test]
fn plot3d_without_q_renders_a_named_geometric_scalar() {
    let dir = common::scratch_dir("no_solution_xyz");
    let g = synthetic::warped(9, 7, 5, 0.15);
    let layout = Plot3dLayout {
        endian: Endian::Little,
        precision: Precision::F32,
        record_markers: true,
        multi_block: false,
        iblank: false,
    };
    let bytes = encode_xyz(
        layout,
        &[XyzBlockData {
            dims: g.node_dims(),
            positions: g.positions(),
            iblank: None,
        }],
    );
    let xyz = dir.join("g.xyz");
    std::fs::write(&xyz, bytes).unwrap();
    let (out, rgba) = render(&dir, &["--xyz", xyz.to_str().unwrap()]);
    assert!(out.contains("no solution was given"), "{out}");
    assert!(out.contains("distance along"), "{out}");
    assert!(out.contains("no Q file"), "{out}");
    // The grid fills a good part of the generic view's 48² frame: at least
    // a tenth of the pixels lit (a constant scalar left every pixel black).
    let lit = lit_pixels(&rgba);
    assert!(lit * 10 >= 48 * 48, "only {lit} of {} pixels lit", 48 * 48);
}

#[test]
fn vts_without_point_data_renders_a_named_geometric_scalar() {
    let dir = common::scratch_dir("no_solution_vts");
    let g = synthetic::warped(6, 5, 4, 0.15);
    let coords: Vec<String> = g
        .positions()
        .iter()
        .flat_map(|p| p.to_array())
        .map(|v| v.to_string())
        .collect();
    let body = format!(
        "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">{}</DataArray>\n</Points>\n",
        coords.join(" ")
    );
    let text = curvipeel::grid::vts_samples::document(g.node_dims(), &body, "");
    let path = dir.join("bare.vts");
    std::fs::write(&path, text).unwrap();
    let read = curvipeel::grid::vts::read_vts(&path, None).unwrap();
    // Each node's distance along the longest axis, exactly (from the
    // positions written, which read back exactly: shortest round-trip text).
    let axis = curvipeel::grid::geometric::longest_axis(&g);
    let min = g
        .positions()
        .iter()
        .map(|p| p[axis])
        .fold(f64::INFINITY, f64::min);
    let want: Vec<f32> = g
        .positions()
        .iter()
        .map(|p| (p[axis] - min) as f32)
        .collect();
    assert_eq!(read.scalars(), &want[..]);
    let (out, rgba) = render(&dir, &["--vts", path.to_str().unwrap()]);
    assert!(
        out.contains("no solution was given") && out.contains("no point data"),
        "{out}"
    );
    let lit = lit_pixels(&rgba);
    assert!(lit * 10 >= 48 * 48, "only {lit} of {} pixels lit", 48 * 48);
}

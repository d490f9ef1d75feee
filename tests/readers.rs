//! PLOT3D and raw readers on files written here in every layout, and every
//! kind of bad input. (The real datasets: tests/real_datasets.rs.)

mod common;

use curvipeel::grid::plot3d::layout::MAX_TRAILING_PADDING;
use curvipeel::grid::plot3d::write::{encode_q, encode_xyz, QBlockData, XyzBlockData};
use curvipeel::grid::plot3d::{self, Endian, Plot3dLayout, Plot3dOverrides, Precision};
use curvipeel::grid::raw::{read_raw, RawType};
use curvipeel::grid::{geometric, GridKind, MAX_NODES};
use glam::DVec3;
use std::path::{Path, PathBuf};

// --- synthetic content ------------------------------------------------------

/// A warped block whose coordinates are not short binary fractions, so that a
/// wrong byte order or precision could not decode to the same numbers.
fn block_positions(dims: [usize; 3], seed: f64) -> Vec<DVec3> {
    let mut p = Vec::new();
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                let (x, y, z) = (i as f64, j as f64, k as f64);
                p.push(DVec3::new(
                    x + 0.1 * (y + seed).sin(),
                    y * 1.3 + 0.07 * (z * x + seed).cos(),
                    z / 3.0 + seed,
                ));
            }
        }
    }
    p
}

fn block_iblank(n: usize) -> Vec<i32> {
    (0..n).map(|v| [1, -1, 0, 2][v % 4]).collect()
}

fn q_arrays(n: usize, seed: f64) -> [Vec<f64>; 5] {
    std::array::from_fn(|c| {
        (0..n)
            .map(|v| 1.0 + c as f64 + 0.01 * (v as f64 + seed).sin())
            .collect()
    })
}

/// What a value written in `precision` reads back as.
fn stored(v: f64, precision: Precision) -> f64 {
    match precision {
        Precision::F32 => v as f32 as f64,
        Precision::F64 => v,
    }
}

fn all_layouts(with_iblank: bool) -> Vec<Plot3dLayout> {
    let mut v = Vec::new();
    for endian in [Endian::Big, Endian::Little] {
        for precision in [Precision::F32, Precision::F64] {
            for record_markers in [false, true] {
                for multi_block in [false, true] {
                    for iblank in if with_iblank {
                        vec![false, true]
                    } else {
                        vec![false]
                    } {
                        v.push(Plot3dLayout {
                            endian,
                            precision,
                            record_markers,
                            multi_block,
                            iblank,
                        });
                    }
                }
            }
        }
    }
    v
}

fn block_dims(multi: bool) -> Vec<[usize; 3]> {
    if multi {
        vec![[3, 4, 5], [2, 2, 2], [4, 3, 2]]
    } else {
        vec![[3, 4, 5]]
    }
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// A big-endian float32 single-block XYZ file like Blunt Fin's.
fn plain_layout() -> Plot3dLayout {
    Plot3dLayout {
        endian: Endian::Big,
        precision: Precision::F32,
        record_markers: false,
        multi_block: false,
        iblank: false,
    }
}

fn plain_xyz(dims: [usize; 3]) -> (Vec<u8>, Vec<DVec3>) {
    let pos = block_positions(dims, 0.5);
    let bytes = encode_xyz(
        plain_layout(),
        &[XyzBlockData {
            dims,
            positions: &pos,
            iblank: None,
        }],
    );
    (bytes, pos)
}

fn plain_q(dims: [usize; 3]) -> Vec<u8> {
    let q = q_arrays(dims.iter().product(), 0.0);
    encode_q(
        plain_layout(),
        &[QBlockData {
            dims,
            header: [0.5, 0.0, 1e5, 1.0],
            q: [&q[0], &q[1], &q[2], &q[3], &q[4]],
        }],
    )
}

fn header_only(words: &[i32], endian: Endian, extra: usize) -> Vec<u8> {
    let mut b: Vec<u8> = words
        .iter()
        .flat_map(|w| match endian {
            Endian::Big => w.to_be_bytes(),
            Endian::Little => w.to_le_bytes(),
        })
        .collect();
    b.resize(b.len() + extra, 0x3f);
    b
}

fn xyz_err(path: &Path) -> String {
    plot3d::read_xyz(path, &Plot3dOverrides::default())
        .unwrap_err()
        .to_string()
}

fn assert_mentions(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "error message lacks {p:?}:\n{msg}");
    }
}

// --- layout detection -------------------------------------------------------

#[test]
fn every_xyz_layout_is_detected_and_round_trips() {
    let dir = common::scratch_dir("xyz_layouts");
    for layout in all_layouts(true) {
        let dims = block_dims(layout.multi_block);
        let pos: Vec<_> = dims
            .iter()
            .enumerate()
            .map(|(b, &d)| block_positions(d, b as f64))
            .collect();
        let ib: Vec<_> = dims
            .iter()
            .map(|d| block_iblank(d.iter().product()))
            .collect();
        let blocks: Vec<_> = (0..dims.len())
            .map(|b| XyzBlockData {
                dims: dims[b],
                positions: &pos[b],
                iblank: Some(&ib[b]),
            })
            .collect();
        let path = write(&dir, "g.xyz", &encode_xyz(layout, &blocks));
        let read = plot3d::read_xyz_blocks(&path, &Plot3dOverrides::default())
            .unwrap_or_else(|e| panic!("{layout}: {e}"));
        assert_eq!(read.len(), dims.len(), "{layout}");
        for (b, g) in read.iter().enumerate() {
            assert_eq!(
                g.layout, layout,
                "detected layout of a file written as {layout}"
            );
            assert_eq!((g.dims, g.block, g.block_count), (dims[b], b, dims.len()));
            assert_eq!(g.trailing_padding, 0);
            for (got, want) in g.positions.iter().zip(&pos[b]) {
                // Exact: the reader must return the stored bits, nothing else.
                assert_eq!(*got, want.map(|c| stored(c, layout.precision)), "{layout}");
            }
            assert_eq!(g.iblank.as_deref(), layout.iblank.then_some(&ib[b][..]));
        }
        let first = plot3d::read_xyz(&path, &Plot3dOverrides::default()).unwrap();
        assert_eq!(first.positions, read[0].positions);
    }
}

#[test]
fn every_q_layout_is_detected_and_round_trips() {
    let dir = common::scratch_dir("q_layouts");
    for layout in all_layouts(false) {
        let dims = block_dims(layout.multi_block);
        let qs: Vec<_> = dims
            .iter()
            .enumerate()
            .map(|(b, d)| q_arrays(d.iter().product(), b as f64))
            .collect();
        let headers: Vec<[f64; 4]> = (0..dims.len())
            .map(|b| [2.95, 0.1 * b as f64, 2.1e6, 1.3911])
            .collect();
        let blocks: Vec<_> = (0..dims.len())
            .map(|b| QBlockData {
                dims: dims[b],
                header: headers[b],
                q: [&qs[b][0], &qs[b][1], &qs[b][2], &qs[b][3], &qs[b][4]],
            })
            .collect();
        let path = write(&dir, "s.q", &encode_q(layout, &blocks));
        let read = plot3d::read_q_blocks(&path, &Plot3dOverrides::default())
            .unwrap_or_else(|e| panic!("{layout}: {e}"));
        assert_eq!(read.len(), dims.len());
        for (b, s) in read.iter().enumerate() {
            assert_eq!(
                s.layout, layout,
                "detected layout of a Q file written as {layout}"
            );
            assert_eq!(s.dims, dims[b]);
            let h = headers[b].map(|v| stored(v, layout.precision));
            assert_eq!([s.fsmach, s.alpha, s.re, s.time], h);
            let got = [&s.rho, &s.rho_u, &s.rho_v, &s.rho_w, &s.e];
            for c in 0..5 {
                let want: Vec<f64> = qs[b][c]
                    .iter()
                    .map(|&v| stored(v, layout.precision))
                    .collect();
                assert_eq!(got[c], &want, "{layout}, Q component {}", c + 1);
            }
        }
    }
}

#[test]
fn overrides_pin_the_layout() {
    let dir = common::scratch_dir("overrides");
    let dims = [5, 6, 7];
    let n = 5 * 6 * 7;
    let (bytes, _) = plain_xyz(dims);
    let path = write(&dir, "g.xyz", &bytes);
    // Pinning every property to the truth reads the same grid.
    let truth = Plot3dOverrides {
        endian: Some(Endian::Big),
        precision: Some(Precision::F32),
        record_markers: Some(false),
        multi_block: Some(false),
        iblank: Some(false),
    };
    let g = plot3d::read_xyz(&path, &truth).unwrap();
    assert_eq!(g.layout, plain_layout());
    // A wrong byte order: the dims read as little-endian are absurd.
    let e = plot3d::read_xyz(
        &path,
        &Plot3dOverrides {
            endian: Some(Endian::Little),
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert_mentions(&e, &["g.xyz", "little-endian", "nodes"]);
    // A wrong precision: float64 needs 12 + 24n bytes, the file has 12 + 12n.
    let e = plot3d::read_xyz(
        &path,
        &Plot3dOverrides {
            precision: Some(Precision::F64),
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    let (f64_size, f32_size) = (12 + 24 * n, 12 + 12 * n);
    assert_mentions(
        &e,
        &[
            "g.xyz",
            "float64",
            &f64_size.to_string(),
            &f32_size.to_string(),
            "truncated",
        ],
    );
    // Markers where there are none: the first word (5) is no record length.
    let e = plot3d::read_xyz(
        &path,
        &Plot3dOverrides {
            record_markers: Some(true),
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert_mentions(&e, &["g.xyz", "record marker of 12", "found 5"]);
}

#[test]
fn trailing_zero_padding_up_to_the_bound_is_tolerated() {
    let dir = common::scratch_dir("padding");
    let (bytes, pos) = plain_xyz([5, 6, 7]);
    let padded = [bytes.clone(), vec![0; MAX_TRAILING_PADDING]].concat();
    let g = plot3d::read_xyz(&write(&dir, "ok.xyz", &padded), &Plot3dOverrides::default()).unwrap();
    assert_eq!(g.trailing_padding, MAX_TRAILING_PADDING);
    assert_eq!(g.positions.len(), pos.len());
    assert_eq!(g.layout, plain_layout());

    // One byte more than the bound: no layout fits.
    let too_long = [bytes.clone(), vec![0; MAX_TRAILING_PADDING + 1]].concat();
    let p = write(&dir, "long.xyz", &too_long);
    assert_mentions(
        &xyz_err(&p),
        &[
            "long.xyz",
            "a size that fits",
            &bytes.len().to_string(),
            &too_long.len().to_string(),
        ],
    );

    // Padding that is not zero is data the reader does not understand.
    let mut dirty = [bytes.clone(), vec![0; 100]].concat();
    dirty[bytes.len() + 40] = 7;
    let p = write(&dir, "dirty.xyz", &dirty);
    assert_mentions(
        &xyz_err(&p),
        &[
            "dirty.xyz",
            "zero bytes of padding",
            &format!("offset {}", bytes.len() + 40),
        ],
    );
}

// --- bad input: one test each ---------------------------------------------

#[test]
fn truncated_xyz_names_file_expected_and_found() {
    let dir = common::scratch_dir("truncated");
    let (bytes, _) = plain_xyz([5, 6, 7]);
    let p = write(&dir, "cut.xyz", &bytes[..bytes.len() - 10]);
    assert_mentions(
        &xyz_err(&p),
        &[
            "cut.xyz",
            &format!("at least {} bytes", bytes.len()),
            &format!("found {} bytes", bytes.len() - 10),
            "truncated",
            "5×6×7",
        ],
    );
}

#[test]
fn truncated_q_names_file() {
    let dir = common::scratch_dir("truncated_q");
    let bytes = plain_q([5, 6, 7]);
    let p = write(&dir, "cut.q", &bytes[..bytes.len() - 1]);
    let e = plot3d::read_q(&p, &Plot3dOverrides::default())
        .unwrap_err()
        .to_string();
    assert_mentions(&e, &["cut.q", "truncated", &bytes.len().to_string()]);
}

#[test]
fn file_shorter_than_a_header() {
    let dir = common::scratch_dir("tiny");
    let p = write(&dir, "tiny.xyz", &[0, 0, 0, 5, 0]);
    assert_mentions(
        &xyz_err(&p),
        &["tiny.xyz", "at least 12 bytes", "found 5 bytes"],
    );
}

#[test]
fn size_fitting_no_layout() {
    let dir = common::scratch_dir("no_layout");
    let (bytes, _) = plain_xyz([5, 6, 7]);
    // n = 210 nodes: the candidate sizes are 2532, 3372, 5052 and 5892 bytes.
    // 2532 + 1500 = 4032 lies more than MAX_TRAILING_PADDING past 3372 and
    // below 5052, so no candidate fits, padded or not.
    let odd = [bytes.clone(), vec![1; 1500]].concat();
    let p = write(&dir, "odd.xyz", &odd);
    let e = xyz_err(&p);
    // Every candidate size for these dims is listed.
    let n = 210;
    let sizes = [12 + 12 * n, 12 + 16 * n, 12 + 24 * n, 12 + 28 * n];
    let mut parts = vec!["odd.xyz".to_string(), format!("found {} bytes", odd.len())];
    parts.extend(sizes.iter().map(|s| s.to_string()));
    assert_mentions(&e, &parts.iter().map(String::as_str).collect::<Vec<_>>());
}

#[test]
fn zero_dims_are_rejected() {
    let dir = common::scratch_dir("zero_dims");
    let p = write(&dir, "zero.xyz", &header_only(&[0, 4, 5], Endian::Big, 64));
    assert_mentions(&xyz_err(&p), &["zero.xyz", "positive node dims", "0 4 5"]);
}

#[test]
fn negative_dims_are_rejected() {
    let dir = common::scratch_dir("negative_dims");
    let p = write(
        &dir,
        "neg.xyz",
        &header_only(&[-3, 4, 5], Endian::Little, 64),
    );
    assert_mentions(&xyz_err(&p), &["neg.xyz", "positive node dims", "-3 4 5"]);
}

#[test]
fn dims_product_overflow_is_rejected() {
    let dir = common::scratch_dir("overflow");
    let m = i32::MAX;
    let p = write(
        &dir,
        "huge.xyz",
        &header_only(&[m, m, m], Endian::Little, 64),
    );
    assert_mentions(
        &xyz_err(&p),
        &[
            "huge.xyz",
            &format!("at most {MAX_NODES} nodes"),
            "overflows",
        ],
    );
}

#[test]
fn dims_above_max_nodes_are_rejected_before_allocating() {
    let dir = common::scratch_dir("max_nodes");
    // 1024³ = 2³⁰ nodes > MAX_NODES = 2²⁸; the file itself is tiny.
    let p = write(
        &dir,
        "big.xyz",
        &header_only(&[1024, 1024, 1024], Endian::Little, 64),
    );
    assert_mentions(
        &xyz_err(&p),
        &[
            "big.xyz",
            &format!("at most {MAX_NODES} nodes"),
            "1073741824 nodes",
        ],
    );
}

#[test]
fn nan_and_inf_coordinates_are_rejected_with_their_node() {
    let dir = common::scratch_dir("nan");
    let dims = [3, 4, 5];
    for (axis, bad, name) in [
        (1, f64::NAN, "y coordinate"),
        (2, f64::INFINITY, "z coordinate"),
    ] {
        let mut pos = block_positions(dims, 0.0);
        let node = 1 + 3 * (2 + 4 * 3); // (i, j, k) = (1, 2, 3)
        pos[node][axis] = bad;
        let bytes = encode_xyz(
            plain_layout(),
            &[XyzBlockData {
                dims,
                positions: &pos,
                iblank: None,
            }],
        );
        let p = write(&dir, "bad.xyz", &bytes);
        assert_mentions(
            &xyz_err(&p),
            &[
                "bad.xyz",
                &format!("finite {name} values"),
                &bad.to_string(),
                "(1, 2, 3)",
            ],
        );
    }
}

#[test]
fn q_dims_must_equal_xyz_dims() {
    let dir = common::scratch_dir("q_dims");
    let xyz = write(&dir, "g.xyz", &plain_xyz([5, 6, 7]).0);
    let q = write(&dir, "s.q", &plain_q([5, 6, 8]));
    let e = plot3d::read_grid(&xyz, Some(&q), None, &Plot3dOverrides::default())
        .unwrap_err()
        .to_string();
    assert_mentions(
        &e,
        &[
            "s.q",
            "Q dims equal to the XYZ dims 5×6×7",
            "g.xyz",
            "found Q dims 5×6×8",
        ],
    );
}

#[test]
fn unknown_function_number_is_rejected() {
    let dir = common::scratch_dir("function");
    let xyz = write(&dir, "g.xyz", &plain_xyz([5, 6, 7]).0);
    let q = write(&dir, "s.q", &plain_q([5, 6, 7]));
    let e = plot3d::read_grid(&xyz, Some(&q), Some(999), &Plot3dOverrides::default())
        .unwrap_err()
        .to_string();
    assert_mentions(&e, &["function:", "found 999", "100 (density)"]);
}

#[test]
fn grid_without_q_has_a_named_zero_scalar_and_refuses_functions() {
    let dir = common::scratch_dir("no_q");
    let xyz = write(&dir, "g.xyz", &plain_xyz([5, 6, 7]).0);
    let g = plot3d::read_grid(&xyz, None, None, &Plot3dOverrides::default()).unwrap();
    assert_eq!(g.kind(), GridKind::Curvilinear);
    assert_eq!(g.cell_count(), 4 * 5 * 6);
    // The geometric scalar: each node's distance along the longest axis.
    // block_positions spans about 4 in x, 6.5 in y (1.3 per node) and 2 in
    // z for 5×6×7 nodes, so the axis is y and the scalar y − min y.
    let (_, pos) = plain_xyz([5, 6, 7]);
    assert_eq!(geometric::longest_axis(&g), 1);
    // The file holds f32 (plain_layout): the positions as stored.
    let y: Vec<f64> = pos.iter().map(|p| stored(p.y, Precision::F32)).collect();
    let min = y.iter().copied().fold(f64::INFINITY, f64::min);
    let want: Vec<f32> = y.iter().map(|y| (y - min) as f32).collect();
    assert_eq!(g.scalars(), &want[..]);
    let (lo, hi) = g.scalar_range();
    assert!(lo == 0.0 && hi > 0.0, "a visible range, found {lo}..{hi}");
    assert!(g.scalar_name().contains("no Q file"), "{}", g.scalar_name());
    assert!(
        g.scalar_name().contains("no solution given"),
        "{}",
        g.scalar_name()
    );
    let e = plot3d::read_grid(&xyz, None, Some(110), &Plot3dOverrides::default())
        .unwrap_err()
        .to_string();
    assert_mentions(&e, &["function:", "no Q file", "g.xyz"]);
}

#[test]
fn read_grid_evaluates_the_chosen_function() {
    let dir = common::scratch_dir("function_ok");
    let dims = [5, 6, 7];
    let xyz = write(&dir, "g.xyz", &plain_xyz(dims).0);
    let q = write(&dir, "s.q", &plain_q(dims));
    let s = plot3d::read_q(&q, &Plot3dOverrides::default()).unwrap();
    let g = plot3d::read_grid(&xyz, Some(&q), None, &Plot3dOverrides::default()).unwrap();
    // Default is function 100: the density array itself, in f32.
    let rho: Vec<f32> = s.rho.iter().map(|&r| r as f32).collect();
    assert_eq!(g.scalars(), &rho[..]);
    assert!(
        g.scalar_name().starts_with("density"),
        "{}",
        g.scalar_name()
    );
    // 163 is the stagnation energy array.
    let g = plot3d::read_grid(&xyz, Some(&q), Some(163), &Plot3dOverrides::default()).unwrap();
    let e: Vec<f32> = s.e.iter().map(|&r| r as f32).collect();
    assert_eq!(g.scalars(), &e[..]);
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let e = xyz_err(Path::new("/no/such/file.xyz"));
    assert_mentions(&e, &["/no/such/file.xyz"]);
}

// --- raw volumes ----------------------------------------------------------

#[test]
fn raw_volumes_decode_each_type_little_endian_x_fastest() {
    let dir = common::scratch_dir("raw");
    let dims = [4, 3, 2];
    let n = 24;
    let values: Vec<f32> = (0..n).map(|v| v as f32 * 1.5).collect();
    let u8s: Vec<u8> = (0..n as u8).collect();
    let u16s: Vec<u8> = (0..n as u16)
        .flat_map(|v| (v * 1000).to_le_bytes())
        .collect();
    let f32s: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    for (ty, bytes, scale) in [
        (RawType::U8, u8s, 1.0f32),
        (RawType::U16, u16s, 1000.0),
        (RawType::F32, f32s, 1.5),
    ] {
        let p = write(&dir, "v.raw", &bytes);
        let g = read_raw(&p, dims, ty, [1.0, 2.0, 0.5]).unwrap();
        assert_eq!(g.kind(), GridKind::Rectilinear);
        assert_eq!(g.cell_count(), 3 * 2);
        // Node (i, j, k) holds voxel i + 4j + 12k, at (i, 2j, k/2).
        let (i, j, k) = (3, 2, 1);
        let v = i + 4 * j + 12 * k;
        assert_eq!(g.scalars()[g.node_index(i, j, k)], v as f32 * scale, "{ty}");
        assert_eq!(g.position(i, j, k), DVec3::new(3.0, 4.0, 0.5));
    }
}

#[test]
fn raw_size_must_equal_dims_times_type_size() {
    let dir = common::scratch_dir("raw_size");
    let p = write(&dir, "short.raw", &[0u8; 100]);
    let e = read_raw(&p, [5, 5, 5], RawType::U16, [1.0; 3])
        .unwrap_err()
        .to_string();
    assert_mentions(
        &e,
        &["short.raw", "250 bytes", "5×5×5 u16", "found 100 bytes"],
    );
}

#[test]
fn raw_bad_dims_spacing_and_values_are_rejected() {
    let dir = common::scratch_dir("raw_bad");
    let p = write(&dir, "v.raw", &[0u8; 8]);
    let e = read_raw(&p, [0, 2, 2], RawType::U8, [1.0; 3])
        .unwrap_err()
        .to_string();
    assert_mentions(&e, &["v.raw", "at least 2 nodes"]);
    let e = read_raw(&p, [2, 2, 2], RawType::U8, [1.0, 0.0, 1.0])
        .unwrap_err()
        .to_string();
    assert_mentions(&e, &["spacing:", "> 0"]);
    let nan: Vec<u8> = [0.0f32, 1.0, f32::NAN, 3.0, 4.0, 5.0, 6.0, 7.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let p = write(&dir, "nan.raw", &nan);
    let e = read_raw(&p, [2, 2, 2], RawType::F32, [1.0; 3])
        .unwrap_err()
        .to_string();
    assert_mentions(&e, &["nan.raw", "finite voxel values", "(0, 1, 0)"]);
}

#[test]
fn multi_block_grid_reads_every_block() {
    let dir = common::scratch_dir("multi_grid");
    let layout = Plot3dLayout {
        multi_block: true,
        ..plain_layout()
    };
    let dims = block_dims(true);
    let pos: Vec<_> = dims.iter().map(|&d| block_positions(d, 0.0)).collect();
    let blocks: Vec<_> = (0..3)
        .map(|b| XyzBlockData {
            dims: dims[b],
            positions: &pos[b],
            iblank: None,
        })
        .collect();
    let p = write(&dir, "m.xyz", &encode_xyz(layout, &blocks));
    let g = plot3d::read_grid_named("M", &p, None, None, &Plot3dOverrides::default()).unwrap();
    assert_eq!(g.name(), "M (3 blocks)");
    // Every block is in the one lattice, node for node (grid::multiblock).
    assert_eq!(g.blocks().len(), 3);
    for (b, placed) in g.blocks().iter().enumerate() {
        assert_eq!(placed.node_dims, dims[b]);
        let back = curvipeel::grid::multiblock::block_data(&g, placed);
        // The file holds float32 (plain_layout).
        let stored: Vec<_> = pos[b].iter().map(|p| p.as_vec3().as_dvec3()).collect();
        assert_eq!(back.positions, stored, "block {b}");
    }
}

// --- OVERFLOW Q, function files, .p3d ------------------------------------

/// Fortran records (big-endian markers and values) written by hand, apart
/// from the reader: each payload between two length words.
fn fortran(records: &[Vec<u8>]) -> Vec<u8> {
    let mut out = Vec::new();
    for r in records {
        out.extend((r.len() as i32).to_be_bytes());
        out.extend(r);
        out.extend((r.len() as i32).to_be_bytes());
    }
    out
}

fn be_ints(v: &[i32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_be_bytes()).collect()
}

fn be_reals(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| (*x as f32).to_be_bytes()).collect()
}

/// A two-block XYZ file with Fortran records (big-endian f32, block count).
fn two_block_xyz(dir: &Path) -> (PathBuf, [[usize; 3]; 2]) {
    let dims = [[4, 3, 3], [3, 3, 4]];
    let layout = Plot3dLayout {
        record_markers: true,
        multi_block: true,
        ..plain_layout()
    };
    let p0 = block_positions(dims[0], 0.5);
    let p1: Vec<DVec3> = block_positions(dims[1], 0.5)
        .into_iter()
        .map(|p| p + DVec3::new(10.0, 0.0, 0.0))
        .collect();
    let bytes = encode_xyz(
        layout,
        &[
            XyzBlockData {
                dims: dims[0],
                positions: &p0,
                iblank: None,
            },
            XyzBlockData {
                dims: dims[1],
                positions: &p1,
                iblank: None,
            },
        ],
    );
    (write(dir, "two.xyz", &bytes), dims)
}

/// OVERFLOW's Q layout: dims record with nq and nqc, a free-stream record
/// of 7 reals + igam + more reals, then nq arrays (here nq 7: γ and one
/// species after the five). Density is read as function 100.
#[test]
fn overflow_q_files_are_read() {
    let dir = common::scratch_dir("overflow_q");
    let (xyz, dims) = two_block_xyz(&dir);
    let (nq, nqc) = (7, 1);
    let mut records = vec![be_ints(&[2]), be_ints(&[4, 3, 3, 3, 3, 4, nq, nqc])];
    let mut want = Vec::new();
    for (b, d) in dims.iter().enumerate() {
        let n = d.iter().product::<usize>();
        let mut props = be_reals(&[0.8, 2.0, 1e6, 0.5, 1.4, 0.0, 300.0]);
        props.extend(be_ints(&[1]));
        props.extend(be_reals(&[1.0, 2.0, 3.0]));
        records.push(props);
        let arrays: Vec<f64> = (0..nq as usize)
            .flat_map(|q| (0..n).map(move |v| 1.0 + q as f64 + 0.01 * v as f64 + b as f64))
            .collect();
        want.extend(arrays[..n].iter().map(|&v| v as f32));
        records.push(be_reals(&arrays));
    }
    let q = write(&dir, "over.q", &fortran(&records));
    let g = plot3d::read_grid(&xyz, Some(&q), Some(100), &Plot3dOverrides::default()).unwrap();
    assert_eq!(g.blocks().len(), 2);
    // The density of each block, in the lattice order of the stacked blocks.
    let mut got = Vec::new();
    for b in g.blocks() {
        for k in 0..b.node_dims[2] {
            for j in 0..b.node_dims[1] {
                for i in 0..b.node_dims[0] {
                    let n = g.node_index(
                        b.node_offset[0] + i,
                        b.node_offset[1] + j,
                        b.node_offset[2] + k,
                    );
                    got.push(g.scalars()[n]);
                }
            }
        }
    }
    assert_eq!(got, want);
    // A dims record that does not match the XYZ file: named.
    let mut bad = records.clone();
    bad[1] = be_ints(&[4, 3, 9, 3, 3, 4, nq, nqc]);
    let qb = write(&dir, "bad.q", &fortran(&bad));
    let e = plot3d::read_grid(&xyz, Some(&qb), None, &Plot3dOverrides::default())
        .unwrap_err()
        .to_string();
    assert_mentions(
        &e,
        &[
            "bad.q",
            "OVERFLOW",
            "XYZ dims 4×3×3 of block 0",
            "found 4 3 9",
        ],
    );
}

/// A function file: dims + nf per block, then nf arrays; --variable N
/// picks the N-th (from 1); one past nf is refused naming the flag.
#[test]
fn function_files_give_the_chosen_variable() {
    let dir = common::scratch_dir("function_file");
    let (xyz, dims) = two_block_xyz(&dir);
    let mut records = vec![be_ints(&[2]), be_ints(&[4, 3, 3, 2, 3, 3, 4, 2])];
    for d in &dims {
        let n = d.iter().product::<usize>();
        let arrays: Vec<f64> = (0..2)
            .flat_map(|f| (0..n).map(move |v| (10 * f + v) as f64))
            .collect();
        records.push(be_reals(&arrays));
    }
    let f = write(&dir, "g.f", &fortran(&records));
    let ov = Plot3dOverrides::default();
    let g = plot3d::read_grid_function_file("g", &xyz, &f, 2, &[], &ov).unwrap();
    let b0 = g.blocks()[0];
    assert_eq!(g.scalars()[g.node_index(0, 0, b0.node_offset[2])], 10.0);
    assert_eq!(
        g.scalars()[g.node_index(3, 2, b0.node_offset[2] + 2)],
        10.0 + 35.0
    );
    assert!(
        g.scalar_name().contains("variable 2"),
        "{}",
        g.scalar_name()
    );
    let e = plot3d::read_grid_function_file("g", &xyz, &f, 3, &[], &ov)
        .unwrap_err()
        .to_string();
    assert_mentions(&e, &["variable:", "1 to 2", "g.f", "found 3"]);

    // The same set through a .p3d (auto-detected layout), with names.
    let p3d = write(
        &dir,
        "set.p3d",
        br#"{"auto-detect-format": true, "filenames": [{"time": 0, "xyz": "two.xyz", "function": "g.f"}],
             "function-names": ["first", "second"]}"#,
    );
    let s = plot3d::p3d::read_p3d(&p3d).unwrap();
    let g2 = plot3d::read_grid_function_file(
        "g",
        &s.xyz,
        s.function.as_ref().unwrap(),
        2,
        &s.function_names,
        &s.overrides,
    )
    .unwrap();
    assert_eq!(g2.scalars(), g.scalars());
    assert!(
        g2.scalar_name().starts_with("second"),
        "{}",
        g2.scalar_name()
    );
    // The layout pinned as VTK's keys say (big-endian, 32-bit, Fortran, multi-grid).
    let pinned = write(
        &dir,
        "pinned.p3d",
        br#"{"byte-order": "big", "precision": 32, "language": "fortran", "multi-grid": true,
             "filenames": [{"xyz": "two.xyz", "function": "g.f"}]}"#,
    );
    let s = plot3d::p3d::read_p3d(&pinned).unwrap();
    let g3 = plot3d::read_grid_function_file(
        "g",
        &s.xyz,
        s.function.as_ref().unwrap(),
        2,
        &[],
        &s.overrides,
    )
    .unwrap();
    assert_eq!(g3.scalars(), g.scalars());
}

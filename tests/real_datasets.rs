//! The real Blunt Fin, LOX Post and Neghip files, found by the data lookup
//! ($CURVIPEEL_DATA_DIR, else the user cache, filled on first use),
//! checked against the facts recorded in reference/data/PROVENANCE.md (dims,
//! layout, padding, ranges, iblank planes, Neghip's inner 64³ of the SLC).
//! Fails loudly when the data is missing (tests/common).

mod common;

use curvipeel::grid::datasets::{self, Dataset};
use curvipeel::grid::plot3d::{self, Endian, Plot3dLayout, Plot3dOverrides, Precision};
use curvipeel::grid::raw::slc;
use curvipeel::grid::{q_functions, GridKind};

/// Big-endian float32, no markers, single block: PROVENANCE's "all four
/// PLOT3D files use the same layout".
fn nasa_layout(iblank: bool) -> Plot3dLayout {
    Plot3dLayout {
        endian: Endian::Big,
        precision: Precision::F32,
        record_markers: false,
        multi_block: false,
        iblank,
    }
}

fn range(v: impl IntoIterator<Item = f64>) -> (f64, f64) {
    v.into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
}

/// PROVENANCE prints ranges to five significant digits; `tol` is one unit
/// in the last printed digit of each bound.
fn assert_range(what: &str, got: (f64, f64), want: (f64, f64), tol: (f64, f64)) {
    assert!(
        (got.0 - want.0).abs() <= tol.0 && (got.1 - want.1).abs() <= tol.1,
        "{what}: range {got:?}, PROVENANCE.md says {want:?} (± {tol:?})"
    );
}

#[test]
fn blunt_fin_xyz_and_q() {
    let ov = Plot3dOverrides::default();
    let g = plot3d::read_xyz(
        &common::data_file(Dataset::BluntFin, "bluntfinxyz.bin"),
        &ov,
    )
    .unwrap();
    assert_eq!(g.layout, nasa_layout(false));
    assert_eq!(g.dims, [40, 32, 32]);
    assert_eq!(
        g.trailing_padding, 0,
        "12 + 12·40960 = 491,532 bytes exactly"
    );
    assert_range(
        "x",
        range(g.positions.iter().map(|p| p.x)),
        (-7.8157, 14.362),
        (1e-4, 1e-3),
    );
    assert_range(
        "y",
        range(g.positions.iter().map(|p| p.y)),
        (0.0, 8.3276),
        (1e-4, 1e-4),
    );
    assert_range(
        "z",
        range(g.positions.iter().map(|p| p.z)),
        (0.0, 5.7243),
        (1e-4, 1e-4),
    );

    let q = plot3d::read_q(&common::data_file(Dataset::BluntFin, "bluntfinq.bin"), &ov).unwrap();
    assert_eq!(q.layout, nasa_layout(false));
    assert_eq!(q.dims, [40, 32, 32]);
    assert_eq!(q.trailing_padding, 484, "819,712 − (28 + 20·40960)");
    // Header: Mach 2.95, alpha 0, Re 2.1e6, time 1.3911 (stored as f32).
    assert_eq!(
        [q.fsmach, q.alpha, q.re, q.time],
        [2.95f32, 0.0, 2.1e6, 1.3911].map(f64::from)
    );
    assert_range(
        "rho",
        range(q.rho.iter().copied()),
        (0.1926, 4.9775),
        (1e-4, 1e-4),
    );
    assert_range(
        "rho u",
        range(q.rho_u.iter().copied()),
        (-2.1835, 5.7903),
        (1e-4, 1e-4),
    );
    assert_range(
        "rho v",
        range(q.rho_v.iter().copied()),
        (-0.32525, 3.5454),
        (1e-5, 1e-4),
    );
    assert_range(
        "rho w",
        range(q.rho_w.iter().copied()),
        (-3.7339, 1.5029),
        (1e-4, 1e-4),
    );
    assert_range(
        "e",
        range(q.e.iter().copied()),
        (0.76896, 25.161),
        (1e-5, 1e-3),
    );
}

/// The 2001 revision of bluntfinxyz.bin is the same bytes and 500 zero bytes
/// of padding (PROVENANCE.md); built here from the committed file, it must
/// carry that revision's recorded sha256 and read as the same grid.
#[test]
fn both_blunt_fin_xyz_revisions_give_identical_grids() {
    use sha2::{Digest, Sha256};
    let ov = Plot3dOverrides::default();
    let path = common::data_file(Dataset::BluntFin, "bluntfinxyz.bin");
    let mut bytes = std::fs::read(&path).unwrap();
    bytes.extend_from_slice(&[0u8; 500]);
    assert_eq!(
        format!("{:x}", Sha256::digest(&bytes)),
        "a927bdaf7e2c5cbff83a994ee987a10b55a0ac67d7e4042a00351fab489dc14a",
        "PROVENANCE.md's sha256 of bluntfinxyz_2001_padded.bin"
    );
    let padded = common::scratch_dir("blunt_fin_2001").join("bluntfinxyz_2001_padded.bin");
    std::fs::write(&padded, &bytes).unwrap();
    let new = plot3d::read_xyz(&path, &ov).unwrap();
    let old = plot3d::read_xyz(&padded, &ov).unwrap();
    assert_eq!(old.layout, new.layout);
    assert_eq!(old.trailing_padding, 500, "492,032 − 491,532");
    assert_eq!(old.dims, new.dims);
    assert_eq!(old.positions, new.positions);
}

#[test]
fn lox_post_iblank_planes_and_periodic_seam() {
    let ov = Plot3dOverrides::default();
    let g = plot3d::read_xyz(&common::data_file(Dataset::Post, "postxyz.bin"), &ov).unwrap();
    assert_eq!(
        g.layout,
        nasa_layout(true),
        "12 + 16n bytes: xyz with iblank"
    );
    assert_eq!(g.dims, [38, 76, 38]);
    assert_range(
        "x",
        range(g.positions.iter().map(|p| p.x)),
        (-14.987, 15.0),
        (1e-3, 1e-3),
    );
    assert_range(
        "y",
        range(g.positions.iter().map(|p| p.y)),
        (-14.997, 14.997),
        (1e-3, 1e-3),
    );
    assert_range(
        "z",
        range(g.positions.iter().map(|p| p.z)),
        (0.0, 4.8205),
        (1e-4, 1e-4),
    );

    let ib = g.iblank.as_ref().expect("Post carries iblank");
    let [ni, nj, _] = g.dims;
    let mut counts = (0, 0);
    for (n, &v) in ib.iter().enumerate() {
        let j = (n / ni) % nj;
        let on_seam = matches!(j, 0 | 74 | 75);
        assert_eq!(
            v,
            if on_seam { -1 } else { 1 },
            "iblank at node {n} (j = {j})"
        );
        if v == 1 {
            counts.0 += 1
        } else {
            counts.1 += 1
        }
    }
    assert_eq!(counts, (105_412, 4_332));
    // Plane j = 75 is plane j = 0: 75 intervals of 4.8° close the circle.
    for k in 0..g.dims[2] {
        for i in 0..ni {
            let at = |j: usize| g.positions[i + ni * (j + nj * k)];
            assert_eq!(at(75), at(0), "node ({i}, 75, {k})");
        }
    }

    let q = plot3d::read_q(&common::data_file(Dataset::Post, "postq.bin"), &ov).unwrap();
    assert_eq!(q.trailing_padding, 0, "28 + 20n bytes exactly");
    assert_eq!([q.fsmach, q.alpha, q.re, q.time], [1.0, 1.0, 1000.0, 46.0]);
    assert!(
        q.rho.iter().all(|&r| r == 1.0),
        "incompressible: rho = 1.0 everywhere"
    );
    assert_range(
        "rho u",
        range(q.rho_u.iter().copied()),
        (-0.21501, 1.3618),
        (1e-5, 1e-4),
    );
    assert_range(
        "e",
        range(q.e.iter().copied()),
        (-0.54151, 4.3958),
        (1e-5, 1e-4),
    );
}

#[test]
fn datasets_load_by_name_with_their_default_scalars() {
    let dir = common::data();
    let fin = datasets::load(Dataset::BluntFin, &dir).unwrap();
    assert_eq!(fin.name(), "Blunt Fin");
    assert_eq!(
        (fin.kind(), fin.cell_count()),
        (GridKind::Curvilinear, 37_479)
    );
    // Function 100 is ρ itself: its range is PROVENANCE's rho range.
    let (lo, hi) = fin.scalar_range();
    assert_range(
        "Blunt Fin density",
        (lo as f64, hi as f64),
        (0.1926, 4.9775),
        (1e-4, 1e-4),
    );
    assert!(fin.iblank().is_none());

    let post = datasets::load(Dataset::Post, &dir).unwrap();
    assert_eq!(
        (post.kind(), post.cell_count()),
        (GridKind::Curvilinear, 102_675)
    );
    assert!(post.scalar_name().starts_with("velocity magnitude"));
    let (lo, hi) = post.scalar_range();
    // |v| = |ρv|/ρ with ρ = 1, so it is at least the largest |ρu| component.
    assert!(
        lo >= 0.0 && hi as f64 >= 1.3618 - 1e-4,
        "velocity magnitude {lo}..{hi}"
    );
    assert_eq!(
        post.iblank()
            .map(|ib| ib.iter().filter(|&&v| v == -1).count()),
        Some(4_332)
    );

    // Another function on the same files; an unknown one is refused.
    let p = datasets::load_with_function(Dataset::Post, &dir, Some(q_functions::DENSITY)).unwrap();
    assert_eq!(p.scalar_range(), (1.0, 1.0));
    let e = datasets::load_with_function(Dataset::Post, &dir, Some(42)).unwrap_err();
    assert!(e.to_string().contains("found 42"), "{e}");

    let neghip = datasets::load(Dataset::Neghip, &dir).unwrap();
    assert_eq!(neghip.node_dims(), [64, 64, 64]);
    assert_eq!(
        (neghip.kind(), neghip.cell_count()),
        (GridKind::Rectilinear, 250_047)
    );
    assert!(datasets::load_with_function(Dataset::Neghip, &dir, Some(100)).is_err());
}

#[test]
fn neghip_is_the_inner_block_of_the_original_slc() {
    let dir = common::data();
    let grid = datasets::load(Dataset::Neghip, &dir).unwrap();
    let s = grid.scalars();
    assert_eq!(grid.scalar_range(), (0.0, 255.0));
    assert_eq!(s.iter().filter(|&&v| v != 0.0).count(), 121_586);
    let mean = s.iter().map(|&v| v as f64).sum::<f64>() / s.len() as f64;
    // PROVENANCE prints the mean to two decimals: ± half a unit of the last digit.
    assert!((mean - 18.40).abs() <= 0.005, "mean {mean}");

    let vol = slc::read_slc(&common::data_file(Dataset::Neghip, "neghip.slc")).unwrap();
    assert_eq!(vol.dims, [66, 66, 66]);
    assert_eq!(vol.spacing, [1.0, 1.0, 1.0]);
    let inner = vol.without_border(1);
    let border_sum: u64 = vol.voxels.iter().map(|&v| v as u64).sum::<u64>()
        - inner.voxels.iter().map(|&v| v as u64).sum::<u64>();
    assert_eq!(border_sum, 0, "every voxel of the one-voxel border is 0");
    let from_slc: Vec<f32> = inner.voxels.iter().map(|&v| v as f32).collect();
    assert_eq!(
        from_slc, s,
        "Neghip is the SLC volume without its border, x fastest"
    );
}

#[test]
fn missing_data_fails_loudly_naming_the_three_ways_to_provide_it() {
    let failed = std::panic::catch_unwind(|| {
        common::require_data(curvipeel::data::DataLookup::folder("/no/such/data/dir"))
    })
    .expect_err("a data folder without the files must fail the test");
    let message = failed.downcast_ref::<String>().cloned().unwrap_or_default();
    for part in [
        "test data missing",
        "/no/such/data/dir/bluntfinxyz.bin",
        "--data-dir DIR",
        "$CURVIPEEL_DATA_DIR",
        "~/.cache/curvipeel/data",
        "downloaded on first use",
    ] {
        assert!(message.contains(part), "{part:?} missing from: {message}");
    }
}

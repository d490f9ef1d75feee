//! Searches views of Neghip's geometry (63³ unit cells) for the paper's
//! §4.1 count: "It takes 184 iterations to render the neghip … for an almost
//! diagonal view". Prints the oracle's schedule for each view on an
//! azimuth × elevation grid around the default framing, orthographic and
//! perspective, at 256×256, no early termination (geometry only).
//!
//! `cargo run --release --example neghip_view_search -- AZ0 AZ1 AZSTEP EL0 EL1 ELSTEP [ZOOM]`
//! `cargo run --release --example neghip_view_search -- --write AZ EL ortho|persp [ZOOM]`
//!   writes reference/neghip_184.camera.json for that view.
use curvipeel::frame::FrameConfig;
use curvipeel::grid::synthetic;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{self, oracle, Reentry, ReferenceMode, ReferenceOptions};
use curvipeel::scene::{CameraSpec, TransferFunction};

fn spec(
    bounds: &curvipeel::grid::Bounds,
    az: f64,
    el: f64,
    parallel: bool,
    zoom: f64,
) -> CameraSpec {
    let s = CameraSpec {
        parallel_projection: parallel,
        ..CameraSpec::framing(bounds)
    };
    s.azimuth(az).elevation(el).zoom(zoom)
}

fn main() -> curvipeel::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let grid = synthetic::rectilinear(63, 63, 63);
    let mesh = PeelingMesh::new(&grid);
    let b = grid.bounds();
    let tf = TransferFunction::constant([1.0; 3], 0.0);
    let run = |s: CameraSpec| -> curvipeel::Result<oracle::Schedule> {
        let config = FrameConfig::new(256, 256, s);
        let opts = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::GlSingle);
        let f = reference::render_with(&grid, &mesh, &tf, &config, &opts)?;
        Ok(oracle::simulate(
            &f.paths,
            &oracle::OracleOptions::as_rendered(),
        ))
    };
    if args.first().map(String::as_str) == Some("--write") {
        let az: f64 = args[1].parse().unwrap();
        let el: f64 = args[2].parse().unwrap();
        let parallel = args[3] == "ortho";
        let zoom: f64 = args.get(4).map_or(1.0, |z| z.parse().unwrap());
        let s = spec(&b, az, el, parallel, zoom);
        let sched = run(s)?;
        let path = std::path::Path::new("reference/neghip_184.camera.json");
        std::fs::write(path, serde_json::to_string_pretty(&s).unwrap() + "\n").unwrap();
        println!(
            "wrote {}: iterations {} rendered {} distinct {} longest ray {}",
            path.display(),
            sched.iterations,
            sched.rendered_cells,
            sched.distinct_cells,
            sched.longest_ray
        );
        return Ok(());
    }
    let num = |i: usize, d: f64| args.get(i).map_or(d, |v| v.parse().unwrap());
    let (az0, az1, azs, el0, el1, els) = (
        num(0, 0.0),
        num(1, 90.0),
        num(2, 10.0),
        num(3, 0.0),
        num(4, 90.0),
        num(5, 10.0),
    );
    let zoom = num(6, 1.0);
    println!(
        "projection azimuth elevation zoom iterations rendered_cells distinct_cells longest_ray"
    );
    let mut az = az0;
    while az <= az1 + 1e-9 {
        let mut el = el0;
        while el <= el1 + 1e-9 {
            for parallel in [true, false] {
                let s = run(spec(&b, az, el, parallel, zoom))?;
                println!(
                    "{} {az:.2} {el:.2} {zoom} {} {} {} {}",
                    if parallel { "ortho" } else { "persp" },
                    s.iterations,
                    s.rendered_cells,
                    s.distinct_cells,
                    s.longest_ray
                );
            }
            el += els;
        }
        az += azs;
    }
    Ok(())
}

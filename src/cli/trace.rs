//! `curvipeel trace`: one frame, iteration by iteration (the library's
//! `harness::trace`); only flags here.

use super::common::{repair_set, InputArgs};
use curvipeel::frame::FrameConfig;
use curvipeel::harness::trace::{self, page, walkthrough};
use curvipeel::scene::input::{check_zoom, load_scene, parse_size, Scene, ViewInput};
use curvipeel::scene::presets::{self, PresetKind};
use curvipeel::scene::{CameraSpec, TransferFunction};
use curvipeel::{Error, Result};
use std::path::PathBuf;

/// The scene of `trace` and `view`: a dataset or grid file, or a
/// synthetic warped grid (the default), and the view.
#[derive(clap::Args)]
#[command(mut_arg("dataset", |a| a.help(
    "A named scene: bluntfin, post or neghip (the paper's data files, from the data directory), \
     deltawing (the synthetic Delta Wing stand-in) or shell (the synthetic curved shell); without \
     an input flag the scene is the synthetic grid of --grid"
)))]
pub struct SceneArgs {
    #[command(flatten)]
    input: InputArgs,
    /// A synthetic warped grid of CXxCYxCZ cells (the default, 3x3x3, when no input flag is given).
    #[arg(long, value_name = "CXxCYxCZ", conflicts_with = super::common::INPUT_GROUP)]
    grid: Option<String>,
    /// Camera JSON in VTK's terms.
    #[arg(long, value_name = "FILE")]
    camera: Option<PathBuf>,
    /// Rotate the camera about the view-up vector (degrees).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    azimuth: f64,
    /// Rotate the camera up or down about the focal point (degrees).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    elevation: f64,
    /// Zoom factor (> 1 magnifies).
    #[arg(long, default_value_t = 1.0)]
    zoom: f64,
    /// Transfer function: a ParaView colormap preset JSON.
    #[arg(long, value_name = "FILE")]
    tf: Option<PathBuf>,
    /// Image size W or WxH in pixels.
    #[arg(long, value_name = "W[xH]", default_value = "64")]
    size: String,
    #[command(flatten)]
    pub seams: super::common::SeamArgs,
    #[command(flatten)]
    gl: super::common::GlArgs,
}

#[derive(clap::Args)]
pub struct TraceArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Figure 6's rules alone, no repair: shows where and how the paper's waits deadlock.
    #[arg(long, conflicts_with = "repairs")]
    literal: bool,
    /// Which repairs run: none, default, all, or a comma-separated list (as render --repairs).
    #[arg(long, value_name = "LIST")]
    repairs: Option<String>,
    /// Record this pixel's ray in the JSON (X,Y in image coordinates, top-left origin; repeatable).
    #[arg(long = "ray", value_name = "X,Y")]
    rays: Vec<String>,
    /// Output folder: iter_NNN_{ids,depth,cells,rays,image}.png, trace.json, trace.png (animated), index.html (the page).
    #[arg(long, value_name = "DIR", default_value = "trace")]
    out: PathBuf,
    /// Instead: regenerate the worked example (a fixed scene) inside this markdown file, between its markers (docs/walkthrough.md).
    #[arg(long, value_name = "FILE.md", conflicts_with_all = ["grid", super::common::INPUT_GROUP, "camera", "tf", "literal", "repairs", "rays"])]
    walkthrough: Option<PathBuf>,
    /// Instead: regenerate the example web pages (a fixed scene) in this folder (docs).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["grid", super::common::INPUT_GROUP, "camera", "tf", "literal", "repairs", "rays", "walkthrough"])]
    example_pages: Option<PathBuf>,
}

/// Parses `CXxCYxCZ` cell counts.
fn parse_cells(s: &str) -> Result<[usize; 3]> {
    let bad = || Error::argument("--grid", "cell counts CXxCYxCZ ≥ 1, e.g. 3x3x3", s);
    let v: Vec<usize> = s
        .split(['x', 'X'])
        .map(|p| p.trim().parse::<usize>().map_err(|_| bad()))
        .collect::<Result<_>>()?;
    match v[..] {
        [x, y, z] if x >= 1 && y >= 1 && z >= 1 => Ok([x, y, z]),
        _ => Err(bad()),
    }
}

/// Parses `X,Y`.
fn parse_pixel(s: &str) -> Result<(usize, usize)> {
    let bad = || Error::argument("--ray", "a pixel X,Y (integers, top-left origin)", s);
    let (x, y) = s.split_once(',').ok_or_else(bad)?;
    Ok((
        x.trim().parse().map_err(|_| bad())?,
        y.trim().parse().map_err(|_| bad())?,
    ))
}

/// The synthetic warped grid of `--grid` with the generic preset's view.
fn synthetic_scene(args: &SceneArgs) -> Result<Scene> {
    let (width, height) = parse_size(&args.size)?;
    check_zoom(args.zoom)?;
    let cells = parse_cells(args.grid.as_deref().unwrap_or("3x3x3"))?;
    let grid = walkthrough::example_grid(cells);
    let p = presets::preset(PresetKind::Generic, &grid);
    let camera = match &args.camera {
        Some(path) => CameraSpec::load(path)?,
        None => p.camera,
    }
    .azimuth(args.azimuth)
    .elevation(args.elevation)
    .zoom(args.zoom);
    camera.validate("--camera/--azimuth/--elevation/--zoom")?;
    let transfer = match &args.tf {
        Some(path) => TransferFunction::load(path)?,
        None => p.transfer,
    };
    Ok(Scene {
        grid,
        camera,
        transfer,
        sample_distance: p.sample_distance,
        width,
        height,
    })
}

/// The scene the flags name and its frame (the preset's sample distance).
pub fn load(args: &SceneArgs) -> Result<(Scene, FrameConfig)> {
    args.gl.apply()?;
    let view = ViewInput {
        camera: args.camera.clone(),
        azimuth: args.azimuth,
        elevation: args.elevation,
        zoom: args.zoom,
        tf: args.tf.clone(),
        size: args.size.clone(),
    };
    let i = &args.input;
    let scene = if !i.0.names_an_input() {
        synthetic_scene(args)?
    } else {
        load_scene(&i.to_input(), &view)?
    };
    let mut config = FrameConfig::new(scene.width, scene.height, scene.camera);
    config.integration.sample_distance = scene.sample_distance;
    Ok((scene, config))
}

pub fn run(args: TraceArgs) -> Result<()> {
    if let Some(doc) = &args.walkthrough {
        let section = walkthrough::generate()?;
        walkthrough::update_file(doc, &section)?;
        println!("{}: worked example regenerated", doc.display());
        return Ok(());
    }
    if let Some(dir) = &args.example_pages {
        for path in page::write_example_pages(dir)? {
            println!("{}: example page regenerated", path.display());
        }
        return Ok(());
    }
    let repairs = repair_set(args.literal, args.repairs.as_deref())?;
    let chosen: Vec<(usize, usize)> = args
        .rays
        .iter()
        .map(|s| parse_pixel(s))
        .collect::<Result<_>>()?;
    let (scene, config) = load(&args.scene)?;
    let started = std::time::Instant::now();
    let seams = args.scene.seams.mode()?;
    let t = trace::trace_every_ray(
        &scene.grid,
        &config,
        &scene.transfer,
        repairs,
        &chosen,
        seams,
    )?;
    let traced_s = started.elapsed().as_secs_f64();
    let mut files = trace::images::write_trace(&t, &args.out)?;
    files.push(page::write_page(
        &t,
        &args.out,
        &page::walkthrough_href(&args.out),
    )?);
    println!(
        "{}, {}×{}, repairs {}: {} iterations, {} rendered cells; {}",
        t.grid, t.width, t.height, t.repairs, t.iterations, t.rendered_cells, t.end
    );
    if let Some(d) = &t.deadlock {
        println!(
            "the waits deadlocked at iteration {}: {} rays never finished; how they waited: {:?}; \
             {} cells still held",
            d.iteration,
            d.unfinished_rays,
            d.waits,
            d.held_cells.len()
        );
    }
    println!(
        "traced in {traced_s:.2} s; {} files in {} (trace.json, trace.png animated, index.html: {})",
        files.len(),
        args.out.display(),
        if t.every_ray.is_some() {
            "every ray's story".to_string()
        } else {
            format!(
                "the --ray rays' stories only, the image being above {} pixels",
                trace::EVERY_RAY_PIXELS
            )
        }
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_cells_and_pixels_name_their_flag() {
        assert_eq!(parse_cells("3x4x5").unwrap(), [3, 4, 5]);
        for bad in ["3x3", "0x3x3", "axbxc"] {
            assert!(parse_cells(bad).unwrap_err().to_string().contains("--grid"));
        }
        assert_eq!(parse_pixel("10, 20").unwrap(), (10, 20));
        for bad in ["10", "a,b", "-1,2"] {
            assert!(parse_pixel(bad).unwrap_err().to_string().contains("--ray"));
        }
    }
}

//! `curvipeel steps` (Figure 9), `figure4`, `figure3`, `figure10`: PNGs and
//! an index.md per output folder.
use curvipeel::grid::datasets;
use curvipeel::harness::figures::{self, save, side_by_side};
use curvipeel::harness::report::Index;
use curvipeel::harness::steps::{self, parse_at};
use curvipeel::harness::views::{view_of_dataset, ViewSetup};
use curvipeel::published::View;
use curvipeel::scene::CameraSpec;
use curvipeel::Result;
use std::path::PathBuf;

/// Flags every figure takes.
#[derive(clap::Args)]
pub struct FigureArgs {
    #[arg(long, value_name = "DIR", help = datasets::DATA_DIR_HELP)]
    pub data_dir: Option<PathBuf>,
    /// Image size of each picture.
    #[arg(long, default_value_t = 256)]
    pub size: usize,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    #[command(flatten)]
    pub seams: super::common::SeamArgs,
    #[command(flatten)]
    pub gl: super::common::GlArgs,
}

#[derive(clap::Args)]
pub struct StepsArgs {
    #[command(flatten)]
    common: FigureArgs,
    /// Dataset (Figure 9: bluntfin).
    #[arg(long, default_value = "bluntfin")]
    dataset: String,
    /// Iterations to show: numbers, fractions (0.5) or final, comma-separated.
    #[arg(long, value_name = "LIST", default_value = "1,0.25,0.5,final")]
    at: String,
}

pub fn run_steps(args: StepsArgs) -> Result<()> {
    args.common.gl.apply()?;
    let at = parse_at(&args.at)?;
    let view = view_of_dataset(&args.dataset, "--dataset")?;
    let dir = datasets::DataLookup::from_flag(args.common.data_dir.as_deref());
    let setup = ViewSetup::load(view, &dir)?.with_seams(args.common.seams.mode()?);
    let (steps, total) = steps::steps(&setup, args.common.size, &at)?;
    let mut index = Index::new(format!(
        "Figure 9: iterative peeling of {} ({total} iterations)",
        setup.label()
    ));
    index.text(
        "Left: the cells rendered in that iteration (the active list, exit faces in false colour \
         per cell); right: the image accumulated so far.",
    );
    for s in &steps {
        let f = format!("step_{:03}.png", s.iteration);
        save(&s.panel, &args.common.out.join(&f))?;
        let caption = format!(
            "iteration {} of {total}: {} active cells, {} active rays",
            s.iteration, s.active_cells, s.active_rays
        );
        println!("{caption}");
        index.image(caption, &f);
    }
    index.write(&args.common.out)?;
    Ok(())
}

#[derive(clap::Args)]
pub struct Figure4Args {
    #[command(flatten)]
    common: FigureArgs,
    /// Camera JSON (default: an oblique view of the Blunt Fin from above the
    /// plate, where the depth buffer varies; Table 1's view (a) looks
    /// straight down onto the flat top face).
    #[arg(long, value_name = "FILE")]
    camera: Option<PathBuf>,
}

/// Figure 4's default camera.
pub const FIGURE4_CAMERA: &str = include_str!("../../reference/views/figure4_bluntfin.json");

pub fn run_figure4(args: Figure4Args) -> Result<()> {
    args.common.gl.apply()?;
    let dir = datasets::DataLookup::from_flag(args.common.data_dir.as_deref());
    let mut setup = ViewSetup::load(View::A, &dir)?.with_seams(args.common.seams.mode()?);
    setup.camera = match &args.camera {
        Some(p) => CameraSpec::load(p)?,
        None => CameraSpec::parse(
            FIGURE4_CAMERA,
            std::path::Path::new("reference/views/figure4_bluntfin.json"),
        )?,
    };
    let f = figures::figure4(&setup, args.common.size)?;
    let out = &args.common.out;
    let mut index = Index::new(format!(
        "Figure 4: the passes on the hull of {}",
        setup.label()
    ));
    index.text(format!(
        "{} hull triangles, {} pixels covered. (a) line mode, (b) shaded by ID (false colour), \
         (c) shaded by data value (transfer-function colour), (d) depth buffer, brighter is closer.",
        f.triangles, f.covered_pixels
    ));
    for (name, img, caption) in [
        ("a_lines.png", &f.lines, "(a) triangles in line mode"),
        ("b_ids.png", &f.ids, "(b) shaded by ID"),
        ("c_values.png", &f.values, "(c) shaded by data value"),
        (
            "d_depth.png",
            &f.depth,
            "(d) depth buffer (brighter is closer)",
        ),
    ] {
        save(img, &out.join(name))?;
        index.image(caption, name);
    }
    save(
        &side_by_side(&[&f.lines, &f.ids, &f.values, &f.depth], 4),
        &out.join("figure4.png"),
    )?;
    index.image("Figure 4 (a)–(d)", "figure4.png");
    index.write(out)?;
    Ok(())
}

#[derive(clap::Args)]
pub struct Figure3Args {
    #[command(flatten)]
    common: FigureArgs,
    /// Camera JSON (default: a low view onto the LOX Post's post, where rays
    /// leave the grid into the post and re-enter behind it).
    #[arg(long, value_name = "FILE")]
    camera: Option<PathBuf>,
}

/// Figure 3's default camera: close and low onto the post (its axis is z
/// through the origin), so that many rays cross the post's hole.
pub const FIGURE3_CAMERA: &str = include_str!("../../reference/views/figure3_post.json");

pub fn run_figure3(args: Figure3Args) -> Result<()> {
    args.common.gl.apply()?;
    let dir = datasets::DataLookup::from_flag(args.common.data_dir.as_deref());
    let setup = ViewSetup::load(View::B, &dir)?.with_seams(args.common.seams.mode()?);
    let camera = match &args.camera {
        Some(p) => CameraSpec::load(p)?,
        None => CameraSpec::parse(
            FIGURE3_CAMERA,
            std::path::Path::new("reference/views/figure3_post.json"),
        )?,
    };
    let mut config = setup.config(args.common.size, args.common.size);
    config.camera = camera;
    let f = figures::figure3(&setup, &config)?;
    let out = &args.common.out;
    f.without.save_png(&out.join("a_without_reentry.png"))?;
    f.with.save_png(&out.join("b_with_reentry.png"))?;
    save(
        &side_by_side(&[&f.without.to_rgb8(), &f.with.to_rgb8()], 4),
        &out.join("figure3.png"),
    )?;
    let share = 100.0 * f.rays_with_reentry as f64 / f.rays.max(1) as f64;
    let line = format!(
        "{} of {} rays ({share:.1} %) re-enter the grid; {} pixels differ by more than one 8-bit level.",
        f.rays_with_reentry, f.rays, f.pixels_changed
    );
    println!("{line}");
    let mut index = Index::new(format!(
        "Figure 3: {} (a) without and (b) with re-entry",
        setup.label()
    ));
    index.text(line);
    index.image(
        "(a) re-entry not considered | (b) re-entry considered",
        "figure3.png",
    );
    index.write(out)?;
    Ok(())
}

#[derive(clap::Args)]
pub struct Figure10Args {
    #[command(flatten)]
    common: FigureArgs,
}

pub fn run_figure10(args: Figure10Args) -> Result<()> {
    args.common.gl.apply()?;
    let dir = datasets::DataLookup::from_flag(args.common.data_dir.as_deref());
    let out = &args.common.out;
    let panels = figures::figure10(&dir, args.common.size, args.common.seams.mode()?)?;
    let mut index = Index::new("Figure 10: the four views");
    for p in &panels {
        let f = format!("{}_{}.png", p.view.letter(), p.view.dataset_key());
        p.image.save_png(&out.join(&f))?;
        let caption = format!(
            "{}: {} iterations, {} rendered cells",
            p.label, p.iterations, p.rendered_cells
        );
        println!("{caption}");
        index.image(caption, &f);
    }
    let images: Vec<image::RgbImage> = panels.iter().map(|p| p.image.to_rgb8()).collect();
    let refs: Vec<&image::RgbImage> = images.iter().collect();
    save(&side_by_side(&refs, 4), &out.join("figure10.png"))?;
    index.image(
        "Figure 10 (a)–(d); (c) is the synthetic Delta Wing stand-in",
        "figure10.png",
    );
    index.write(out)?;
    Ok(())
}

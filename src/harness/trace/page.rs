//! The trace as one web page, `index.html` beside the trace's pictures:
//! a slider and ←/→ over the iterations, the five layers, play/pause, a
//! click on a pixel for its ray's story, what each iteration did in
//! Figure 6's rows with links into docs/walkthrough.md, and the state in
//! the URL's fragment (`#iteration=12&layer=rays&ray=37,33`).
//!
//! The page is one file: its data (JSON) and its pictures (PNG, as data:
//! URLs) inlined, its script and style inlined, and a Content-Security-
//! Policy that lets it request nothing (a page opened from the file system
//! cannot fetch, and a lecture room may have no network). The template is
//! `page/index.html`, `page/page.js` and `page/page.css`.
//!
//! Every ray's records are inlined when the trace recorded every ray
//! (`trace_every_ray`, images up to [`super::EVERY_RAY_PIXELS`] pixels): one
//! row of 11 numbers per ray and iteration up to the one it finished in,
//! some 45 bytes each. Above that only the chosen rays are, and the page
//! says so.

use super::{RayEvent, RayRecord, Trace, TracedRay, EVERY_RAY_PIXELS};
use crate::error::{Error, Result};
use crate::peel::RepairKind;
use crate::preprocess::seams::SeamMode;
use image::RgbImage;
use serde::Serialize;
use std::path::{Component, Path, PathBuf};

const TEMPLATE: &str = include_str!("page/index.html");
const SCRIPT: &str = include_str!("page/page.js");
const STYLE: &str = include_str!("page/page.css");

/// The repairs by the index a record's repair column holds: the table's
/// (`peel::repairs`), so every repair has its name and label on the page.
const REPAIRS: &[RepairKind] = RepairKind::ALL;

/// The picture's zoom: the largest integer that keeps it within 512 pixels
/// (64² at 8, 256² at 2), at least 1.
pub fn zoom(width: usize, height: usize) -> usize {
    (512 / width.max(height).max(1)).max(1)
}

#[derive(Serialize)]
struct PageData<'a> {
    grid: &'a str,
    width: usize,
    height: usize,
    repairs: &'a str,
    iterations: usize,
    rendered_cells: usize,
    end: &'a str,
    walkthrough: &'a str,
    zoom: usize,
    events: Vec<&'static str>,
    legend: &'a [(&'static str, [u8; 3])],
    repair_names: Vec<&'static str>,
    repair_labels: Vec<&'static str>,
    chosen: Vec<[usize; 2]>,
    every_ray: bool,
    every_ray_pixels: usize,
    sizes: Sizes,
    frames: Vec<Frame<'a>>,
    rays: Vec<PageRay>,
    deadlock: Option<PageDeadlock<'a>>,
}

#[derive(Serialize)]
struct Sizes {
    rays: usize,
    records: usize,
    /// The rays' share of the page's data, kB.
    data_kb: usize,
}

#[derive(Serialize)]
struct Frame<'a> {
    counters: &'a super::IterationCounters,
    /// Per layer, the picture as a data: URL.
    images: std::collections::BTreeMap<&'static str, String>,
}

#[derive(Serialize)]
struct PageRay {
    x: usize,
    y: usize,
    /// Rows of `record_row`.
    r: Vec<[serde_json::Value; 11]>,
}

#[derive(Serialize)]
struct PageDeadlock<'a> {
    iteration: usize,
    unfinished_rays: usize,
    waits: &'a std::collections::BTreeMap<&'static str, usize>,
    held_cells: &'a [(u32, usize)],
    /// x, y, x, y, …
    held_pixels: Vec<usize>,
    deadlocked: &'a [(usize, usize)],
}

/// A number rounded to `decimals`, as the page shows it.
fn rounded(v: f64, decimals: i32) -> serde_json::Value {
    let s = 10f64.powi(decimals);
    serde_json::json!((v * s).round() / s)
}

/// One record as the page's row: iteration, event (index into `events`),
/// cell before, cell after, sees cell, waits for (−1: none), repair (index
/// into `repair_names`, −1: none), distance, exit depth, opacity (rounded
/// as shown), segments.
fn record_row(r: &RayRecord) -> [serde_json::Value; 11] {
    let cell = |c: Option<u32>| serde_json::json!(c.map_or(-1, i64::from));
    let event = RayEvent::ALL.iter().position(|&e| e == r.event);
    let repair = r
        .repair
        .and_then(|name| REPAIRS.iter().position(|k| k.name() == name))
        .map_or(-1, |k| k as i64);
    [
        serde_json::json!(r.iteration),
        serde_json::json!(event),
        cell(r.cell_before),
        cell(r.cell_after),
        cell(r.sees_cell),
        cell(r.waits_for),
        serde_json::json!(repair),
        rounded(r.distance, 3),
        rounded(f64::from(r.depth), 4),
        rounded(r.opacity, 3),
        serde_json::json!(r.segments),
    ]
}

fn page_ray(ray: &TracedRay) -> PageRay {
    PageRay {
        x: ray.x,
        y: ray.y,
        r: ray
            .records
            .iter()
            .filter(|r| r.event != RayEvent::Finished)
            .map(record_row)
            .collect(),
    }
}

/// A picture as a PNG data: URL.
fn data_url(img: &RgbImage) -> Result<String> {
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png)
        .map_err(|e| Error::Other(format!("cannot encode a page picture as PNG: {e}")))?;
    Ok(format!(
        "data:image/png;base64,{}",
        base64::encode(png.into_inner())
    ))
}

fn to_json<T: Serialize>(value: &T) -> Result<String> {
    serde_json::to_string(value)
        .map_err(|e| Error::Other(format!("cannot serialise the page's data: {e}")))
}

/// The page of `trace`, its links into the walkthrough going to
/// `walkthrough` (a URL relative to the page).
pub fn html(trace: &Trace, walkthrough: &str) -> Result<String> {
    let frames = trace
        .images
        .iter()
        .zip(&trace.counters)
        .map(|(img, counters)| {
            let mut images = std::collections::BTreeMap::new();
            for (name, picture) in [
                ("image", &img.image),
                ("ids", &img.ids),
                ("depth", &img.depth),
                ("rays", &img.rays),
                ("cells", &img.cells),
            ] {
                images.insert(name, data_url(picture)?);
            }
            Ok(Frame { counters, images })
        })
        .collect::<Result<Vec<_>>>()?;
    let rays: Vec<PageRay> = trace
        .every_ray
        .as_deref()
        .unwrap_or(&trace.rays)
        .iter()
        .map(page_ray)
        .collect();
    let records = rays.iter().map(|r| r.r.len()).sum();
    let data_kb = to_json(&rays)?.len().div_ceil(1000);
    let data = PageData {
        grid: &trace.grid,
        width: trace.width,
        height: trace.height,
        repairs: &trace.repairs,
        iterations: trace.iterations,
        rendered_cells: trace.rendered_cells,
        end: &trace.end,
        walkthrough,
        zoom: zoom(trace.width, trace.height),
        events: RayEvent::ALL.iter().map(|e| e.name()).collect(),
        legend: &trace.legend,
        repair_names: REPAIRS.iter().map(|k| k.name()).collect(),
        repair_labels: REPAIRS.iter().map(|k| k.label()).collect(),
        chosen: trace.rays.iter().map(|r| [r.x, r.y]).collect(),
        every_ray: trace.every_ray.is_some(),
        every_ray_pixels: EVERY_RAY_PIXELS,
        sizes: Sizes {
            rays: rays.len(),
            records,
            data_kb,
        },
        frames,
        rays,
        deadlock: trace.deadlock.as_ref().map(|d| PageDeadlock {
            iteration: d.iteration,
            unfinished_rays: d.unfinished_rays,
            waits: &d.waits,
            held_cells: &d.held_cells,
            held_pixels: d
                .held_cell_pixels
                .iter()
                .flat_map(|&(x, y)| [x, y])
                .collect(),
            deadlocked: &d.deadlocked_rays,
        }),
    };
    // Inside <script>, "</" would end the block.
    let json = to_json(&data)?.replace("</", "<\\/");
    let title = format!(
        "curvipeel trace: {}, {}×{}, repairs {}",
        trace.grid, trace.width, trace.height, trace.repairs
    );
    Ok(TEMPLATE
        .replace("{{STYLE}}", STYLE.trim_end())
        .replace("{{SCRIPT}}", SCRIPT.trim_end())
        .replace("{{TITLE}}", &escape_html(&title))
        .replace("{{DATA}}", &json))
}

/// The example pages of docs/: the walkthrough's scene and rays, with the
/// default repairs and with the paper's rules alone.
pub const EXAMPLE_PAGES: [&str; 2] = ["trace-page.html", "trace-page-literal.html"];

/// The command that regenerates them (for error messages).
pub const EXAMPLE_COMMAND: &str = "cargo run --release -- trace --example-pages docs";

/// The example pages (names as [`EXAMPLE_PAGES`]), linking to a
/// walkthrough.md beside them. Deterministic: no timings, no paths.
pub fn example_pages() -> Result<[(&'static str, String); 2]> {
    let (grid, config, tf) = super::walkthrough::example();
    let rays = &super::walkthrough::RAYS;
    let repaired =
        super::trace_every_ray(&grid, &config, &tf, Default::default(), rays, SeamMode::On)?;
    let literal = super::trace_every_ray(
        &grid,
        &config,
        &tf,
        crate::peel::RepairSet::NONE,
        rays,
        SeamMode::On,
    )?;
    Ok([
        (EXAMPLE_PAGES[0], html(&repaired, "walkthrough.md")?),
        (EXAMPLE_PAGES[1], html(&literal, "walkthrough.md")?),
    ])
}

/// Writes the example pages into `dir`; returns their paths.
pub fn write_example_pages(dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    example_pages()?
        .into_iter()
        .map(|(name, text)| {
            let path = dir.join(name);
            std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
            Ok(path)
        })
        .collect()
}

/// `text` safe inside HTML.
fn escape_html(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Writes `dir/index.html`; returns its path.
pub fn write_page(trace: &Trace, dir: &Path, walkthrough: &str) -> Result<PathBuf> {
    let path = dir.join("index.html");
    std::fs::write(&path, html(trace, walkthrough)?).map_err(|e| Error::io(&path, e))?;
    Ok(path)
}

/// The link from a page in `dir` to this crate's docs/walkthrough.md:
/// relative when both are on one file system tree, else a file: URL.
pub fn walkthrough_href(dir: &Path) -> String {
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/walkthrough.md");
    let (Ok(dir), Ok(doc)) = (dir.canonicalize(), doc.canonicalize()) else {
        return format!("file://{}", doc.display());
    };
    relative(&dir, &doc)
        .map(|p| p.to_string_lossy().replace('\\', "/"))
        .unwrap_or_else(|| format!("file://{}", doc.display()))
}

/// `to` relative to the directory `from` (both absolute).
fn relative(from: &Path, to: &Path) -> Option<PathBuf> {
    let from: Vec<Component> = from.components().collect();
    let to: Vec<Component> = to.components().collect();
    if from.first() != to.first() {
        return None;
    }
    let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in common..from.len() {
        out.push("..");
    }
    for c in &to[common..] {
        out.push(c);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoom_is_an_integer_that_fits_512_pixels() {
        assert_eq!(zoom(64, 64), 8);
        assert_eq!(zoom(256, 200), 2);
        assert_eq!(zoom(1024, 1024), 1);
    }

    #[test]
    fn relative_links_climb_to_the_common_folder() {
        assert_eq!(
            relative(Path::new("/a/b/out"), Path::new("/a/docs/walkthrough.md")).unwrap(),
            PathBuf::from("../../docs/walkthrough.md")
        );
        assert_eq!(
            relative(Path::new("/a/docs"), Path::new("/a/docs/walkthrough.md")).unwrap(),
            PathBuf::from("walkthrough.md")
        );
    }

    #[test]
    fn records_become_rows_with_minus_one_for_none() {
        let r = RayRecord {
            iteration: 3,
            event: RayEvent::Repaired,
            cell_before: Some(7),
            cell_after: None,
            sees_cell: Some(8),
            waits_for: None,
            repair: Some("cpu-step"),
            distance: 1.23456,
            depth: 0.5,
            opacity: 0.0004,
            segments: 2,
        };
        let row = serde_json::to_string(&record_row(&r)).unwrap();
        assert_eq!(row, "[3,11,7,-1,8,-1,2,1.235,0.5,0.0,2]");
    }
}

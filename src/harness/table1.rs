//! §4, Table 1 ("statistics per view", 256×256): each row rendered with the
//! parallel peeling renderer from the reference files (`harness::views`),
//! set beside the paper's published row, plus the row's error against the
//! exact CPU reference (`reference::render` in `ReferenceMode::Exact`:
//! no sampling error) measured with `metrics::compare` (RGBA, [0, 1]).
//!
//! Row (c) is rendered on the synthetic Delta Wing stand-in; its dataset
//! column, and a note under the table, say so.

use super::check::{CheckLine, Recorded};
use super::report::Table;
use super::views::ViewSetup;
use crate::data::DataLookup;
use crate::error::Result;
use crate::frame::FrameConfig;
use crate::frame::{FrameStats, Image};
use crate::metrics;
use crate::peel::PeelingRenderer;
use crate::preprocess::seams::SeamMode;
use crate::preprocess::PeelingMesh;
use crate::published::{self, View};
use crate::reference::{self, Reentry, ReferenceMode, ReferenceOptions};
use std::time::Instant;

/// Table 1's image size.
pub const SIZE: usize = 256;

/// One measured row.
#[derive(Clone, Debug)]
pub struct Table1Measurement {
    pub view: View,
    pub label: String,
    pub stats: FrameStats,
    pub image: Image,
    /// RGBA error of the GL frame against the exact reference.
    pub error_rmse: f64,
    pub error_max: f64,
    pub reference_s: f64,
    /// The seam mode of the row (`table1` adds rows with the seam off under
    /// the rows whose fitted view needs it, reference/views/fitted.json).
    pub seams: SeamMode,
    /// With the seam off: rays whose integrated run ends at the seam (the
    /// exact reference traced on the same mesh).
    pub seam_rays: Option<usize>,
    /// The GL driver that drew the row.
    pub gl: Option<crate::gl::GlInfo>,
}

/// Renders one row at `size`² (GL, then the exact reference). The error is
/// always against the reference with the seam joined (the data's grid is
/// periodic): with the seam off it is the cost of leaving it open.
pub fn measure(setup: &ViewSetup, size: usize) -> Result<Table1Measurement> {
    let config = setup.config(size, size);
    let mesh = setup.mesh();
    // The exact reference first: the GL renderer takes the mesh over.
    let start = Instant::now();
    let exact = reference::render(
        &setup.grid,
        &PeelingMesh::with_seams(&setup.grid),
        &setup.transfer,
        &config,
        ReferenceMode::Exact,
    )?;
    let reference_s = start.elapsed().as_secs_f64();
    let seam_rays = match setup.seams {
        SeamMode::On => None,
        SeamMode::Off => Some(seam_ray_count(setup, &mesh, &config)?),
    };
    let mut renderer = PeelingRenderer::new(&setup.grid, mesh)?;
    let gl = Some(renderer.gl_info().clone());
    let (image, stats) = renderer.render(&config, &setup.transfer)?;
    let e = metrics::compare(&image, &exact.image)?;
    Ok(Table1Measurement {
        view: setup.view,
        label: setup.label(),
        stats,
        image,
        error_rmse: e.rgba.rmse,
        error_max: e.rgba.max_abs,
        reference_s,
        seams: setup.seams,
        seam_rays,
        gl,
    })
}

/// Rays of `config` whose integrated run ends at an unjoined seam face of
/// `mesh`, from the exact reference's paths with the GL's one re-entry.
pub fn seam_ray_count(
    setup: &ViewSetup,
    mesh: &PeelingMesh,
    config: &FrameConfig,
) -> Result<usize> {
    let options = ReferenceOptions::new(ReferenceMode::Exact).with_reentry(Reentry::GlSingle);
    let frame = reference::render_with(&setup.grid, mesh, &setup.transfer, config, &options)?;
    Ok(frame
        .paths
        .iter()
        .flatten()
        .filter(|p| reference::ends_at_open_seam(p, mesh))
        .count())
}

/// The rows with the seam off that `fitted.json` records (`seams: off`,
/// the reference/tf opacity), for those of `views` measured: each on its
/// recorded view, the view that meets the published pair where one does,
/// else the closest plausible one (its label says which).
pub fn seams_off_rows(
    views: &[View],
    data: &DataLookup,
    size: usize,
) -> Result<Vec<Table1Measurement>> {
    let mut rows = Vec::new();
    for f in super::fitted::fitted()? {
        let view = View::parse(&f.view)?;
        if f.seams != SeamMode::Off || f.opacity != 1.0 || !views.contains(&view) {
            continue;
        }
        let mut setup = ViewSetup::load(view, data)?.with_seams(SeamMode::Off);
        setup.camera = f.params().camera(&setup.grid.bounds());
        let mut m = measure(&setup, size)?;
        let verdict = match f.verdict {
            super::fitted::Verdict::Fitted => "fitted",
            super::fitted::Verdict::Closest => "closest",
        };
        m.label = format!(
            "{}, seams off, {verdict} view {} ({} reading)",
            m.label,
            f.params().label(),
            f.reading.replace('_', " ")
        );
        rows.push(m);
    }
    Ok(rows)
}

/// Puts each of [`seams_off_rows`] under the last row of its view in
/// `rows`, as `table1` prints them (with the seams on only: off, every
/// row already is).
pub fn insert_seams_off_rows(
    rows: &mut Vec<Table1Measurement>,
    views: &[View],
    data: &DataLookup,
    size: usize,
) -> Result<()> {
    for m in seams_off_rows(views, data, size)? {
        let at = rows
            .iter()
            .rposition(|r| r.view == m.view)
            .map_or(rows.len(), |i| i + 1);
        rows.insert(at, m);
    }
    Ok(())
}

/// `table1 --check`: the lines of each row measured with the seams on (the
/// recorded views) against `recorded`, the published row beside.
pub fn check_rows(recorded: &Recorded, rows: &[Table1Measurement]) -> Result<Vec<CheckLine>> {
    let paper = published::table1()?;
    let mut lines = Vec::new();
    for m in rows.iter().filter(|m| m.seams == SeamMode::On) {
        let p = paper.row(m.view)?;
        lines.extend(recorded.check(
            m.view.letter(),
            m.stats.peel.iterations,
            m.stats.peel.rendered_cells,
            Some((p.iterations, p.rendered_cells)),
        )?);
    }
    Ok(lines)
}

/// The columns of the table (CSV header), in order.
pub const COLUMNS: [&str; 20] = [
    "view",
    "dataset",
    "time_s",
    "gl_s",
    "gl_percent",
    "cpu_s",
    "cpu_percent",
    "rendered_cells",
    "iterations",
    "sample_distance",
    "memory_mb",
    "error_rmse",
    "error_max",
    "reference_s",
    "paper_time_s",
    "paper_gpu_s",
    "paper_cpu_s",
    "paper_rendered_cells",
    "paper_iterations",
    "paper_memory_mb",
];

/// Measured rows beside the published ones.
pub fn table(rows: &[Table1Measurement]) -> Result<Table> {
    let paper = published::table1()?;
    let mut t = Table::new(
        format!("Table 1: statistics per view, {SIZE}×{SIZE} (measured | paper_*)"),
        COLUMNS,
    );
    for m in rows {
        let p = paper.row(m.view)?;
        let s = &m.stats;
        t.push_row([
            match m.seams {
                SeamMode::On => m.view.letter().to_string(),
                SeamMode::Off => format!("{} (seams off)", m.view.letter()),
            },
            m.label.clone(),
            format!("{:.3}", s.total_s),
            format!("{:.3}", s.gl_s),
            format!("{:.1}", s.gl_percent),
            format!("{:.3}", s.cpu_s),
            format!("{:.1}", s.cpu_percent),
            s.peel.rendered_cells.to_string(),
            s.peel.iterations.to_string(),
            s.sample_distance.to_string(),
            format!("{:.2}", s.memory_mb),
            format!("{:.3e}", m.error_rmse),
            format!("{:.3e}", m.error_max),
            format!("{:.2}", m.reference_s),
            p.time_s.to_string(),
            p.gpu_s.to_string(),
            p.cpu_s.to_string(),
            p.rendered_cells.to_string(),
            p.iterations.to_string(),
            p.memory_mb.to_string(),
        ])?;
    }
    let mut t = t
        .with_timing_columns(&[
            "time_s",
            "gl_s",
            "gl_percent",
            "cpu_s",
            "cpu_percent",
            "reference_s",
        ])?
        .with_note(format!(
            "Measured on {} ({} CPU cores); paper_* columns: GeForce4 4200 Go \
             (reference/table1_published.json). error_*: RGBA of the GL frame against the exact CPU \
             reference (no sampling error), values in [0, 1]. Cameras and transfer functions: \
             reference/views, reference/tf (the paper publishes none).",
            rows.iter()
                .find_map(|m| m.gl.as_ref())
                .map_or("the GL".to_string(), |gl| format!("{}, {}", gl.renderer, gl.version)),
            crate::thread_pools::cores()
        ));
    if rows.iter().any(|m| m.view.is_stand_in()) {
        t = t.with_note(
            "Row (c) is rendered on a SYNTHETIC STAND-IN of the Delta Wing (same node counts, \
             56×54×70; built in code, grid::deltawing): the real dataset could not be obtained, and \
             its numbers say nothing about the paper's.",
        );
    }
    for m in rows {
        if let Some(n) = m.seam_rays {
            t = t.with_note(format!(
                "Row ({}) with the seams off (the periodic seam's faces on the hull, as the paper's \
                 §3.1 hull has them): {n} rays end at the seam; error_* is against the exact \
                 reference with the seam joined.",
                m.view.letter()
            ));
        }
    }
    // What fit-view found for the row's published pair (reference/views/fitted.json).
    let mut noted: Vec<View> = Vec::new();
    for m in rows {
        if noted.contains(&m.view) {
            continue;
        }
        noted.push(m.view);
        for f in super::fitted::fitted_views(m.view)? {
            t = t.with_note(format!("View ({}), fit-view: {}", m.view.letter(), f.note));
        }
    }
    Ok(t)
}

/// `table1 --json`: the table with every count of every row (the frame's
/// `--stats` keys under `stats`), the published row beside it under
/// `paper`, the GL driver, and the check lines of `--check` where given.
pub fn to_json(
    rows: &[Table1Measurement],
    size: usize,
    checks: &[super::check::CheckLine],
) -> Result<serde_json::Value> {
    let paper = published::table1()?;
    let mut out = Vec::new();
    for m in rows {
        let row = match m.seams {
            SeamMode::On => m.view.letter().to_string(),
            SeamMode::Off => format!("{} (seams off)", m.view.letter()),
        };
        let label = format!("({})", m.view.letter());
        out.push(serde_json::json!({
            "view": m.view.letter(),
            "row": row,
            "label": m.label,
            "seams": match m.seams { SeamMode::On => "on", SeamMode::Off => "off" },
            "seam_rays": m.seam_rays,
            "error_rmse": m.error_rmse,
            "error_max": m.error_max,
            "reference_s": m.reference_s,
            "stats": m.stats,
            "paper": paper.row(m.view)?,
            "check": match m.seams {
                SeamMode::On => checks.iter().filter(|c| c.row == label).collect::<Vec<_>>(),
                SeamMode::Off => Vec::new(),
            },
        }));
    }
    Ok(serde_json::json!({
        "table": "Table 1: statistics per view",
        "size": size,
        "curvipeel": {
            "version": crate::render::record::VERSION,
            "commit": crate::render::record::COMMIT,
        },
        "gl": rows.iter().find_map(|m| m.gl.clone()),
        "rows": out,
        "checked": !checks.is_empty(),
        "within_bounds": checks.iter().all(|c| c.within),
    }))
}

/// Measures every view of `views` at `size`², the data through `data`.
pub fn measure_all(
    views: &[View],
    data: &DataLookup,
    size: usize,
) -> Result<Vec<Table1Measurement>> {
    views
        .iter()
        .map(|&v| measure(&ViewSetup::load(v, data)?, size))
        .collect()
}

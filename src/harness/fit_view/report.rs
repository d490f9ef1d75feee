//! What `fit-view` reports after the search, as Markdown text (each
//! function returns its section with the blank lines around it, so the
//! command only prints): per [`CellReading`] the views that meet the pair
//! and the closest ones; how the closest views move with the transfer
//! function's opacity; what else the paper's "# Rendered cells" could count
//! on them; the GL loop against the oracle; and every view tried as CSV.

use super::{
    scale_opacity, CellReading, FitReport, FitScene, Target, Tried, ViewCounts, ViewParams,
};
use crate::error::Result;
use crate::frame::FrameStats;
use crate::preprocess::seams::SeamMode;
use crate::scene::TransferFunction;

/// The section of one reading: how many views meet both counts, then the
/// matches, the closest plausible views and the closest views, `top` of each.
pub fn reading_section(report: &FitReport, r: CellReading, top: usize) -> String {
    let matches = report.matches(r);
    let plausible = matches.iter().filter(|t| t.plausible).count();
    let target = &report.target;
    let mut text = format!(
        "## rendered cells read as {}\n\nviews meeting both counts: {} ({plausible} of them \
         plausible)\n",
        r.describe(),
        matches.len()
    );
    text += &views_table("matches", &matches, top, target, r);
    text += &views_table(
        "closest plausible views",
        &report.closest(top, true, r),
        top,
        target,
        r,
    );
    text += &views_table(
        "closest views (any)",
        &report.closest(top, false, r),
        top,
        target,
        r,
    );
    text + "\n"
}

/// The first `top` of `rows` with their counts read as `r`, their errors
/// against `target` and their angles, under `title`.
pub fn views_table(
    title: &str,
    rows: &[Tried],
    top: usize,
    target: &Target,
    r: CellReading,
) -> String {
    let mut text = format!("\n{title}\n\n");
    if rows.is_empty() {
        return text + "(none)\n";
    }
    text +=
        "| view | iterations | rendered cells | Δ iterations | Δ cells | distance | distinct | \
             coverage | axis ° | diagonal ° | plausible |\n";
    text += "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for t in rows.iter().take(top) {
        let c = &t.counts;
        text += &format!(
            "| {} | {} | {} | {:+} | {:+.1} % | {:.3} | {} | {:.0} %{} | {:.1} | {:.1} | {} |\n",
            t.view.label(),
            c.iterations,
            r.cells(c),
            c.iterations as i64 - target.iterations as i64,
            100.0 * target.cells_error(c, r),
            t.distance(r),
            c.distinct_cells,
            100.0 * c.coverage,
            if c.cropped { " cropped" } else { "" },
            t.view.axis_angle(),
            t.view.diagonal_angle(),
            if t.plausible { "yes" } else { "no" }
        );
    }
    text
}

/// The views the closing tables look at: under each reading, the closest
/// plausible view and the closest view of all, each once.
pub fn probes(report: &FitReport) -> Vec<ViewParams> {
    let mut probes: Vec<ViewParams> = Vec::new();
    for r in CellReading::ALL {
        for plausible_only in [true, false] {
            for t in report.closest(1, plausible_only, r) {
                if !probes.contains(&t.view) {
                    probes.push(t.view);
                }
            }
        }
    }
    probes
}

/// The tried view `view` of `report` (the probes and the GL check's views
/// all come from it).
fn tried<'a>(report: &'a FitReport, view: &ViewParams) -> &'a Tried {
    report
        .tried
        .iter()
        .find(|t| t.view == *view)
        .expect("a tried view")
}

/// One probe re-counted with the opacity scaled by `factor`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensitivityRow {
    pub view: ViewParams,
    pub factor: f64,
    pub counts: ViewCounts,
}

/// How the result moves with the transfer function: each of `probes`
/// re-counted by the oracle with `file_transfer`'s opacity × each of
/// `factors` (0: transparent, no early termination).
pub fn sensitivity(
    scene: &FitScene,
    file_transfer: &TransferFunction,
    probes: &[ViewParams],
    factors: &[f64],
) -> Result<Vec<SensitivityRow>> {
    let mut rows = Vec::new();
    for view in probes {
        for &factor in factors {
            let transfer = scale_opacity(file_transfer, factor);
            let counts = FitScene {
                transfer: &transfer,
                ..*scene
            }
            .evaluate(view)?;
            rows.push(SensitivityRow {
                view: *view,
                factor,
                counts,
            });
        }
    }
    Ok(rows)
}

/// The [`sensitivity`] rows against `target`, both readings.
pub fn sensitivity_table(rows: &[SensitivityRow], target: &Target) -> String {
    let mut text = String::from(
        "\ntransfer-function sensitivity (the file's opacity × factor; 0 = transparent, no early \
         termination)\n\n",
    );
    text +=
        "| view | factor | iterations | rendered cells (loop) | vs paper | with entry passes | vs \
             paper | terminated rays |\n";
    text += "|---|---|---|---|---|---|---|---|\n";
    for row in rows {
        let c = &row.counts;
        text += &format!(
            "| {} | {} | {} | {} | {:+.1} % | {} | {:+.1} % | {} |\n",
            row.view.label(),
            row.factor,
            c.iterations,
            c.rendered_cells,
            100.0 * target.cells_error(c, CellReading::Loop),
            CellReading::WithEntryPasses.cells(c),
            100.0 * target.cells_error(c, CellReading::WithEntryPasses),
            c.terminated_rays
        );
    }
    text
}

/// The ways the paper's "# Rendered cells" could have been counted, each
/// from the same oracle run: (what it counts, the number).
pub fn count_readings(c: &ViewCounts) -> [(&'static str, usize); 5] {
    [
        (
            "active cells summed over the loop's iterations (this project's count)",
            c.rendered_cells,
        ),
        (
            "the same plus the entry passes' render lists (outer cells, Figure 6 rows 3 and 9)",
            CellReading::WithEntryPasses.cells(c),
        ),
        (
            "the loop without its first iteration (the entry cells)",
            c.rendered_cells - c.first_iteration_cells,
        ),
        ("distinct cells drawn", c.distinct_cells),
        ("ray–cell crossings integrated", c.crossings),
    ]
}

/// One reading of "rendered cells" on one probe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReadingRow {
    pub view: ViewParams,
    /// What it counts ([`count_readings`]).
    pub what: &'static str,
    pub cells: usize,
}

/// Every [`count_readings`] of each of `probes`, from the search's own
/// oracle runs (the searched transfer function).
pub fn readings(report: &FitReport, probes: &[ViewParams]) -> Vec<ReadingRow> {
    probes
        .iter()
        .flat_map(|view| {
            count_readings(&tried(report, view).counts).map(|(what, cells)| ReadingRow {
                view: *view,
                what,
                cells,
            })
        })
        .collect()
}

/// The [`readings`] rows against `target`, headed by `scene`'s outer cells.
pub fn readings_table(rows: &[ReadingRow], scene: &FitScene, target: &Target) -> String {
    let mut text = format!(
        "\nreadings of \"rendered cells\" with the searched transfer function ({} outer cells; \
         paper {})\n\n",
        scene.mesh.lattice.outer_cell_count(),
        target.rendered_cells
    );
    text += "| view | count | cells | vs paper |\n";
    text += "|---|---|---|---|\n";
    for row in rows {
        text += &format!(
            "| {} | {} | {} | {:+.1} % |\n",
            row.view.label(),
            row.what,
            row.cells,
            100.0 * (row.cells as f64 / target.rendered_cells as f64 - 1.0)
        );
    }
    text
}

/// The views the GL check renders: the probes, then the plausible matches
/// under each reading, at most `top` of those.
pub fn gl_check_views(report: &FitReport, probes: &[ViewParams], top: usize) -> Vec<ViewParams> {
    let mut views: Vec<ViewParams> = probes.to_vec();
    for r in CellReading::ALL {
        for t in report.matches(r).iter().filter(|t| t.plausible) {
            if !views.contains(&t.view) && views.len() < top + probes.len() {
                views.push(t.view);
            }
        }
    }
    views
}

/// One view drawn by the GL loop beside the oracle's count of it.
#[derive(Clone, Debug)]
pub struct GlCheckRow {
    pub view: ViewParams,
    pub gl: FrameStats,
    pub oracle: ViewCounts,
}

/// The GL loop on `views` ([`super::gl_counts`]) beside the search's oracle
/// counts of them.
pub fn gl_check(
    scene: &FitScene,
    report: &FitReport,
    views: &[ViewParams],
) -> Result<Vec<GlCheckRow>> {
    let stats = super::gl_counts(scene, views)?;
    Ok(views
        .iter()
        .zip(stats)
        .map(|(view, gl)| GlCheckRow {
            view: *view,
            gl,
            oracle: tried(report, view).counts,
        })
        .collect())
}

/// The [`gl_check`] rows: iterations and rendered cells, GL beside oracle.
pub fn gl_check_table(rows: &[GlCheckRow]) -> String {
    let mut text = String::from("\nGL loop against the oracle\n\n");
    text += "| view | GL iterations | oracle | GL rendered cells | oracle |\n";
    text += "|---|---|---|---|---|\n";
    for row in rows {
        text += &format!(
            "| {} | {} | {} | {} | {} |\n",
            row.view.label(),
            row.gl.peel.iterations,
            row.oracle.iterations,
            row.gl.peel.rendered_cells,
            row.oracle.rendered_cells
        );
    }
    text
}

/// The searches of each seam mode side by side (`fit-view --seams both`):
/// per reading, how many views meet the pair and the closest plausible view,
/// with the rays that end at the unjoined seam there.
pub fn seams_side_by_side(results: &[(SeamMode, FitReport)]) -> String {
    let mut text = String::from("\n## seams on and off side by side\n\n");
    text +=
        "| reading | seams | views meeting (plausible) | closest plausible view | iterations | \
             rendered cells | Δ cells | distance | rays ending at the seam |\n";
    text += "|---|---|---|---|---|---|---|---|---|\n";
    for r in CellReading::ALL {
        for (mode, report) in results {
            let matches = report.matches(r);
            let plausible = matches.iter().filter(|t| t.plausible).count();
            let closest = report.closest(1, true, r);
            let (label, cells) = match closest.first() {
                Some(t) => (
                    t.view.label(),
                    format!(
                        "{} | {} | {:+.1} % | {:.3} | {}",
                        t.counts.iterations,
                        r.cells(&t.counts),
                        100.0 * report.target.cells_error(&t.counts, r),
                        t.distance(r),
                        t.counts.seam_rays
                    ),
                ),
                None => (
                    "(no plausible view)".to_string(),
                    "— | — | — | — | —".to_string(),
                ),
            };
            text += &format!(
                "| {} | {mode} | {} ({plausible}) | {label} | {cells} |\n",
                match r {
                    CellReading::Loop => "loop",
                    CellReading::WithEntryPasses => "with entry passes",
                },
                matches.len()
            );
        }
    }
    text
}

/// Every view tried, in the order tried, one CSV line each: the view, the
/// oracle's counts, the angles, and the distance and verdict per reading.
pub fn tried_csv(report: &FitReport) -> String {
    let mut text = String::from(
        "azimuth,elevation,zoom,parallel,iterations,rendered_cells,distinct_cells,\
         first_iteration_cells,crossings,longest_ray,terminated_rays,coverage,cropped,\
         axis_angle,diagonal_angle,outer_cells,distance_loop,meets_loop,\
         distance_with_entry_passes,meets_with_entry_passes,plausible\n",
    );
    for t in &report.tried {
        let (v, c) = (&t.view, &t.counts);
        text += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{:.4},{},{:.2},{:.2},{},{:.4},{},{:.4},{},{}\n",
            v.azimuth,
            v.elevation,
            v.zoom,
            v.parallel,
            c.iterations,
            c.rendered_cells,
            c.distinct_cells,
            c.first_iteration_cells,
            c.crossings,
            c.longest_ray,
            c.terminated_rays,
            c.coverage,
            c.cropped,
            v.axis_angle(),
            v.diagonal_angle(),
            c.outer_cells,
            t.distance(CellReading::Loop),
            t.meets(CellReading::Loop),
            t.distance(CellReading::WithEntryPasses),
            t.meets(CellReading::WithEntryPasses),
            t.plausible
        );
    }
    text
}

#[cfg(test)]
mod tests {
    use super::super::tests::{box_scene, fit_box, transparent_box};
    use super::*;

    /// On the box of `fit_finds_the_straight_view_of_a_box` the straight
    /// view is exact, so it is the first probe; its readings are closed
    /// forms: 96 cells in the loop, + 2 × 80 outer cells = 256, − the 16
    /// entry cells of the top layer = 80, 96 distinct; every ray straight
    /// down crosses the 6 layers, so crossings = 6 × the covered pixels.
    #[test]
    fn readings_of_the_straight_view_of_a_box() {
        let (grid, mesh, tf) = transparent_box();
        let scene = box_scene(&grid, &mesh, &tf);
        let report = fit_box(&scene);
        let probes = probes(&report);
        assert_eq!(probes[0].elevation, 90.0, "{probes:?}");
        assert!(probes.len() <= 4, "{probes:?}");
        assert!(
            probes
                .iter()
                .enumerate()
                .all(|(i, v)| !probes[..i].contains(v)),
            "a view probed twice: {probes:?}"
        );
        let rows = readings(&report, &probes[..1]);
        let covered = (report.tried[2].counts.coverage * 48.0 * 48.0).round() as usize;
        assert_eq!(
            rows.iter().map(|r| r.cells).collect::<Vec<_>>(),
            [96, 256, 80, 96, 6 * covered]
        );
        let table = readings_table(&rows, &scene, &report.target);
        assert!(table.contains("(80 outer cells; paper 96)"), "{table}");
        assert!(
            table.contains("| az 0°, el 90°, zoom 1, ortho | distinct cells drawn | 96 | +0.0 % |"),
            "{table}"
        );
        // The plausible matches are among the probes already.
        assert_eq!(gl_check_views(&report, &probes, 5), probes);
    }

    /// Scaling a transparent function leaves it transparent, so the
    /// re-counts at any factor are the search's own counts.
    #[test]
    fn sensitivity_of_a_transparent_box_is_flat() {
        let (grid, mesh, tf) = transparent_box();
        let scene = box_scene(&grid, &mesh, &tf);
        let report = fit_box(&scene);
        let probes = probes(&report);
        let rows = sensitivity(&scene, &tf, &probes, &[0.0, 1.0, 4.0]).unwrap();
        assert_eq!(rows.len(), 3 * probes.len());
        for row in &rows {
            assert_eq!(row.counts, tried(&report, &row.view).counts, "{row:?}");
        }
        let table = sensitivity_table(&rows, &report.target);
        assert_eq!(table.lines().count(), 5 + rows.len(), "{table}");
    }

    /// One CSV line per view tried, each with the header's 21 fields; the
    /// straight view's line carries its closed-form counts.
    #[test]
    fn csv_has_every_view_tried() {
        let (grid, mesh, tf) = transparent_box();
        let report = fit_box(&box_scene(&grid, &mesh, &tf));
        let text = tried_csv(&report);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 1 + report.tried.len(), "{text}");
        assert!(lines.iter().all(|l| l.split(',').count() == 21), "{text}");
        assert!(lines[3].starts_with("0,90,1,true,6,96,96,16,"), "{text}");
        assert!(
            lines[3].ends_with(",0.0000,true,1.6667,false,true"),
            "{text}"
        );
    }

    /// The tables of one reading: the straight view meets (6, 96) read as
    /// the loop's cells; no view meets it with the entry passes.
    #[test]
    fn reading_sections_count_the_matches() {
        let (grid, mesh, tf) = transparent_box();
        let report = fit_box(&box_scene(&grid, &mesh, &tf));
        let loop_section = reading_section(&report, CellReading::Loop, 5);
        assert!(
            loop_section.contains("views meeting both counts: 1 (1 of them plausible)"),
            "{loop_section}"
        );
        let entry_section = reading_section(&report, CellReading::WithEntryPasses, 5);
        assert!(
            entry_section.contains(
                "views meeting both counts: 0 (0 of them plausible)\n\nmatches\n\n(none)\n"
            ),
            "{entry_section}"
        );
    }
}

//! What the study writes: the CSV and Markdown table (every number), the
//! log–log plots (one per image size against the exact reference, and the
//! panel against the reference of VTK's model), each with its Pareto front,
//! and the sentences that say which configurations are dominated by what.

use super::pareto::{self, TimeError};
use super::{Changes, Point, CURVIPEEL, VTK_MODEL_SIZE};
use crate::error::Result;
use crate::harness::plot::{Mark, Plot, Series};
use crate::harness::report::Table;
use plotters::style::RGBColor;
use std::path::Path;

pub const COLUMNS: [&str; 19] = [
    "renderer",
    "curve",
    "label",
    "size",
    "changes",
    "sample_distance",
    "flags",
    "time_median_s",
    "time_min_s",
    "time_max_s",
    "timed_frames",
    "iterations",
    "stuck_rays",
    "error_rgb_rmse",
    "error_rgb_max",
    "on_front",
    "dominated_by",
    "error_vtk_model_rmse",
    "on_front_vtk_model",
];

/// Which error a panel plots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Panel {
    /// Against the exact reference (curvipeel's model, exactly integrated).
    Exact,
    /// Against the brute-force reference of VTK's model.
    VtkModel,
}

fn error_of(p: &Point, panel: Panel) -> Option<f64> {
    match panel {
        Panel::Exact => Some(p.rmse),
        Panel::VtkModel => p.rmse_vtk_model,
    }
}

/// A zero error cannot sit on a log axis: floored at 1e-9.
fn te(p: &Point, panel: Panel) -> Option<TimeError> {
    error_of(p, panel).map(|e| TimeError {
        time: p.time_median_s.max(1e-6),
        error: e.max(1e-9),
    })
}

/// The points of `size` that have an error in `panel`, as (index, point).
fn in_panel(points: &[Point], size: usize, panel: Panel) -> (Vec<usize>, Vec<TimeError>) {
    points
        .iter()
        .enumerate()
        .filter(|(_, p)| p.size == size)
        .filter_map(|(i, p)| te(p, panel).map(|t| (i, t)))
        .unzip()
}

/// Per point: on the front of its size, and the label of what dominates it.
fn dominance(points: &[Point], panel: Panel) -> Vec<(Option<bool>, String)> {
    let mut out = vec![(None, String::new()); points.len()];
    for size in sizes(points) {
        let (idx, tes) = in_panel(points, size, panel);
        for (k, by) in pareto::dominated_by(&tes).into_iter().enumerate() {
            out[idx[k]] = match by {
                None => (Some(true), String::new()),
                Some(j) => (Some(false), describe(&points[idx[j]])),
            };
        }
    }
    out
}

fn describe(p: &Point) -> String {
    if p.renderer == CURVIPEEL {
        format!("{} {}", p.curve, p.label)
    } else {
        format!("{} {}", p.renderer, p.label)
    }
}

fn sizes(points: &[Point]) -> Vec<usize> {
    let mut s: Vec<usize> = points.iter().map(|p| p.size).collect();
    s.sort_unstable();
    s.dedup();
    s
}

fn opt<T: ToString>(v: Option<T>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

pub fn table(label: &str, points: &[Point]) -> Result<Table> {
    let mut t = Table::new(
        format!(
            "Error against run time: {label} (error: RGB RMSE against the exact reference; \
             time: median of the warm frames, min–max beside)"
        ),
        COLUMNS,
    );
    let exact = dominance(points, Panel::Exact);
    let vtk = dominance(points, Panel::VtkModel);
    for (i, p) in points.iter().enumerate() {
        t.push_row([
            p.renderer.clone(),
            p.curve.clone(),
            p.label.clone(),
            p.size.to_string(),
            match p.changes {
                Changes::Error => "error".into(),
                Changes::TimeOnly => "time only".into(),
            },
            opt(p.sample_distance),
            p.flags.clone(),
            format!("{:.4}", p.time_median_s),
            format!("{:.4}", p.time_min_s),
            format!("{:.4}", p.time_max_s),
            p.timed_frames.to_string(),
            opt(p.iterations),
            opt(p.stuck_rays),
            format!("{:.4e}", p.rmse),
            format!("{:.4e}", p.max_abs),
            opt(exact[i].0),
            exact[i].1.clone(),
            p.rmse_vtk_model
                .map(|e| format!("{e:.4e}"))
                .unwrap_or_default(),
            opt(vtk[i].0),
        ])?;
    }
    // The front depends on the times: its columns are timing columns too.
    let t = t.with_timing_columns(&[
        "time_median_s",
        "time_min_s",
        "time_max_s",
        "on_front",
        "dominated_by",
        "on_front_vtk_model",
    ])?;
    Ok(if points.iter().any(|p| p.stuck_rays.unwrap_or(0) > 0) {
        t.with_note(
            "Where stuck_rays > 0 the GL loop gave up on some rays (peel::repairs): each leaves a \
             wrong pixel (error_rgb_max), and the RMSE stops falling with the sample distance.",
        )
    } else {
        t
    })
}

/// The staircase through the front's points (fastest first): what a user
/// can get at each time.
fn staircase(front: &[TimeError]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for (k, p) in front.iter().enumerate() {
        if k > 0 {
            out.push((p.time, front[k - 1].error));
        }
        out.push((p.time, p.error));
    }
    out
}

/// The log–log plot of one size in one panel: a series per (renderer,
/// curve, format), points labelled (Δs, format), min–max bars of the time,
/// and the Pareto front of all of them (black).
pub fn plot(label: &str, points: &[Point], size: usize, panel: Panel) -> Option<Plot> {
    let (idx, tes) = in_panel(points, size, panel);
    if idx.is_empty() {
        return None;
    }
    let against = match panel {
        Panel::Exact => "the exact reference",
        Panel::VtkModel => "VTK's model (5 tets per cell, 4,000 samples per ray)",
    };
    let mut plot = Plot::new(
        format!("{label} at {size}²: error against run time"),
        "time per frame [s] (median of warm frames; bars: min–max)",
        format!("RGB RMSE against {against}"),
    )
    .log_log()
    .with_size(1200, 800);
    // Room for the legend above the data: the y axis runs to 300 times the
    // largest error.
    let (lo, hi) = tes.iter().fold((f64::MAX, 0.0f64), |(lo, hi), p| {
        (lo.min(p.error), hi.max(p.error))
    });
    plot = plot.with_y_range(lo / 2.0, hi * 300.0);
    let mut keys: Vec<(String, String, &str)> = Vec::new();
    for &i in &idx {
        let p = &points[i];
        let k = (p.renderer.clone(), p.curve.clone(), format_of(p));
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    for (renderer, curve, format) in keys {
        let members: Vec<usize> = (0..idx.len())
            .filter(|&k| {
                let p = &points[idx[k]];
                p.renderer == renderer && p.curve == curve && format_of(p) == format
            })
            .collect();
        let pts = members
            .iter()
            .map(|&k| (tes[k].time, tes[k].error))
            .collect();
        let bars = members
            .iter()
            .map(|&k| {
                let p = &points[idx[k]];
                (p.time_min_s.max(1e-6), p.time_max_s.max(1e-6))
            })
            .collect();
        let labels = members
            .iter()
            .map(|&k| points[idx[k]].label.clone())
            .collect();
        let mark = if members.len() > 1 {
            Mark::LinePoints
        } else {
            Mark::Points
        };
        let name = if renderer == CURVIPEEL {
            format!("{curve} {format}")
        } else {
            renderer.clone()
        };
        plot = plot.with_series(
            Series::new(name.trim_end(), pts, mark)
                .with_x_bars(bars)
                .with_point_labels(labels),
        );
    }
    let front: Vec<TimeError> = pareto::front(&tes).into_iter().map(|k| tes[k]).collect();
    Some(
        plot.with_series(
            Series::new("Pareto front (all)", staircase(&front), Mark::Line)
                .with_color(RGBColor(0, 0, 0)),
        ),
    )
}

/// The format part of a curvipeel label ("D24 R32F"), empty for VTK.
fn format_of(p: &Point) -> &str {
    if p.renderer != CURVIPEEL {
        return "";
    }
    p.label.split_once(' ').map_or("", |(_, f)| f)
}

/// One sentence per size: which configurations are dominated and by what,
/// and, where VTK ran, how curvipeel's front stands against VTK's in each
/// panel.
pub fn findings(label: &str, points: &[Point]) -> Vec<String> {
    let mut out = Vec::new();
    for size in sizes(points) {
        let (idx, tes) = in_panel(points, size, Panel::Exact);
        let by = pareto::dominated_by(&tes);
        let mut groups: Vec<(String, usize, usize, Vec<String>)> = Vec::new();
        for (k, &i) in idx.iter().enumerate() {
            let p = &points[i];
            let key = if p.renderer == CURVIPEEL {
                format!("{} {}", p.curve, format_of(p))
                    .trim_end()
                    .to_string()
            } else {
                p.renderer.clone()
            };
            let g = match groups.iter().position(|g| g.0 == key) {
                Some(g) => g,
                None => {
                    groups.push((key, 0, 0, Vec::new()));
                    groups.len() - 1
                }
            };
            groups[g].1 += 1;
            if let Some(j) = by[k] {
                groups[g].2 += 1;
                let d = describe(&points[idx[j]]);
                if !groups[g].3.contains(&d) {
                    groups[g].3.push(d);
                }
            }
        }
        let dominated: usize = groups.iter().map(|g| g.2).sum();
        let parts: Vec<String> = groups
            .iter()
            .filter(|g| g.2 > 0)
            .map(|g| format!("{} of {} {} (by {})", g.2, g.1, g.0, g.3.join(", ")))
            .collect();
        let front: Vec<String> = pareto::front(&tes)
            .into_iter()
            .map(|k| describe(&points[idx[k]]))
            .collect();
        out.push(format!(
            "{label}, {size}²: {dominated} of {} configurations are dominated: {}; the front \
             (fastest first): {}.",
            idx.len(),
            if parts.is_empty() {
                "none".to_string()
            } else {
                parts.join("; ")
            },
            front.join(", ")
        ));
        for panel in [Panel::Exact, Panel::VtkModel] {
            if let Some(s) = against_vtk(label, points, size, panel) {
                out.push(s);
            }
        }
    }
    out
}

/// Whether curvipeel's front lies below and left of VTK's at `size` in
/// `panel`, and where not, by how much.
fn against_vtk(label: &str, points: &[Point], size: usize, panel: Panel) -> Option<String> {
    let side = |vtk: bool| -> (Vec<usize>, Vec<TimeError>) {
        points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.size == size && (p.renderer != CURVIPEEL) == vtk)
            .filter_map(|(i, p)| te(p, panel).map(|t| (i, t)))
            .unzip()
    };
    let (_, ours) = side(false);
    let (vidx, theirs) = side(true);
    if ours.is_empty() || theirs.is_empty() {
        return None;
    }
    let what = match panel {
        Panel::Exact => "against the exact reference",
        Panel::VtkModel => "against the reference of VTK's model",
    };
    let short = pareto::shortfalls(&ours, &theirs);
    if short.is_empty() {
        return Some(format!(
            "{label}, {size}², {what}: curvipeel's front lies below and left of VTK's (every \
             VTK configuration is matched or beaten in both time and error by one of curvipeel's)."
        ));
    }
    let parts: Vec<String> = short
        .iter()
        .map(|s| {
            let at_error = s.time_ratio.map_or_else(
                || "curvipeel never reaches its error".to_string(),
                |r| format!("curvipeel needs {r:.2}× its time for its error"),
            );
            let at_time = s.error_ratio.map_or_else(
                || "curvipeel is never as fast".to_string(),
                |r| format!("at its time curvipeel's error is {r:.2}×"),
            );
            format!(
                "{} ({at_error}; {at_time})",
                describe(&points[vidx[s.theirs]])
            )
        })
        .collect();
    Some(format!(
        "{label}, {size}², {what}: curvipeel's front is not below and left of VTK's at {}.",
        parts.join("; ")
    ))
}

/// The plots' file names: `error_vs_time_<size>.png` per size, and
/// `error_vs_time_vtk_model.png` where there is a VTK-model error.
pub fn plot_files(points: &[Point]) -> Vec<(String, Panel, usize)> {
    let mut out: Vec<(String, Panel, usize)> = sizes(points)
        .into_iter()
        .map(|s| (format!("error_vs_time_{s}.png"), Panel::Exact, s))
        .collect();
    if points.iter().any(|p| p.rmse_vtk_model.is_some()) {
        out.push((
            "error_vs_time_vtk_model.png".into(),
            Panel::VtkModel,
            VTK_MODEL_SIZE,
        ));
    }
    out
}

/// Writes `error_vs_time.csv` and the plots into `dir`; returns the table.
pub fn write(dir: &Path, label: &str, points: &[Point]) -> Result<Table> {
    let t = table(label, points)?;
    t.write_csv(&dir.join("error_vs_time.csv"))?;
    for (file, panel, size) in plot_files(points) {
        if let Some(p) = plot(label, points, size, panel) {
            p.save_png(&dir.join(file))?;
        }
    }
    Ok(t)
}

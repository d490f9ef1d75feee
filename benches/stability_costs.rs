//! What the stability remedies of issue 6 cost, measured (not asserted):
//! seam detection, convexity classification and tetrahedral splitting on
//! the real grids. `cargo bench --bench stability_costs`.
//! Numbers go to reference/stability.md.

#[path = "../tests/stability_support/mod.rs"]
mod support;

use curvipeel::grid::{synthetic, CurvilinearGrid};
use curvipeel::preprocess::convexity::{self, ConvexityTolerance};
use curvipeel::preprocess::seams::SeamTable;
use curvipeel::preprocess::{tetra, PeelingMesh};
use std::time::Instant;

/// Best of `reps` runs, in milliseconds (the machine is shared).
fn best_ms<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..reps {
        let t = Instant::now();
        let v = f();
        best = best.min(t.elapsed().as_secs_f64() * 1e3);
        out = Some(v);
    }
    (best, out.unwrap())
}

fn measure(name: &str, g: &CurvilinearGrid) {
    let (mesh_ms, m) = best_ms(3, || PeelingMesh::new(g));
    let (seam_ms, seams) = best_ms(3, || SeamTable::detect(g, &m));
    let tol = ConvexityTolerance::for_grid(g, ConvexityTolerance::DEFAULT_RELATIVE);
    let (conv_ms, report) = best_ms(3, || convexity::classify(g, &m, tol));
    // Splitting every cell: the worst case, per cell.
    let cells = g.cell_count() as u32;
    let (split_ms, kuhn) = best_ms(1, || {
        (0..cells)
            .filter(|&c| {
                matches!(
                    tetra::split_cell(g, &m, c).map(|s| s.layout),
                    Ok(tetra::SplitLayout::Kuhn6)
                )
            })
            .count()
    });
    let unsplittable = (0..cells)
        .filter(|&c| tetra::split_cell(g, &m, c).is_err())
        .count();
    let (apex_ms, _) = best_ms(1, || {
        (0..cells)
            .filter(|&c| tetra::split_apex12(g, &m, c).is_ok())
            .count()
    });
    let r = seams.report();
    println!(
        "| {name} | {cells} | {mesh_ms:.1} | {seam_ms:.2} ({} boundary faces, {} triangle pairs, {} degenerate) | {conv_ms:.1} ({} non-convex, worst {:.1e}) | {:.2} µs ({kuhn} Kuhn6, {unsplittable} unsplittable) | {:.2} µs |",
        r.boundary_faces,
        r.triangle_pairs(),
        r.degenerate_faces,
        report.non_convex.len(),
        report.worst(),
        split_ms * 1e3 / cells as f64,
        apex_ms * 1e3 / cells as f64,
    );
}

fn main() {
    println!("| grid | cells | PeelingMesh::new ms | seams ms | convexity ms | split_cell per cell | split_apex12 per cell |");
    println!("|---|---|---|---|---|---|---|");
    measure("LOX Post", &support::read_plot3d_xyz("post/postxyz.bin"));
    measure(
        "Blunt Fin",
        &support::read_plot3d_xyz("bluntfin/bluntfinxyz.bin"),
    );
    measure(
        "Neghip geometry (63³ rectilinear)",
        &synthetic::rectilinear(63, 63, 63),
    );
}

//! Rows 12–17 of one iteration in bands of image rows, so the parts of the
//! frame overlap instead of taking turns (not in the paper; the schedule
//! and the bits are the same).
//!
//! On llvmpipe the drawing thread does the vertex processing, triangle
//! setup and binning of a draw, the raster threads shade its fragments,
//! and the ray threads wait for the readback. Split into bands, one per GL
//! context (`Pipeline::gl_contexts`, `band_contexts`), the contexts' drawing
//! threads work side by side, and the ray threads step the rays of a band
//! read (row 17) while the next band is read. (Bands on one context only
//! added a pass's overhead per band: there are none.)
//!
//! Why the bits cannot change: a band is drawn with the render list's
//! triangles that may touch its rows, in the list's order (a subsequence:
//! the cells whose corners' window y range reaches one of its pixel
//! centres, `cull::ExitFaceCuller::touches_rows`), under a scissor of its rows;
//! every fragment of a band's pixels comes from a triangle in its list, in
//! the same order, under the same depth test, so every pixel holds what
//! the one pass over the whole region writes. Every ray reads only its own
//! pixel and changes only itself; the bands' steps are joined in ray order.

use super::band_contexts::BandContext;
use super::cull::ExitFaceCuller;
use super::geometry::{StaticGeometry, TriangleList};
use super::pass_state::PassState;
use super::passes::{BandReadback, GridPasses, Readback};
use super::rays::{Rays, RunPiece};
use super::rle::{ImageRle, Run};
use super::rule;
use super::state::{timed, Clock, FrameView, PeelInputs, Step};
use crate::error::Result;
use crate::gl::Region;

/// The least rows a band has: thinner bands cost a pass each for little.
pub const MIN_BAND_ROWS: usize = 16;

/// Band boundaries fall on multiples of this many window rows where the
/// band is tall enough: llvmpipe bins and rasterises in tiles of 64×64
/// pixels, and a tile cut by a band boundary is set up and cleared by both
/// bands.
pub const TILE_ROWS: usize = 64;

/// `region`'s rows, bottom to top, in at most `bands` bands of nearly
/// equal height (at least `MIN_BAND_ROWS` each; one band for a low region),
/// each boundary moved to the nearest multiple of `TILE_ROWS` when the
/// bands are at least a tile tall.
pub fn band_regions(region: Region, bands: usize, out: &mut Vec<Region>) {
    out.clear();
    let n = bands.min(region.height / MIN_BAND_ROWS).max(1);
    let end_of_region = region.y + region.height;
    let mut y = region.y;
    for b in 0..n {
        let mut end = region.y + region.height * (b + 1) / n;
        if region.height / n >= TILE_ROWS {
            end = (end + TILE_ROWS / 2) / TILE_ROWS * TILE_ROWS;
        }
        let end = if b + 1 == n {
            end_of_region
        } else {
            end.min(end_of_region)
        };
        if end > y {
            out.push(Region {
                y,
                height: end - y,
                ..region
            });
            y = end;
        }
    }
}

/// Row 11 in bands: into `lists[b]`, the triangles of `cells` (the render
/// list's cells in its order, with the cull's masks) that may touch band
/// b's rows; each list built on the pool's threads
/// (`TriangleList::fill_cells_masked`).
pub fn build_band_lists(
    geometry: &StaticGeometry,
    culler: &ExitFaceCuller,
    cells: &[u32],
    bands: &[Region],
    lists: &mut Vec<TriangleList>,
) {
    lists.resize_with(bands.len(), TriangleList::default);
    for (band, list) in bands.iter().zip(lists.iter_mut()) {
        let (first, end) = (band.y, band.y + band.height);
        list.fill_cells_masked(geometry, cells, |cell| {
            if culler.touches_rows(cell, first, end) {
                culler.mask(cell)
            } else {
                0
            }
        });
    }
}

/// `runs` cut where a band of rows begins (`width` pixels per row), with
/// the band each piece lies in.
fn runs_by_band(runs: &[Run], bands: &[Region], width: usize) -> (Vec<Run>, Vec<usize>) {
    let mut out = Vec::with_capacity(runs.len() + bands.len());
    let mut band_of = Vec::with_capacity(runs.len() + bands.len());
    let mut band = 0;
    for &run in runs {
        let mut run = run;
        while run.len > 0 {
            let pixel = run.pixel as usize;
            while pixel >= (bands[band].y + bands[band].height) * width {
                band += 1;
            }
            let end = (bands[band].y + bands[band].height) * width;
            let len = run.len.min((end - pixel) as u32);
            out.push(Run { len, ..run });
            band_of.push(band);
            run = Run {
                pixel: run.pixel + len,
                ray: run.ray + len,
                len: run.len - len,
            };
        }
    }
    (out, band_of)
}

/// A rayon scope whose closure runs on this thread (the GL context's) and
/// whose spawns run on `pool` (rayon's global pool for `None`).
fn in_place_scope<'scope, R>(
    pool: Option<&rayon::ThreadPool>,
    op: impl FnOnce(&rayon::Scope<'scope>) -> R,
) -> R {
    match pool {
        Some(p) => p.in_place_scope(op),
        None => rayon::in_place_scope(op),
    }
}

/// What the banded rows 12–17 need besides the passes and the rays.
pub struct BandedPass<'a, 'i> {
    pub input: &'a PeelInputs<'i>,
    pub view: &'a FrameView<'a>,
    pub rle: &'a ImageRle,
    pub bands: &'a [Region],
    pub lists: &'a [TriangleList],
}

/// Rows 12–17 band by band: band 0's exit pass is drawn and read on this
/// thread (the GL context's) while the other contexts draw bands 1, 2, …
/// (one each), then the bands are read in order while the ray threads step
/// the rays of the bands before. Returns how many rays advanced; the steps of the others
/// go to `steps`, in ray order, as `rule::step_all_rays` leaves them.
pub fn draw_and_step(
    passes: &mut GridPasses,
    others: &mut [BandContext],
    b: BandedPass<'_, '_>,
    rays: &mut Rays,
    gl_time: &mut Clock,
    steps: &mut Vec<(u32, Step)>,
) -> Result<usize> {
    let BandedPass {
        input,
        view,
        rle,
        bands,
        lists,
    } = b;
    let (width, height) = (view.camera.width, view.camera.height);
    let need_values = view.need_values;
    // The readbacks leave the passes for the iteration, cut into bands.
    let mut ids = std::mem::take(&mut passes.ids);
    let mut depth = std::mem::take(&mut passes.depth);
    let mut values = std::mem::take(&mut passes.values);
    ids.resize(width * height, 0);
    depth.resize(width * height, 0.0);
    if need_values {
        values.resize(width * height, 0.0);
    }
    let (runs, band_of) = runs_by_band(rle.runs(), bands, width);
    let mut pieces_of: Vec<Vec<RunPiece<'_>>> = (0..bands.len()).map(|_| Vec::new()).collect();
    for (piece, &band) in rays.split_runs(&runs).into_iter().zip(&band_of) {
        pieces_of[band].push(piece);
    }
    let mut results: Vec<(usize, Vec<(u32, Step)>)> =
        (0..bands.len()).map(|_| (0, Vec::new())).collect();
    // Band b > 0 goes to the other context b (`band_contexts`; at most one
    // band per context): sent first, so they draw while this thread draws
    // band 0.
    debug_assert!(bands.len() <= others.len() + 1);
    let sent = timed(gl_time, || -> Result<()> {
        for (b, (band, list)) in bands.iter().zip(lists).enumerate().skip(1) {
            others[b - 1].send_band(&view.view_projection, need_values, *band, list)?;
        }
        Ok(())
    });
    if let Err(e) = sent {
        for other in others.iter_mut() {
            other.drain();
        }
        return Err(e);
    }
    let start = bands[0].y * width;
    let (mut ids_rest, mut depth_rest) = (&mut ids[start..], &mut depth[start..]);
    let mut values_rest: &mut [f32] = if need_values {
        &mut values[start..]
    } else {
        &mut []
    };
    let drawn = in_place_scope(input.pool, |s| -> Result<()> {
        let work = bands
            .iter()
            .zip(lists)
            .zip(pieces_of.into_iter().zip(results.iter_mut()));
        for (b, ((band, list), (pieces, result))) in work.enumerate() {
            let n = band.height * width;
            let (band_ids, rest) = std::mem::take(&mut ids_rest).split_at_mut(n);
            ids_rest = rest;
            let (band_depth, rest) = std::mem::take(&mut depth_rest).split_at_mut(n);
            depth_rest = rest;
            let band_values = if need_values {
                let (v, rest) = std::mem::take(&mut values_rest).split_at_mut(n);
                values_rest = rest;
                v
            } else {
                &mut []
            };
            // Rows 12–16 for this band's rows, on this thread's context or
            // read from the other context that drew them.
            timed(gl_time, || -> Result<()> {
                if b > 0 {
                    return others[b - 1].receive(|job| {
                        band_ids.copy_from_slice(&job.ids);
                        band_depth.copy_from_slice(&job.depth);
                        band_values.copy_from_slice(&job.value_rows);
                    });
                }
                passes.upload(list)?;
                passes.pass_band(
                    &view.view_projection,
                    PassState::EXIT,
                    need_values,
                    *band,
                    BandReadback {
                        ids: &mut *band_ids,
                        depth: &mut *band_depth,
                        values: &mut *band_values,
                        first_row: band.y,
                    },
                )
            })?;
            let readback = Readback {
                ids: band_ids,
                depth: band_depth,
                values: band_values,
                first: band.y * width,
            };
            // Row 17 for this band's rays, on the ray threads, while
            // this thread goes on to the next band.
            s.spawn(move |_| *result = rule::step_pieces(&readback, view, input, pieces));
        }
        Ok(())
    });
    passes.set_region(None);
    for other in others.iter_mut() {
        other.drain();
    }
    passes.ids = ids;
    passes.depth = depth;
    passes.values = values;
    drawn?;
    steps.clear();
    let mut advanced = 0;
    for (a, s) in results {
        advanced += a;
        steps.extend(s);
    }
    Ok(advanced)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_partition_the_regions_rows() {
        let region = Region {
            x: 3,
            y: 10,
            width: 40,
            height: 101,
        };
        let mut bands = Vec::new();
        band_regions(region, 4, &mut bands);
        assert_eq!(bands.len(), 4);
        assert_eq!(bands[0].y, 10);
        for w in bands.windows(2) {
            assert_eq!(w[0].y + w[0].height, w[1].y, "{bands:?}");
        }
        let last = bands[3];
        assert_eq!(last.y + last.height, 111);
        assert!(bands.iter().all(|b| b.x == 3 && b.width == 40));
        // A low region is one band: 31 rows < 2 · MIN_BAND_ROWS.
        band_regions(
            Region {
                height: 31,
                ..region
            },
            4,
            &mut bands,
        );
        assert_eq!(bands.len(), 1);
        // Bands a tile tall or more end on tile rows (but the last).
        let tall = Region {
            height: 300,
            ..region
        };
        band_regions(tall, 3, &mut bands);
        assert_eq!(bands.len(), 3, "{bands:?}");
        assert_eq!(bands[0].y, 10);
        for w in bands.windows(2) {
            assert_eq!(w[0].y + w[0].height, w[1].y, "{bands:?}");
            assert_eq!(w[1].y % TILE_ROWS, 0, "{bands:?}");
        }
        assert_eq!(bands[2].y + bands[2].height, 310);
    }

    #[test]
    fn runs_are_cut_where_bands_begin() {
        let width = 10;
        let bands = [
            Region {
                x: 0,
                y: 1,
                width,
                height: 2,
            },
            Region {
                x: 0,
                y: 3,
                width,
                height: 2,
            },
        ];
        // Pixels 15..35 (rows 1–3) are rays 0..20: cut at pixel 30.
        let runs = [
            Run {
                pixel: 15,
                ray: 0,
                len: 20,
            },
            Run {
                pixel: 40,
                ray: 20,
                len: 3,
            },
        ];
        let (cut, band_of) = runs_by_band(&runs, &bands, width);
        assert_eq!(
            cut,
            vec![
                Run {
                    pixel: 15,
                    ray: 0,
                    len: 15
                },
                Run {
                    pixel: 30,
                    ray: 15,
                    len: 5
                },
                Run {
                    pixel: 40,
                    ray: 20,
                    len: 3
                },
            ]
        );
        assert_eq!(band_of, vec![0, 1, 1]);
    }
}

//! Headless GL: the context, its limits, and the exactness of the passes'
//! encodings (IDs through RGBA8/BGRA, depth formats, value formats).
//!
//! Every test needs EGL + Mesa and fails loudly, naming the Debian packages
//! (libegl1 libegl-mesa0 libgl1-mesa-dri), when they are missing.

mod common;

use curvipeel::frame::{DepthFormat, ValueFormat};
use curvipeel::gl::{GlContext, Region, NO_TRIANGLE};
use curvipeel::peel::geometry::{TriangleList, Vertex};
use curvipeel::peel::passes::GridPasses;
use curvipeel::peel::PassState;
use glam::Mat4;

fn context() -> GlContext {
    GlContext::new().unwrap_or_else(|e| panic!("{e}"))
}

/// Rectangles to draw: a vertex buffer and the triangle list over it.
#[derive(Default)]
struct Rects {
    vertices: Vec<Vertex>,
    list: TriangleList,
}

impl Rects {
    /// An axis-aligned rectangle [x0, x1] × [y0, y1] in NDC at NDC depth
    /// `z`, two CCW triangles with the same provoking (last) vertex, so both
    /// carry its index as their ID; returns that ID.
    fn push(&mut self, [x0, x1, y0, y1]: [f32; 4], z: f32, value: f32) -> u32 {
        let v = |x: f32, y: f32| Vertex {
            position: [x, y, z],
            value,
        };
        let first = self.vertices.len() as u32;
        self.vertices
            .extend_from_slice(&[v(x0, y0), v(x1, y0), v(x1, y1), v(x0, y1)]);
        // (0, 1, 2) and (3, 0, 2): CCW, both provoked by vertex 2.
        self.list
            .indices
            .extend([0, 1, 2, 3, 0, 2].map(|i| first + i));
        first + 2
    }

    /// A GL side with these vertices, this list uploaded, and a target.
    fn passes(
        &self,
        width: usize,
        height: usize,
        depth: DepthFormat,
        value: ValueFormat,
    ) -> GridPasses {
        let mut p =
            GridPasses::from_vertices(&self.vertices, (0.0, 1.0)).unwrap_or_else(|e| panic!("{e}"));
        p.prepare(width, height, depth, value).unwrap();
        p.upload(&self.list).unwrap();
        p
    }
}

/// The renderer asks EGL for its floor, OpenGL 3.3 core; Mesa gives its
/// newest core version (4.5 on llvmpipe, 3.3 on softpipe), never less.
#[test]
fn context_is_at_least_gl_33_core_with_the_limits_the_renderer_needs() {
    let ctx = context();
    let info = ctx.info();
    let mut numbers = info
        .version
        .split(|c: char| !c.is_ascii_digit())
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<u32>().unwrap());
    let (major, minor) = (numbers.next().unwrap(), numbers.next().unwrap());
    assert!((major, minor) >= (3, 3), "GL_VERSION {}", info.version);
    assert!(info.version.contains("Core"), "GL_VERSION {}", info.version);
    assert_eq!(info.requested, "OpenGL 3.3 core");
    // GL 3.3 (table 6.47) guarantees at least 1024 for the renderbuffer
    // size and the viewport: anything smaller means a broken query. (Mesa
    // gives 16384 on llvmpipe and softpipe.)
    assert!(info.max_renderbuffer_size >= 1024, "{info:?}");
    assert!(
        info.max_viewport_dims[0] >= 1024 && info.max_viewport_dims[1] >= 1024,
        "{info:?}"
    );
    assert!(info.max_image_size() >= 1024);
    assert!(!info.renderer.is_empty() && !info.vendor.is_empty());
    // Only what the driver offers is used.
    let (found, used) = (info.features_found, info.features_used);
    assert!(found.texture_storage || !used.texture_storage, "{info:?}");
    assert_eq!(ctx.features(), used);
}

/// A context the driver cannot give is an error that names the version
/// asked and what the driver offers. No Mesa driver of this project's
/// kind offers OpenGL 9.9 core (llvmpipe's newest is 4.5, softpipe's 3.3);
/// the error must still report the driver's own version string.
#[test]
fn a_context_the_driver_cannot_give_names_the_version_and_the_offer() {
    let e = curvipeel::gl::GlContext::with_version((9, 9))
        .err()
        .expect("no driver offers OpenGL 9.9")
        .to_string();
    eprintln!("{e}");
    assert!(e.contains("OpenGL 9.9 core"), "{e}");
    let info = context().info().clone();
    assert!(e.contains("the driver offers: core profile up to"), "{e}");
    assert!(e.contains(&info.version), "{e}");
    assert!(e.contains(&info.renderer), "{e}");
}

/// Tests run in parallel threads: contexts must be creatable and usable
/// concurrently, and dropping one must not disturb the others (the display
/// is process-wide and never terminated).
#[test]
fn contexts_in_parallel_threads_all_render() {
    let handles: Vec<_> = (0..4)
        .map(|t| {
            std::thread::spawn(move || {
                for k in 0..3u32 {
                    let mut s = Rects::default();
                    let provoking = s.push([-1.0, 1.0, -1.0, 1.0], 0.0, 0.0);
                    let mut p = s.passes(16, 16, DepthFormat::Depth24, ValueFormat::R32F);
                    let id = 1000 * t + k;
                    p.set_id_offset(id.wrapping_sub(provoking));
                    p.id_pass(&Mat4::IDENTITY, PassState::ENTRY).unwrap();
                    assert!(p.ids.iter().all(|&i| i == id), "thread {t} context {k}");
                }
            })
        })
        .collect();
    for h in handles {
        h.join().expect("a GL thread failed");
    }
}

/// The ID encoding (glsl/id_encoding.glsl) into RGBA8, read with
/// glReadPixels(GL_BGRA, GL_UNSIGNED_BYTE) as little-endian u32, must give
/// every ID back exactly, including IDs that use all four bytes; the clear
/// colour reads back as NO_TRIANGLE. Each column is its own pass, drawn,
/// cleared and read only inside its region (the scissor of the live rays),
/// with the ID offset that gives its triangles the wanted ID: the other
/// columns must keep what their passes left.
#[test]
fn triangle_ids_read_back_exactly_through_bgra() {
    let ids = [
        0u32,
        1,
        11,
        12,
        255,
        256,
        65_535,
        65_536,
        0x00FF_FFFF,
        0x0100_0000,
        0x7FFF_FFFF,
        0x8000_0000,
        0xDEAD_BEEF,
        0x8080_8080,
        0xFFFF_FFFE,
    ];
    let (w, h) = (ids.len() * 4, 8);
    let mut s = Rects::default();
    // One 4-pixel-wide column per ID over the lower 4 rows; the upper half
    // stays clear. Column edges sit on pixel edges, never on pixel centres.
    let provoking: Vec<u32> = (0..ids.len())
        .map(|k| {
            let x0 = -1.0 + 2.0 * (4 * k) as f32 / w as f32;
            let x1 = -1.0 + 2.0 * (4 * k + 4) as f32 / w as f32;
            s.push([x0, x1, -1.0, 0.0], 0.0, 0.0)
        })
        .collect();
    let mut p = s.passes(w, h, DepthFormat::Depth24, ValueFormat::R32F);
    // A first pass over the whole target clears it (no triangles).
    p.upload(&TriangleList::default()).unwrap();
    p.id_pass(&Mat4::IDENTITY, PassState::ENTRY).unwrap();
    p.upload(&s.list).unwrap();
    for (k, &id) in ids.iter().enumerate() {
        p.set_region(Some(Region {
            x: 4 * k,
            y: 0,
            width: 4,
            height: h,
        }));
        p.set_id_offset(id.wrapping_sub(provoking[k]));
        p.id_pass(&Mat4::IDENTITY, PassState::ENTRY).unwrap();
    }
    for y in 0..h {
        for x in 0..w {
            let expected = if y < 4 { ids[x / 4] } else { NO_TRIANGLE };
            assert_eq!(p.ids[y * w + x], expected, "pixel ({x}, {y})");
        }
    }
}

/// Depth read back as float is the window depth 0.5·z_ndc + 0.5 (in f32),
/// quantised as the format says: DEPTH_COMPONENT24 stores
/// round(d·(2²⁴−1)) exactly, DEPTH_COMPONENT32F stores the f32 itself.
/// The unit-cube error bound of tests/render_closed_form.rs rests on this.
#[test]
fn depth_formats_quantise_as_specified() {
    for format in [DepthFormat::Depth24, DepthFormat::Depth32F] {
        for z_ndc in [0.2f32, -0.7, 0.999_99, 0.123_456_7] {
            let mut s = Rects::default();
            s.push([-1.0, 1.0, -1.0, 1.0], z_ndc, 0.0);
            let mut p = s.passes(8, 8, format, ValueFormat::R32F);
            p.id_pass(&Mat4::IDENTITY, PassState::ENTRY).unwrap();
            let d = 0.5 * z_ndc + 0.5;
            let expected = match format {
                DepthFormat::Depth24 => {
                    let scale = ((1u32 << 24) - 1) as f64;
                    ((d as f64 * scale).round() / scale) as f32
                }
                DepthFormat::Depth32F => d,
            };
            for &got in &p.depth {
                assert_eq!(got, expected, "{format:?} z_ndc {z_ndc}");
            }
        }
    }
}

/// R32F holds data values exactly and unclamped; the 8-bit format
/// normalises to the scalar range and is off by at most half a step,
/// (hi − lo)/510, plus f32 rounding.
#[test]
fn value_formats_r32f_exact_and_unorm8_within_half_a_step() {
    for value in [123.456f32, -5.25, 1e6, 3e-5] {
        let mut s = Rects::default();
        s.push([-1.0, 1.0, -1.0, 1.0], 0.0, value);
        let mut p = s.passes(4, 4, DepthFormat::Depth24, ValueFormat::R32F);
        p.value_pass(&Mat4::IDENTITY, PassState::ENTRY).unwrap();
        assert!(
            p.values.iter().all(|&v| v == value),
            "R32F {value}: {:?}",
            &p.values[..2]
        );
    }
    for value in [-2.0f32, -1.3, 0.0, 2.71, 6.0, 9.0] {
        let mut s = Rects::default();
        s.push([-1.0, 1.0, -1.0, 1.0], 0.0, value);
        let mut p = s.passes(4, 4, DepthFormat::Depth24, ValueFormat::Unorm8);
        p.scalar_range = (-2.0, 6.0);
        p.value_pass(&Mat4::IDENTITY, PassState::ENTRY).unwrap();
        // Values outside the range clamp to it (9 → 6).
        let expected = value.clamp(-2.0, 6.0);
        let bound = 8.0 / 510.0 + 1e-5;
        for &v in &p.values {
            assert!((v - expected).abs() <= bound, "u8 {value}: read {v}");
        }
    }
}

/// GL_GREATER with depth cleared to 0 keeps the farthest surface, GL_LESS
/// the nearest; back-face culling drops clockwise triangles, front-face
/// culling counter-clockwise ones.
#[test]
fn depth_tests_and_culling_pick_the_expected_surface() {
    let mut s = Rects::default();
    let near = s.push([-1.0, 1.0, -1.0, 1.0], -0.5, 0.0); // near, CCW
    let far = s.push([-1.0, 1.0, -1.0, 1.0], 0.5, 0.0); // far, CCW
                                                        // The farthest quad again, wound clockwise (provoking vertex kept last).
    let cw_id = s.push([-1.0, 1.0, -1.0, 1.0], 0.8, 0.0);
    let n = s.list.indices.len();
    let cw: Vec<u32> = s.list.indices[n - 6..]
        .chunks(3)
        .flat_map(|c| [c[1], c[0], c[2]])
        .collect();
    s.list.indices.truncate(n - 6);
    s.list.indices.extend(cw);
    let mut p = s.passes(8, 8, DepthFormat::Depth24, ValueFormat::R32F);
    for (state, expected) in [
        (PassState::ENTRY, near),  // CCW kept, nearest
        (PassState::REENTRY, far), // CCW kept, farthest
        (PassState::EXIT, cw_id),  // only the CW one remains
    ] {
        p.id_pass(&Mat4::IDENTITY, state).unwrap();
        assert!(
            p.ids.iter().all(|&i| i == expected),
            "{state:?}: {:?}",
            &p.ids[..4]
        );
    }
}

#[test]
fn curvipeel_info_prints_the_driver_and_its_limits() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .arg("info")
        .output()
        .expect("runs the binary");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for key in [
        "GL_VENDOR",
        "GL_RENDERER",
        "GL_VERSION",
        "GL_MAX_RENDERBUFFER_SIZE",
        "GL_MAX_VIEWPORT_DIMS",
    ] {
        assert!(text.contains(key), "{key} missing: {text}");
    }
}

mod raster_support;

/// What this process's rasteriser does with vertices and shared edges
/// (tests/raster_support: llvmpipe here, softpipe in tests/softpipe.rs).
#[test]
fn the_rasteriser_snaps_and_breaks_ties_as_measured_and_is_watertight() {
    raster_support::check_rasteriser_facts(context().info());
}

/// The GL 3.3 fallbacks (`CURVIPEEL_GL_FLOOR=1`: glTexImage2D for the
/// re-pass textures where the driver offers glTexStorage2D) give the same
/// image bits and counts: Blunt Fin at 256², whose 7 re-passes sample
/// those textures. `info` says the feature was found and not used.
#[test]
fn the_gl_33_fallbacks_give_the_same_bits() {
    let dir = std::env::temp_dir().join(format!("curvipeel_gl_floor_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |floor: &str, name: &str| -> serde_json::Value {
        let stats = dir.join(format!("{name}.json"));
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
            .args(["render", "--out"])
            .arg(dir.join(format!("{name}.png")))
            .arg("--stats")
            .arg(&stats)
            .env("CURVIPEEL_GL_FLOOR", floor)
            .env("CURVIPEEL_DATA_DIR", common::data_dir())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap()
    };
    let (newest, floor) = (run("0", "newest"), run("1", "floor"));
    assert_eq!(newest["gl"]["features_used"]["texture_storage"], true);
    assert_eq!(floor["gl"]["features_used"]["texture_storage"], false);
    assert!(
        newest["edge_tie_passes"].as_u64().unwrap() > 0,
        "re-passes ran"
    );
    assert_eq!(newest["image"]["sha256"], floor["image"]["sha256"]);
    for count in curvipeel::render::record::COUNTS {
        assert_eq!(newest[count], floor[count], "{count}");
    }
    let info = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .arg("info")
        .env("CURVIPEEL_GL_FLOOR", "1")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(
        text.contains("found, not used (CURVIPEEL_GL_FLOOR)"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

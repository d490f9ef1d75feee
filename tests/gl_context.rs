//! Headless GL: the context, its limits, and the exactness of the passes'
//! encodings (IDs through RGBA8/BGRA, depth formats, value formats).
//!
//! Every test needs EGL + Mesa and fails loudly, naming the Debian packages
//! (libegl1 libegl-mesa0 libgl1-mesa-dri), when they are missing.

use curvipeel::frame::{DepthFormat, ValueFormat};
use curvipeel::gl::{GlContext, NO_TRIANGLE};
use curvipeel::grid::synthetic;
use curvipeel::peel::passes::{GridPasses, TriangleStream, Vertex};
use curvipeel::peel::PassState;
use glam::Mat4;

fn context() -> GlContext {
    GlContext::new().unwrap_or_else(|e| panic!("{e}"))
}

fn passes() -> GridPasses {
    GridPasses::new(&synthetic::rectilinear(1, 1, 1)).unwrap_or_else(|e| panic!("{e}"))
}

/// An axis-aligned rectangle [x0, x1] × [y0, y1] in NDC at NDC depth `z`,
/// two CCW triangles.
fn rect(stream: &mut TriangleStream, [x0, x1, y0, y1]: [f32; 4], z: f32, id: u32, value: f32) {
    let v = |x: f32, y: f32| Vertex {
        position: [x, y, z],
        value,
        id,
    };
    let first = stream.vertices.len() as u32;
    stream
        .vertices
        .extend_from_slice(&[v(x0, y0), v(x1, y0), v(x1, y1), v(x0, y1)]);
    stream.indices.extend([0, 1, 2, 0, 2, 3].map(|i| first + i));
}

#[test]
fn context_is_gl_45_core_with_the_limits_the_renderer_needs() {
    let ctx = context();
    let info = ctx.info();
    // We asked EGL for 4.5 core; Mesa's string starts "4.5 (Core Profile)".
    let mut numbers = info
        .version
        .split(|c: char| !c.is_ascii_digit())
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<u32>().unwrap());
    let (major, minor) = (numbers.next().unwrap(), numbers.next().unwrap());
    assert!((major, minor) >= (4, 5), "GL_VERSION {}", info.version);
    assert!(info.version.contains("Core"), "GL_VERSION {}", info.version);
    // GL 4.5 (table 23.53) guarantees at least 16384 for both sizes and for
    // each viewport dimension: anything smaller means a broken query.
    assert!(info.max_renderbuffer_size >= 16384, "{info:?}");
    assert!(
        info.max_viewport_dims[0] >= 16384 && info.max_viewport_dims[1] >= 16384,
        "{info:?}"
    );
    assert!(info.max_image_size() >= 16384);
    assert!(!info.renderer.is_empty() && !info.vendor.is_empty());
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
                    let mut p = passes();
                    p.prepare(16, 16, DepthFormat::Depth24, ValueFormat::R32F)
                        .unwrap();
                    let mut s = TriangleStream::default();
                    let id = 1000 * t + k;
                    rect(&mut s, [-1.0, 1.0, -1.0, 1.0], 0.0, id, 0.0);
                    p.upload(&s).unwrap();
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

/// The ID encoding: unpackUnorm4x8(id).zyxw into RGBA8, read with
/// glReadPixels(GL_BGRA, GL_UNSIGNED_BYTE) as little-endian u32, must give
/// every ID back exactly, including IDs that use all four bytes; the clear
/// colour reads back as NO_TRIANGLE.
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
    let mut p = passes();
    let (w, h) = (ids.len() * 4, 8);
    p.prepare(w, h, DepthFormat::Depth24, ValueFormat::R32F)
        .unwrap();
    let mut s = TriangleStream::default();
    // One 4-pixel-wide column per ID over the lower 4 rows; the upper half
    // stays clear. Column edges sit on pixel edges, never on pixel centres.
    for (k, &id) in ids.iter().enumerate() {
        let x0 = -1.0 + 2.0 * (4 * k) as f32 / w as f32;
        let x1 = -1.0 + 2.0 * (4 * k + 4) as f32 / w as f32;
        rect(&mut s, [x0, x1, -1.0, 0.0], 0.0, id, 0.0);
    }
    p.upload(&s).unwrap();
    p.id_pass(&Mat4::IDENTITY, PassState::ENTRY).unwrap();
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
        let mut p = passes();
        p.prepare(8, 8, format, ValueFormat::R32F).unwrap();
        for z_ndc in [0.2f32, -0.7, 0.999_99, 0.123_456_7] {
            let mut s = TriangleStream::default();
            rect(&mut s, [-1.0, 1.0, -1.0, 1.0], z_ndc, 5, 0.0);
            p.upload(&s).unwrap();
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
        let mut p = passes();
        p.prepare(4, 4, DepthFormat::Depth24, ValueFormat::R32F)
            .unwrap();
        let mut s = TriangleStream::default();
        rect(&mut s, [-1.0, 1.0, -1.0, 1.0], 0.0, 0, value);
        p.upload(&s).unwrap();
        p.value_pass(&Mat4::IDENTITY, PassState::ENTRY).unwrap();
        assert!(
            p.values.iter().all(|&v| v == value),
            "R32F {value}: {:?}",
            &p.values[..2]
        );
    }
    let mut p = passes();
    p.scalar_range = (-2.0, 6.0);
    p.prepare(4, 4, DepthFormat::Depth24, ValueFormat::Unorm8)
        .unwrap();
    for value in [-2.0f32, -1.3, 0.0, 2.71, 6.0, 9.0] {
        let mut s = TriangleStream::default();
        rect(&mut s, [-1.0, 1.0, -1.0, 1.0], 0.0, 0, value);
        p.upload(&s).unwrap();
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
    let mut p = passes();
    p.prepare(8, 8, DepthFormat::Depth24, ValueFormat::R32F)
        .unwrap();
    let mut s = TriangleStream::default();
    rect(&mut s, [-1.0, 1.0, -1.0, 1.0], -0.5, 1, 0.0); // near, CCW
    rect(&mut s, [-1.0, 1.0, -1.0, 1.0], 0.5, 2, 0.0); // far, CCW
                                                       // The far quad again, wound clockwise.
    rect(&mut s, [-1.0, 1.0, -1.0, 1.0], 0.8, 3, 0.0);
    let n = s.indices.len();
    let cw: Vec<u32> = s.indices[n - 6..]
        .chunks(3)
        .flat_map(|c| [c[0], c[2], c[1]])
        .collect();
    s.indices.truncate(n - 6);
    s.indices.extend(cw);
    p.upload(&s).unwrap();
    for (state, expected) in [
        (PassState::ENTRY, 1),   // CCW kept, nearest
        (PassState::REENTRY, 2), // CCW kept, farthest
        (PassState::EXIT, 3),    // only the CW one remains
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

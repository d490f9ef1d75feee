//! What the driver is, what it offers past the renderer's floor (OpenGL 3.3
//! core, GLSL 3.30) and what of that the renderer uses: `curvipeel info`,
//! `--stats`' `gl` key, and the limits the renderer checks an image against.
//!
//! The floor is what every pass needs (framebuffer objects with an R32F and
//! an R32UI attachment, `glClearBuffer`, integer vertex attributes and
//! `flat` outputs, `gl_VertexID`, `texelFetch`, `glProvokingVertex`): GL 3.3
//! core has all of it. Past it, one entry point is used where the driver
//! offers it, with a fallback that gives the same bits ([`GlFeatures`]); the
//! shaders are GLSL 3.30 everywhere (the ID is packed with shifts and masks,
//! not GLSL 4.00's `unpackUnorm4x8`; the re-pass samplers get their units
//! from `glUniform1i`, not GLSL 4.20's `layout(binding)`).

use super::rasterizer::Rasterizer;
use glow::HasContext;

/// The context the renderer asks EGL for: its floor.
pub const FLOOR: (u32, u32) = (3, 3);

/// `CURVIPEEL_GL_FLOOR=1`: use the 3.3 fallbacks even where the driver
/// offers more (a check that they give the same bits, tests/gl_floor.rs).
pub const FLOOR_VARIABLE: &str = "CURVIPEEL_GL_FLOOR";

/// The features past GL 3.3 the renderer can use, each found (offered by
/// the driver) or used (found, and not turned off by `CURVIPEEL_GL_FLOOR`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct GlFeatures {
    /// glTexStorage2D (GL 4.2, ARB_texture_storage) allocates the two
    /// re-pass textures; the fallback is glTexImage2D with no data. Either
    /// way the one level is written whole with glTexSubImage2D before any
    /// pass samples it, so the bits are the same.
    pub texture_storage: bool,
    /// The shader-storage limits (GL 4.3, ARB_shader_storage_buffer_object),
    /// queried for `info` only: the renderer uses no shader storage.
    pub shader_storage: bool,
}

impl GlFeatures {
    /// What a context of `version` with `extensions` offers.
    pub fn offered(gl: &glow::Context) -> GlFeatures {
        let v = gl.version();
        let at_least = |major: u32, minor: u32| (v.major, v.minor) >= (major, minor);
        let ext = gl.supported_extensions();
        GlFeatures {
            texture_storage: at_least(4, 2) || ext.contains("GL_ARB_texture_storage"),
            shader_storage: at_least(4, 3) || ext.contains("GL_ARB_shader_storage_buffer_object"),
        }
    }

    /// None of them: the GL 3.3 core fallbacks.
    pub const FLOOR: GlFeatures = GlFeatures {
        texture_storage: false,
        shader_storage: false,
    };

    /// Whether `CURVIPEEL_GL_FLOOR` asks for the fallbacks (any value but
    /// empty or 0).
    pub fn floor_forced() -> bool {
        std::env::var(FLOOR_VARIABLE).is_ok_and(|v| !v.is_empty() && v != "0")
    }
}

/// What the driver is and the limits the renderer relies on.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct GlInfo {
    pub vendor: String,
    pub renderer: String,
    pub version: String,
    pub shading_language_version: String,
    /// Which EGL path gave the display.
    pub platform: String,
    /// The context asked of EGL ("OpenGL 3.3 core"); the driver may give a
    /// newer one (`version`).
    pub requested: String,
    /// The Mesa rasteriser `renderer` names (llvmpipe, softpipe), if any.
    pub rasterizer: Option<Rasterizer>,
    /// Largest colour/depth renderbuffer side (bounds the image size).
    pub max_renderbuffer_size: i32,
    /// Largest viewport (width, height), also bounds the image size.
    pub max_viewport_dims: [i32; 2],
    pub max_texture_size: i32,
    /// Shader-storage limits where the driver has shader storage (GL 4.3);
    /// informative only, the renderer uses none.
    pub max_shader_storage_block_size: Option<i64>,
    pub max_fragment_shader_storage_blocks: Option<i32>,
    /// Sub-pixel precision of the rasteriser (vertex snapping, §4.2 accuracy).
    pub subpixel_bits: i32,
    /// The features past GL 3.3 the driver offers, and those used.
    pub features_found: GlFeatures,
    pub features_used: GlFeatures,
}

impl GlInfo {
    /// Largest image side the renderer can honour.
    pub fn max_image_size(&self) -> usize {
        self.max_renderbuffer_size
            .min(self.max_viewport_dims[0])
            .min(self.max_viewport_dims[1])
            .max(0) as usize
    }

    pub(super) fn query(gl: &glow::Context, platform: &str, used: GlFeatures) -> GlInfo {
        let found = GlFeatures::offered(gl);
        let renderer;
        // SAFETY: plain queries on the current context. GL_MAX_VIEWPORT_DIMS
        // returns two values and goes through the slice variant: the scalar
        // one writes past its single i32 (observed segfault, notes §4). The
        // shader-storage enums are queried only where the driver has them
        // (an unknown enum is GL_INVALID_ENUM).
        unsafe {
            let mut viewport = [0i32; 2];
            gl.get_parameter_i32_slice(glow::MAX_VIEWPORT_DIMS, &mut viewport);
            let (ssbo_size, ssbo_blocks) = if found.shader_storage {
                let mut size = [0i64; 1];
                gl.get_parameter_i64_slice(glow::MAX_SHADER_STORAGE_BLOCK_SIZE, &mut size);
                (
                    Some(size[0]),
                    Some(gl.get_parameter_i32(glow::MAX_FRAGMENT_SHADER_STORAGE_BLOCKS)),
                )
            } else {
                (None, None)
            };
            renderer = gl.get_parameter_string(glow::RENDERER);
            GlInfo {
                vendor: gl.get_parameter_string(glow::VENDOR),
                rasterizer: Rasterizer::of_renderer(&renderer),
                renderer,
                version: gl.get_parameter_string(glow::VERSION),
                shading_language_version: gl.get_parameter_string(glow::SHADING_LANGUAGE_VERSION),
                platform: platform.to_string(),
                requested: format!("OpenGL {}.{} core", FLOOR.0, FLOOR.1),
                max_renderbuffer_size: gl.get_parameter_i32(glow::MAX_RENDERBUFFER_SIZE),
                max_viewport_dims: viewport,
                max_texture_size: gl.get_parameter_i32(glow::MAX_TEXTURE_SIZE),
                max_shader_storage_block_size: ssbo_size,
                max_fragment_shader_storage_blocks: ssbo_blocks,
                subpixel_bits: gl.get_parameter_i32(glow::SUBPIXEL_BITS),
                features_found: found,
                features_used: GlFeatures {
                    texture_storage: found.texture_storage && used.texture_storage,
                    shader_storage: found.shader_storage && used.shader_storage,
                },
            }
        }
    }
}

fn found_used(found: bool, used: bool, fallback: &str) -> String {
    match (found, used) {
        (true, true) => "found, used".into(),
        (true, false) => format!("found, not used ({FLOOR_VARIABLE}): {fallback}"),
        (false, _) => format!("not offered: {fallback}"),
    }
}

fn or_none<T: std::fmt::Display>(v: Option<T>) -> String {
    v.map_or("(no shader storage)".into(), |v| v.to_string())
}

impl std::fmt::Display for GlInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (found, used) = (&self.features_found, &self.features_used);
        let rows: [(&str, String); 16] = [
            ("GL_VENDOR", self.vendor.clone()),
            ("GL_RENDERER", self.renderer.clone()),
            ("GL_VERSION", self.version.clone()),
            (
                "GL_SHADING_LANGUAGE_VERSION",
                self.shading_language_version.clone(),
            ),
            ("EGL display", self.platform.clone()),
            (
                "context asked",
                format!("{} (the renderer's floor)", self.requested),
            ),
            (
                "rasteriser",
                self.rasterizer
                    .map_or("(not a Mesa software rasteriser)".into(), |r| {
                        r.name().to_string()
                    }),
            ),
            (
                "GL_MAX_RENDERBUFFER_SIZE",
                self.max_renderbuffer_size.to_string(),
            ),
            (
                "GL_MAX_VIEWPORT_DIMS",
                format!(
                    "{} x {}",
                    self.max_viewport_dims[0], self.max_viewport_dims[1]
                ),
            ),
            ("GL_MAX_TEXTURE_SIZE", self.max_texture_size.to_string()),
            (
                "GL_MAX_SHADER_STORAGE_BLOCK_SIZE",
                or_none(self.max_shader_storage_block_size),
            ),
            (
                "GL_MAX_FRAGMENT_SHADER_STORAGE_BLOCKS",
                or_none(self.max_fragment_shader_storage_blocks),
            ),
            ("GL_SUBPIXEL_BITS", self.subpixel_bits.to_string()),
            (
                "glTexStorage2D (GL 4.2)",
                found_used(
                    found.texture_storage,
                    used.texture_storage,
                    "glTexImage2D for the re-pass textures, the same bits",
                ),
            ),
            (
                "shader storage (GL 4.3)",
                match found.shader_storage {
                    true => "found, its limits queried for this list only".into(),
                    false => "not offered (the renderer uses none)".into(),
                },
            ),
            (
                "shaders",
                "#version 330 core (IDs packed with shifts and masks, sampler units from \
                 glUniform1i)"
                    .into(),
            ),
        ];
        for (i, (name, value)) in rows.iter().enumerate() {
            let end = if i + 1 == rows.len() { "" } else { "\n" };
            write!(f, "{name:<38} {value}{end}")?;
        }
        Ok(())
    }
}

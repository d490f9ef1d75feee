//! GL plumbing, kept apart from the algorithm: the process-wide EGL display
//! ([`display`]), the headless context ([`context`]) on OpenGL 3.3 core, what the driver offers past that and
//! what is used ([`info`]), Mesa's software rasteriser of choice
//! ([`rasterizer`]), GLSL programs ([`shader`]), the re-passes' textures
//! ([`texture`]) and the offscreen framebuffer with its readback helpers
//! ([`framebuffer`]). The passes that draw the
//! paper's triangle lists are in `peel::passes`.

pub mod context;
pub mod display;
pub mod framebuffer;
pub mod info;
pub mod rasterizer;
pub mod shader;
pub mod texture;

pub use context::{check_gl, GlContext, ShareGroup, DEBIAN_PACKAGES};
pub use framebuffer::{Attachment, OffscreenTarget, Region, NO_TRIANGLE};
pub use info::{GlFeatures, GlInfo};
pub use rasterizer::Rasterizer;
pub use shader::Program;

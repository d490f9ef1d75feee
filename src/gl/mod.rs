//! GL plumbing, kept apart from the algorithm: the headless EGL context
//! ([`context`]), GLSL programs ([`shader`]) and the offscreen framebuffer
//! with its readback helpers ([`framebuffer`]). The passes that draw the
//! paper's triangle lists are in `peel::passes`.

pub mod context;
pub mod framebuffer;
pub mod shader;

pub use context::{check_gl, GlContext, GlInfo, ShareGroup, DEBIAN_PACKAGES};
pub use framebuffer::{Attachment, OffscreenTarget, Region, NO_TRIANGLE};
pub use shader::Program;

//! GLSL programs: compile, link, and report the driver's log on failure.
//! Shader sources live in `glsl/` and are embedded with `include_str!`.

use super::context::check_gl;
use crate::error::{Error, Result};
use glow::HasContext;

/// A linked program; deleted with its context.
#[derive(Clone, Copy, Debug)]
pub struct Program {
    pub program: glow::Program,
}

impl Program {
    /// Compiles `vertex` and `fragment` (named for error messages) and links them.
    pub fn new(gl: &glow::Context, name: &str, vertex: &str, fragment: &str) -> Result<Program> {
        // SAFETY: plain GL object creation on the current context; every
        // object is checked before use and deleted on failure.
        unsafe {
            let program = gl
                .create_program()
                .map_err(|e| Error::Gl(format!("{name}: glCreateProgram: {e}")))?;
            let mut shaders = Vec::new();
            for (kind, source, stage) in [
                (glow::VERTEX_SHADER, vertex, "vertex"),
                (glow::FRAGMENT_SHADER, fragment, "fragment"),
            ] {
                let shader = gl
                    .create_shader(kind)
                    .map_err(|e| Error::Gl(format!("{name}: glCreateShader: {e}")))?;
                gl.shader_source(shader, source);
                gl.compile_shader(shader);
                if !gl.get_shader_compile_status(shader) {
                    let log = gl.get_shader_info_log(shader);
                    gl.delete_shader(shader);
                    gl.delete_program(program);
                    return Err(Error::Gl(format!(
                        "{name}: {stage} shader does not compile: {log}"
                    )));
                }
                gl.attach_shader(program, shader);
                shaders.push(shader);
            }
            gl.link_program(program);
            for s in shaders {
                gl.detach_shader(program, s);
                gl.delete_shader(s);
            }
            if !gl.get_program_link_status(program) {
                let log = gl.get_program_info_log(program);
                gl.delete_program(program);
                return Err(Error::Gl(format!("{name}: program does not link: {log}")));
            }
            check_gl(gl, name)?;
            Ok(Program { program })
        }
    }

    /// Location of a uniform the program must have.
    pub fn uniform(&self, gl: &glow::Context, name: &str) -> Result<glow::UniformLocation> {
        // SAFETY: a query on a linked program.
        unsafe { gl.get_uniform_location(self.program, name) }
            .ok_or_else(|| Error::Gl(format!("uniform {name} missing from program")))
    }
}

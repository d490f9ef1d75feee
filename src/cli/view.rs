//! `curvipeel view`: a window to step through one frame (the library's
//! `harness::view`); only flags here.

use super::trace::{load, SceneArgs};
use curvipeel::harness::view::{self, ViewOptions};
use curvipeel::{Error, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ViewArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Window pixels per image pixel (a whole number keeps every texel exact).
    #[arg(long, default_value_t = 4)]
    scale: u32,
    /// Replay this script of events (key NAME, drag DX DY, scroll N, screenshot PATH, quit; one per line) instead of waiting for input only.
    #[arg(long, value_name = "FILE")]
    script: Option<PathBuf>,
}

pub fn run(args: ViewArgs) -> Result<()> {
    if !(1..=16).contains(&args.scale) {
        return Err(Error::argument(
            "--scale",
            "a whole number from 1 to 16",
            args.scale.to_string(),
        ));
    }
    let script = match &args.script {
        None => None,
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
            Some(view::parse_script(&text, path)?)
        }
    };
    let (scene, config) = load(&args.scene)?;
    view::run(ViewOptions {
        grid: scene.grid,
        config,
        transfer: scene.transfer,
        scale: args.scale,
        script,
        seams: args.scene.seams.mode()?,
    })
}

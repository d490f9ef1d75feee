//! `curvipeel info`: what the GL driver is and the limits the renderer
//! relies on (image size, triangle-ID storage, sub-pixel precision).
use curvipeel::gl::GlContext;
use curvipeel::Result;

#[derive(clap::Args)]
pub struct InfoArgs {
    /// Print the information as JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    gl: super::common::GlArgs,
}

pub fn run(args: InfoArgs) -> Result<()> {
    args.gl.apply()?;
    let context = GlContext::new()?;
    let info = context.info();
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(info).expect("GlInfo serialises")
        );
    } else {
        println!("{info}");
        println!(
            "largest image side                 {}",
            info.max_image_size()
        );
    }
    Ok(())
}

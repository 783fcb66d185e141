//! `whitted merge`: the parts of a frame (`render --crop`, `--tile`) joined into the whole
//! (`whitted::output::merge`).

use std::path::PathBuf;

/// Join parts rendered with --crop or --tile into the whole image, bit for bit the image a
/// whole-frame render writes. The parts must cover the frame exactly once, in one format.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  whitted merge part-*.png -o frame.png
  parallel whitted render scene.toml --tile {}/8 -o part-{}.exr ::: $(seq 8) && whitted merge part-*.exr -o frame.exr")]
pub struct Args {
    /// The parts (.png or .exr, as the output).
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// The merged image: .png for PNG parts, .exr for EXR parts.
    #[arg(short, long)]
    output: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let m = whitted::output::merge::merge(&a.parts, &a.output)?;
    eprintln!("{} parts -> {} ({}x{})", m.parts, a.output.display(), m.width, m.height);
    Ok(())
}

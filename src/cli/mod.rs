//! The subcommands, one module each (as cargo's `commands/*.rs`): its arguments
//! (`#[derive(clap::Args)] struct Args`, with their help) and its `run`; `main.rs` holds the
//! command line around them. What several share is here: loading a scene (its warnings on
//! stderr), the size, samples, depth and precision overrides, and the value parsers.

pub mod accuracy;
pub mod bench;
pub mod diff;
pub mod info;
pub mod merge;
pub mod parity;
pub mod render;

use std::path::PathBuf;

use std::str::FromStr;

use anyhow::{Context, bail};
use clap::ValueEnum;
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use strum::{EnumMessage, VariantArray};
use whitted::scene::{self, Precision, Scene};

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    /// The GPU kernel when wgpu finds an adapter, else the CPU reference (with a notice).
    Auto,
    /// The f64 CPU reference tracer.
    Cpu,
    /// The WGSL kernel; an error if there is no adapter.
    Gpu,
}

/// The value parser of one of the library's enums by its one spelling (strum's, as the scene
/// file writes it): the possible values are its `VARIANTS`, each with its `message`, where it has
/// one, as its help.
pub fn spelled<T>() -> impl TypedValueParser<Value = T>
where
    T: Copy + Send + Sync + 'static + FromStr + Into<&'static str> + VariantArray + EnumMessage,
{
    let values = T::VARIANTS.iter().map(|&v| PossibleValue::new(v.into()).help(v.get_message()));
    PossibleValuesParser::new(values).map(|name| name.parse().unwrap_or_else(|_| unreachable!("{name} is a variant")))
}

pub fn default_scenes() -> anyhow::Result<Vec<PathBuf>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes");
    scene::scene_files(&dir).with_context(|| format!("listing {}", dir.display()))
}

pub fn load(path: &std::path::Path) -> anyhow::Result<Scene> {
    load_with(path, &scene::LoadOptions::default())
}

/// `load` with options that change what the loader builds (`render --segments`).
pub fn load_with(path: &std::path::Path, options: &scene::LoadOptions) -> anyhow::Result<Scene> {
    let s = scene::load_file_with(path, options)?;
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    Ok(s)
}

/// `--max-depth`: a depth, or `auto`.
#[derive(Clone, Copy)]
pub enum Depth {
    Fixed(u32),
    Auto,
}

pub fn parse_depth(arg: &str) -> Result<Depth, String> {
    if arg == "auto" {
        return Ok(Depth::Auto);
    }
    match arg.parse::<u32>() {
        Ok(d) if d as i64 <= scene::MAX_DEPTH => Ok(Depth::Fixed(d)),
        _ => Err(format!("must be an integer in 0..={} or \"auto\"", scene::MAX_DEPTH)),
    }
}

/// `--crop X0,Y0,X1,Y1`: four pixel coordinates (checked against the frame once its size is
/// known).
pub fn parse_crop(arg: &str) -> Result<[u32; 4], String> {
    let v: Vec<u32> = arg
        .split(',')
        .map(|v| v.trim().parse::<u32>())
        .collect::<Result<_, _>>()
        .map_err(|_| "must be four pixel coordinates X0,Y0,X1,Y1 (ends exclusive), e.g. 0,0,64,32".to_string())?;
    v.try_into().map_err(|_| "must be four pixel coordinates X0,Y0,X1,Y1 (ends exclusive), e.g. 0,0,64,32".into())
}

/// `--tile I/N`: the I-th of N bands, I from 1.
pub fn parse_tile(arg: &str) -> Result<(u32, u32), String> {
    let bad = || "must be I/N, the I-th of N bands with I from 1 to N, e.g. 2/8".to_string();
    let (i, n) = arg.split_once('/').ok_or_else(bad)?;
    let (i, n) = (i.trim().parse::<u32>().map_err(|_| bad())?, n.trim().parse::<u32>().map_err(|_| bad())?);
    if n == 0 || i == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

/// The scenes `parity` and `accuracy` take, and the size they render them at (64 rows unless
/// told; `accuracy` changes the default to 128).
#[derive(clap::Args)]
pub struct ScenesAt {
    #[arg(required = true)]
    pub scenes: Vec<PathBuf>,
    /// Image width (default: from the height and the scene's aspect ratio).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height; the scene's camera keeps its field of view.
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub height: u32,
}

/// What the command line overrides of a scene's `[render]` settings: `render`'s options, which
/// `parity` fills in from its own.
#[derive(Clone, Copy, Default, clap::Args)]
pub struct Overrides {
    /// Image width; alone, the height follows the scene's aspect ratio. The camera keeps
    /// its field of view.
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height; alone, the width follows the scene's aspect ratio.
    #[arg(long)]
    pub height: Option<u32>,
    /// Samples per pixel.
    #[arg(long)]
    pub samples: Option<u32>,
    /// Reflection depth, or `auto`: depth 1000 with the certified bail-out (unless --bailout
    /// or the scene gives one, the threshold that moves no displayed pixel by more than 1/255
    /// under the scene's gamma: 3.0e-4 for srgb, 1/255 for gamma 1), so each path stops where it
    /// can no longer change its pixel by more than that.
    #[arg(long, value_parser = parse_depth)]
    pub max_depth: Option<Depth>,
    /// Certified bail-out threshold in linear radiance: a path stops where the most its
    /// remaining bounces could add is below it, so every pixel stays within it of the exact
    /// render (0: off, the exact render).
    #[arg(long, allow_negative_numbers = true)]
    pub bailout: Option<f64>,
    /// Precision of the GPU kernel's geometry (rays, intersections, hit points, offsets);
    /// shading stays f32. f64 needs an adapter with f64 shaders. The CPU reference is f64
    /// throughout either way.
    #[arg(long, value_parser = spelled::<Precision>())]
    pub precision: Option<Precision>,
    /// Where each pixel's samples lie (default: the scene's `render.sampler`).
    #[arg(long, value_parser = spelled::<scene::SamplerKind>())]
    pub sampler: Option<scene::SamplerKind>,
    /// How secondary rays leave a surface (default: the scene's `render.ray_offset`).
    #[arg(long, value_parser = spelled::<scene::RayOffset>())]
    pub ray_offset: Option<scene::RayOffset>,
}

pub fn apply_overrides(s: &mut Scene, o: Overrides) -> anyhow::Result<()> {
    let Overrides { width, height, samples, max_depth, bailout, precision, sampler, ray_offset } = o;
    if let Some(p) = precision {
        s.render.precision = p;
    }
    if let Some(k) = sampler {
        s.render.sampler = k;
    }
    if let Some(o) = ray_offset {
        s.render.ray_offset = o;
    }
    let side = 1..=scene::MAX_IMAGE_SIDE as u32;
    for (name, v) in [("--width", width), ("--height", height)] {
        if let Some(v) = v
            && !side.contains(&v)
        {
            bail!("{name} {v}: must lie in 1..={}", scene::MAX_IMAGE_SIDE);
        }
    }
    // One side alone keeps the scene's aspect ratio (rounded, at least one pixel); both give
    // exactly that size.
    let aspect = s.render.width as f64 / s.render.height as f64;
    let size = match (width, height) {
        (Some(w), Some(h)) => Some((w, h)),
        (Some(w), None) => Some((w, ((w as f64 / aspect).round() as u32).clamp(1, scene::MAX_IMAGE_SIDE as u32))),
        (None, Some(h)) => Some((s.width_for_height(h).min(scene::MAX_IMAGE_SIDE as u32), h)),
        (None, None) => None,
    };
    if let Some((w, h)) = size {
        s.resize(w, h);
    }
    if let Some(n) = samples {
        scene::check_samples(n).map_err(|e| anyhow::anyhow!("--samples: {e}"))?;
        s.render.samples = n;
    }
    match max_depth {
        Some(Depth::Fixed(d)) => {
            s.render.max_depth = d;
            s.render.depth_auto = false;
        }
        Some(Depth::Auto) => {
            if s.has_transmission() {
                bail!(
                    "--max-depth auto traces to depth 1000, and a scene with a transparent or dielectric material splits its paths there (deeper than the kernel's stack of pending rays, with a bail-out bound that grows at each split); give a depth"
                );
            }
            s.render.max_depth = scene::MAX_DEPTH as u32;
            // The scene's own bail-out where it gives one, else the auto default.
            if !s.render.depth_auto && s.render.bailout == 0.0 {
                s.render.bailout = scene::auto_bailout(s.render.gamma);
            }
            s.render.depth_auto = true;
        }
        None => {}
    }
    if let Some(b) = bailout {
        if !(b.is_finite() && b >= 0.0) {
            bail!("--bailout {b}: must be a finite number >= 0");
        }
        if b == 0.0 && s.render.depth_auto {
            bail!("--bailout 0 with max_depth auto would trace every path to depth {}; give a depth", scene::MAX_DEPTH);
        }
        s.render.bailout = b;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::{Args, FromArgMatches};

    fn parse<A: Args + FromArgMatches>(args: &[&str]) -> A {
        let m = A::augment_args(clap::Command::new("whitted")).try_get_matches_from(args).unwrap();
        A::from_arg_matches(&m).unwrap()
    }

    /// `ScenesAt`'s height defaults to 64 rows for `parity` and, changed, to 128 for `accuracy`.
    #[test]
    fn each_command_has_its_default_height() {
        assert_eq!(parse::<super::parity::Args>(&["parity", "a.toml"]).at.height, 64);
        assert_eq!(parse::<super::accuracy::Args>(&["accuracy", "a.toml"]).at.height, 128);
        assert_eq!(parse::<super::accuracy::Args>(&["accuracy", "a.toml", "--height", "9"]).at.height, 9);
    }
}

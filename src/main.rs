//! The `whitted` command line: render a scene, describe a scene.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::{Parser, Subcommand, ValueEnum};
use whitted::scene::{self, Features, Scene};

#[derive(Parser)]
#[command(name = "whitted", version, about = "A Whitted ray tracer: one WGSL compute kernel, an f64 CPU reference")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Backend {
    Cpu,
    Gpu,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to a PNG (tone-mapped, 8-bit) or EXR (linear radiance).
    Render {
        scene: PathBuf,
        /// Output image: .png or .exr.
        #[arg(short, long)]
        output: PathBuf,
        #[arg(long, value_enum, default_value = "cpu")]
        backend: Backend,
        /// Image width; the camera keeps its field of view.
        #[arg(long)]
        width: Option<u32>,
        #[arg(long)]
        height: Option<u32>,
        /// Samples per pixel.
        #[arg(long)]
        samples: Option<u32>,
        #[arg(long)]
        max_depth: Option<u32>,
        /// Print the render statistics as one JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Object, light and material counts, bounds, and the effects a scene uses.
    Info { scene: PathBuf },
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Render { scene, output, backend, width, height, samples, max_depth, json } => {
            let mut s = load(&scene)?;
            apply_overrides(&mut s, width, height, samples, max_depth)?;
            if backend == Backend::Gpu {
                bail!("the GPU back end is not built yet; use --backend cpu");
            }
            let start = Instant::now();
            let (film, counts) = whitted::cpu::render(&s);
            let wall_ms = start.elapsed().as_secs_f64() * 1e3;
            film.save(&output, &s.render).with_context(|| format!("writing {}", output.display()))?;
            let r = &s.render;
            if json {
                let stats = serde_json::json!({
                    "adapter": "cpu reference (f64)",
                    "backend": "cpu",
                    "width": r.width,
                    "height": r.height,
                    "samples": r.samples,
                    "max_depth": r.max_depth,
                    "gpu_ms": null,
                    "wall_ms": wall_ms,
                    "rays": counts,
                });
                println!("{stats}");
            } else {
                eprintln!(
                    "cpu reference: {}x{}, {} spp, depth {}: {:.1} ms, {} rays ({:.2} M rays/s), {} non-finite samples -> {}",
                    r.width,
                    r.height,
                    r.samples,
                    r.max_depth,
                    wall_ms,
                    counts.total(),
                    counts.total() as f64 / wall_ms / 1e3,
                    counts.nonfinite,
                    output.display()
                );
            }
        }
        Command::Info { scene } => {
            let s = load(&scene)?;
            print_info(&scene, &s);
        }
    }
    Ok(())
}

fn load(path: &std::path::Path) -> anyhow::Result<Scene> {
    let s = scene::load_file(path)?;
    for w in &s.warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok(s)
}

fn apply_overrides(
    s: &mut Scene,
    width: Option<u32>,
    height: Option<u32>,
    samples: Option<u32>,
    max_depth: Option<u32>,
) -> anyhow::Result<()> {
    let side = 1..=scene::MAX_IMAGE_SIDE as u32;
    for (name, v) in [("--width", width), ("--height", height)] {
        if let Some(v) = v
            && !side.contains(&v)
        {
            bail!("{name} {v}: must lie in 1..={}", scene::MAX_IMAGE_SIDE);
        }
    }
    if width.is_some() || height.is_some() {
        let w = width.unwrap_or(s.render.width);
        let h = height.unwrap_or(s.render.height);
        s.resize(w, h);
    }
    if let Some(n) = samples {
        if n == 0 || n as i64 > scene::MAX_SAMPLES {
            bail!("--samples {n}: must lie in 1..={}", scene::MAX_SAMPLES);
        }
        s.render.samples = n;
    }
    if let Some(d) = max_depth {
        if d as i64 > scene::MAX_DEPTH {
            bail!("--max-depth {d}: must be at most {}", scene::MAX_DEPTH);
        }
        s.render.max_depth = d;
    }
    Ok(())
}

fn print_info(path: &std::path::Path, s: &Scene) {
    let f = Features::of(s);
    println!("scene:      {}", path.display());
    println!(
        "image:      {}x{}, {} spp ({:?}), max depth {}",
        s.render.width, s.render.height, s.render.samples, s.render.sampler, s.render.max_depth
    );
    println!(
        "objects:    {} ({} spheres, {} planes, {} triangles)",
        s.object_count(),
        s.spheres.len(),
        s.planes.len(),
        s.triangles.len()
    );
    println!("lights:     {} (+ ambient {:?})", s.lights.len(), s.ambient.to_array());
    println!("materials:  {}", s.materials.len());
    match s.bounds() {
        Some((lo, hi)) => println!("bounds:     {:?} .. {:?} (planes excluded)", lo.to_array(), hi.to_array()),
        None => println!("bounds:     unbounded (planes only)"),
    }
    println!("effects:    {}", f.effect_names().join(", "));
    println!("depth used: {}", f.effective_depth);
}

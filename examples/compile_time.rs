//! How long the adapter takes to build the kernel's pipeline for a scene, and what in the source
//! that time goes to: it builds the specialised kernel `whitted render` would build for SCENE,
//! optionally with override constants replaced and pieces of source swapped out, and prints the
//! milliseconds `create_compute_pipeline` took and the process's peak resident memory. Mesa's
//! shader cache (~/.cache/mesa_shader_cache*) does not key on the source lavapipe spends the
//! time on, so a second run measures the same work (docs/lavapipe.md, "Time and memory to the
//! first image").
//!
//! ```sh
//! cargo run --release --example compile_time -- scenes/four_orbs.toml
//! cargo run --release --example compile_time -- scenes/four_orbs.toml --unpruned
//! cargo run --release --example compile_time -- scenes/four_orbs.toml HAS_SPECULAR=0
//! cargo run --release --example compile_time -- scenes/four_orbs.toml --unpruned \
//!     'src:l += throughput * direct(Surface(h, wo, n, m), counts);@@l += throughput;'
//! ```
//!
//! `NAME=VALUE` replaces an override constant; `src:FROM@@TO` replaces every FROM in the source
//! by TO (FROM must occur); `--unpruned` compiles the whole source, without
//! `shader::prune_register_fans`.

use std::time::Instant;

use whitted::Kernel;
use whitted::gpu::{Renderer, shader};

fn peak_rss_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kb = status.lines().find_map(|l| l.strip_prefix("VmHWM:")).and_then(|v| v.split_whitespace().next());
    kb.and_then(|k| k.parse::<f64>().ok()).map_or(f64::NAN, |k| k / 1024.0)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(scene_path) = args.first() else {
        eprintln!("usage: compile_time SCENE [--unpruned] [NAME=VALUE...] ['src:FROM@@TO'...]");
        std::process::exit(2);
    };
    let mut scene = whitted::load_file(std::path::Path::new(scene_path)).unwrap_or_else(|e| panic!("{e}"));
    scene.resize(64, 64);
    let started = Instant::now();
    let renderer = Renderer::new().unwrap_or_else(|e| panic!("{e}"));
    println!(
        "adapter and device: {:.0} ms; peak resident {:.0} MB",
        started.elapsed().as_secs_f64() * 1e3,
        peak_rss_mb()
    );
    let ctx = renderer.context();
    let mut constants: Vec<(String, f64)> = renderer
        .kernel_constants(&scene, Kernel::Specialised)
        .unwrap_or_else(|e| panic!("{e}"))
        .into_iter()
        .map(|(n, v)| (n.to_string(), v))
        .collect();
    let mut source = None;
    for arg in &args[1..] {
        if arg == "--unpruned" {
            source = Some(shader::kernel_source());
        } else if let Some(edit) = arg.strip_prefix("src:") {
            let (from, to) = edit.split_once("@@").expect("src:FROM@@TO");
            let s = source.get_or_insert_with(shader::kernel_source);
            assert!(s.contains(from), "the source has no `{from}`");
            *s = s.replace(from, to);
        } else {
            let (name, value) = arg.split_once('=').expect("NAME=VALUE");
            constants.retain(|(n, _)| n != name);
            constants.push((name.to_string(), value.parse().expect("a number")));
        }
    }
    let c: Vec<(&str, f64)> = constants.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let source = source.unwrap_or_else(|| shader::kernel_source_for(whitted::scene::Precision::F32, &c));
    let started = Instant::now();
    let module = ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("compile_time"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let _pipeline = ctx.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("compile_time"),
        layout: None,
        module: &module,
        entry_point: Some(shader::ENTRY_POINT),
        compilation_options: wgpu::PipelineCompilationOptions { constants: &c, zero_initialize_workgroup_memory: true },
        cache: None,
    });
    println!("pipeline: {:.0} ms; peak resident {:.0} MB", started.elapsed().as_secs_f64() * 1e3, peak_rss_mb());
}

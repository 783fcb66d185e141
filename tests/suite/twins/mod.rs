//! Twins tested as twins (issue 14, item 4): each WGSL function that has a Rust twin runs on the
//! GPU over a batch of inputs and is compared with its twin case by case, so that a drift in one
//! function fails the test named after it instead of moving a few pixels of a whole image.
//!
//! A test module is `shader::module_source(&[the files it needs])` plus one small file of
//! test-only entry points from tests/suite/twins/, which read cases from a storage buffer and write
//! results to another (`Kernel`). Every comparator also runs on a deliberately changed shader (a
//! `variant`, made by string replacement) or input, and must reject it (`must_fail`).
//!
//! Integer functions (sample positions, the 64-bit counters) must agree bit for bit. Floating-
//! point ones are held to bounds derived from the operations the shader performs, by running
//! error analysis (`E`): the twin's value is carried along the shader's formula in f64 with a
//! bound on how far the shader's f32 result can be from it, each operation adding the error WGSL
//! allows it. Both sides get the same inputs (f32 values, widened exactly for the twin) wherever
//! the twin's interface allows; where it takes f64 values that the kernel sees rounded (the
//! shading inputs), the rounding is part of the bound. Where a decision on the way (hit or miss,
//! which root, lit or not) is within its bound of its threshold, the two may legitimately decide
//! differently: those cases are counted, and only they may flip.
//!
//! The modules: `harness` builds and runs the kernels, `bounds` is the error analysis, and each
//! twin has its own module next to its harness file (`sampling`, `intersect`, `camera`, `shade`,
//! `refraction`, `counters`). The test here needs no GPU.

mod bounds;
mod camera;
mod counters;
mod harness;
mod intersect;
mod refraction;
mod sampling;
mod shade;

use whitted::gpu::shader;

use camera::{CAMERA, CameraCase};
use counters::COUNTERS;
use harness::module;
use intersect::{INTERSECT, PlaneCase, SphereCase, TriangleCase};
use refraction::{REFRACTION, RefractionCase};
use sampling::SAMPLING;
use shade::{SHADE, ShadeCase, ShadeOut};

// ---------------------------------------------------------------------------------------------
// Without a GPU: the harness modules validate and their structs match the Rust ones.

fn struct_size(module: &naga::Module, name: &str) -> usize {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let (handle, _) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"));
    layouter[handle].size as usize
}

#[test]
fn harness_modules_validate_and_match_the_rust_layouts() {
    use std::mem::size_of;
    let modules = [
        (vec!["sampling.wgsl"], SAMPLING, vec![]),
        (
            vec!["intersect.wgsl"],
            INTERSECT,
            vec![
                ("SphereCase", size_of::<SphereCase>()),
                ("PlaneCase", size_of::<PlaneCase>()),
                ("TriangleCase", size_of::<TriangleCase>()),
            ],
        ),
        (vec!["camera.wgsl"], CAMERA, vec![("CameraCase", size_of::<CameraCase>())]),
        (vec!["shade.wgsl"], SHADE, vec![("ShadeCase", size_of::<ShadeCase>()), ("ShadeOut", size_of::<ShadeOut>())]),
        (vec!["render.wgsl"], COUNTERS, vec![]),
        (vec!["shade.wgsl"], REFRACTION, vec![("RefractionCase", size_of::<RefractionCase>())]),
    ];
    for (roots, harness, structs) in modules {
        let source = module(&roots, harness);
        let (m, _) = shader::validate(&source).unwrap_or_else(|e| panic!("harness for {roots:?}: {e}"));
        for (name, size) in structs {
            assert_eq!(struct_size(&m, name), size, "{name}: WGSL and Rust sizes differ");
        }
    }
}

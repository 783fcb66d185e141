//! Every Rust Pod struct in `gpu::pack` has the size and member offsets naga's layouter gives
//! its WGSL twin in shaders/pack.wgsl, so the explicit `_pad` fields are checked, not trusted.

use std::mem::{offset_of, size_of};

use whitted::gpu::pack::*;
use whitted::gpu::shader::{kernel_source, validate};

/// (member name, Rust offset) for each field, in declaration order.
macro_rules! fields {
    ($t:ty: $($f:ident),* $(,)?) => {
        (size_of::<$t>(), vec![$((stringify!($f), offset_of!($t, $f))),*])
    };
}

fn wgsl_layout(module: &naga::Module, name: &str) -> (usize, Vec<(String, usize)>) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    for (handle, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name)
            && let naga::TypeInner::Struct { members, .. } = &ty.inner
        {
            let fields = members.iter().map(|m| (m.name.clone().unwrap(), m.offset as usize)).collect();
            return (layouter[handle].size as usize, fields);
        }
    }
    panic!("struct {name} not found in the kernel");
}

/// `Ok` when the Rust struct's size and (member, offset) list equal the WGSL struct's.
fn check_layout(module: &naga::Module, name: &str, rust: &(usize, Vec<(&str, usize)>)) -> Result<(), String> {
    let (size, fields) = wgsl_layout(module, name);
    let wgsl: Vec<(&str, usize)> = fields.iter().map(|(n, o)| (n.as_str(), *o)).collect();
    if rust.0 != size {
        return Err(format!("{name}: Rust size {}, WGSL size {size}", rust.0));
    }
    if rust.1 != wgsl {
        return Err(format!("{name}: members or offsets differ: Rust {:?}, WGSL {wgsl:?}", rust.1));
    }
    Ok(())
}

#[test]
fn rust_structs_match_wgsl_layouts() {
    let (module, _) = validate(&kernel_source()).unwrap();
    let cases = [
        (
            "Settings",
            fields!(GpuSettings: cam_u, pixel_size, cam_v, view_distance, cam_w, projection, background,
            max_depth, width, height, samples, sampler, grid_m, grid_n, num_spheres, num_planes, num_triangles,
            num_lights, tile_x, tile_y, tile_index, film_row, bailout, num_bvh_spheres, window_x0, window_x1,
            window_y1, bvh_refs, sample_begin, sample_end, transmits, num_quadrics, num_bvh_quadrics, flat_triangles, _pad1,
            _pad2),
        ),
        ("Sphere", fields!(GpuSphere: center, radius, material, casts_shadows, _pad0, _pad1)),
        ("Plane", fields!(GpuPlane: point, material, normal, casts_shadows)),
        ("Quadric", fields!(GpuQuadric: base, radius, axis, height, kind, material, casts_shadows, _pad0)),
        ("Triangle", fields!(GpuTriangle: v0, material, v1, casts_shadows, v2, normals, ng, _pad0)),
        ("TriNormals", fields!(GpuTriNormals: n0, n1, n2)),
        (
            "Material",
            fields!(GpuMaterial: ambient, exp, diffuse, emissive, specular, has_specular, reflect,
            reflects, emission, transmits),
        ),
        ("Light", fields!(GpuLight: position, kind, radiance, shadows)),
        (
            "BvhNode",
            fields!(whitted::gpu::bvh::GpuBvhNode: origin, exp_imask, child_base, prim_base, child_meta, lo_x, hi_x, lo_y, hi_y, lo_z, hi_z),
        ),
        ("SmallScene", fields!(GpuSmallScene: spheres, planes, lights, materials, triangles, quadrics)),
    ];
    for (name, rust) in cases {
        check_layout(&module, name, &rust).unwrap();
    }
}

/// Negative controls: the checker notices a member at the wrong offset (the same names, one
/// offset moved by 4 bytes), a struct whose trailing pad is missing, and a renamed member.
#[test]
fn a_mismatched_layout_is_caught() {
    let (module, _) = validate(&kernel_source()).unwrap();
    let sphere = fields!(GpuSphere: center, radius, material, casts_shadows, _pad0, _pad1);
    check_layout(&module, "Sphere", &sphere).unwrap();

    let mut moved = sphere.clone();
    moved.1[2].1 += 4;
    assert!(check_layout(&module, "Sphere", &moved).is_err(), "a moved offset passed");

    // Without its pads a #[repr(C)] GpuSphere is 24 bytes; WGSL rounds the struct up to its
    // 16-byte alignment, 32.
    let mut unpadded = sphere.clone();
    unpadded.0 = 24;
    unpadded.1.retain(|(n, _)| !n.starts_with("_pad"));
    assert!(check_layout(&module, "Sphere", &unpadded).is_err(), "a missing pad passed");

    let mut renamed = sphere.clone();
    renamed.1[1].0 = "radious";
    assert!(check_layout(&module, "Sphere", &renamed).is_err(), "a renamed member passed");
}

/// `load_node` in shaders/bvh.wgsl and `load_triangle` in shaders/scene.wgsl read nodes and triangles as 16-byte
/// words (x, y, z, w) and take the members from fixed places: a vec3 from a word's xyz, a u32
/// from its w. These are the places they assume.
#[test]
fn word_loads_match_the_struct_layouts() {
    let (module, _) = validate(&kernel_source()).unwrap();
    let expect = |name: &str, want: &[(&str, usize)], words: usize| {
        let (size, fields) = wgsl_layout(&module, name);
        assert_eq!(size, 16 * words, "{name} is {size} bytes, the loader reads {words} words");
        for (member, offset) in want {
            let got = fields.iter().find(|(n, _)| n == member).map(|(_, o)| *o);
            assert_eq!(got, Some(*offset), "{name}.{member}");
        }
    };
    let node = [
        ("origin", 0),
        ("exp_imask", 12),
        ("child_base", 16),
        ("prim_base", 20),
        ("child_meta", 24),
        ("lo_x", 32),
        ("hi_x", 40),
        ("lo_y", 48),
        ("hi_y", 56),
        ("lo_z", 64),
        ("hi_z", 72),
    ];
    expect("BvhNode", &node, 5);
    let tri = [("v0", 0), ("material", 12), ("v1", 16), ("casts_shadows", 28), ("v2", 32), ("normals", 44), ("ng", 48)];
    expect("Triangle", &tri, 4);
}

/// The bail-out table is uploaded as `pack::BAILOUT_ENTRIES` vec4s (`bailout::kernel_table`),
/// and the pipeline's layout asks for exactly that many bytes.
#[test]
fn the_bail_out_table_holds_one_vec4_per_depth() {
    let (module, _) = validate(&kernel_source()).unwrap();
    let (size, fields) = wgsl_layout(&module, "BailoutTable");
    assert_eq!(size, BAILOUT_ENTRIES * 16);
    assert_eq!(fields, vec![("remaining".to_string(), 0)]);
    assert_eq!(BAILOUT_ENTRIES, whitted::scene::MAX_DEPTH as usize + 1);
}

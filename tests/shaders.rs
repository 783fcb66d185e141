//! The kernel parses and validates with naga, without a GPU: as written (the general kernel)
//! and under every specialisation the host can ask for (override constants processed the way
//! wgpu processes them at pipeline creation).

use whitted::gpu::shader::{self, kernel_source, validate};

#[test]
fn kernel_parses_and_validates() {
    let src = kernel_source();
    if let Err(e) = validate(&src) {
        panic!("{}", e);
    }
}

#[test]
fn every_specialisation_validates() {
    let (module, info) = validate(&kernel_source()).unwrap();
    let flags = [
        "HAS_SPHERES",
        "HAS_PLANES",
        "HAS_TRIANGLES",
        "HAS_SMOOTH",
        "HAS_SHADOWS",
        "HAS_SPECULAR",
        "HAS_REFLECTION",
        "HAS_EMISSION",
        "ONE_SAMPLE",
    ];
    // Every override the host sets exists in the shader (a renamed override would otherwise be
    // ignored silently and leave the kernel general).
    let declared: Vec<&str> = module.overrides.iter().filter_map(|(_, o)| o.name.as_deref()).collect();
    for (name, _) in shader::constants(
        Some(&whitted::scene::Features::of(&tiny_scene())),
        whitted::scene::RayOffset::BookEpsilon,
        [1, 1, 1, 1, 1],
        true,
        &whitted::gpu::Tuning::for_adapter(wgpu::DeviceType::Cpu),
    ) {
        assert!(declared.contains(&name), "override {name} is not declared in the kernel");
    }
    for f in flags {
        assert!(declared.contains(&f), "{f} missing from the kernel");
    }
    for bits in 0u32..(1 << flags.len()) {
        let mut constants = naga::back::PipelineConstants::default();
        constants.insert("WG_X".into(), 8.0);
        constants.insert("WG_Y".into(), 8.0);
        constants.insert("ROWS_PER_INVOCATION".into(), (1 + bits % 4) as f64);
        constants.insert("BOOK_EPSILON".into(), (bits & 1) as f64);
        constants.insert("SMALL_SCENE".into(), ((bits >> 1) & 1) as f64);
        constants.insert("REGISTER_COPIES".into(), ((bits >> 3) & 1) as f64);
        // Baked-in counts (which with SMALL_SCENE put the scene in registers) on every other
        // combination; the rest keep the dynamic loops.
        if bits & 4 != 0 {
            for name in ["SPHERE_COUNT", "PLANE_COUNT", "LIGHT_COUNT", "MATERIAL_COUNT", "TRIANGLE_COUNT"] {
                constants.insert(name.into(), (bits % 5) as f64);
            }
        }
        for (i, f) in flags.iter().enumerate() {
            constants.insert(f.to_string(), ((bits >> i) & 1) as f64);
        }
        let stage = Some((naga::ShaderStage::Compute, shader::ENTRY_POINT));
        if let Err(e) = naga::back::pipeline_constants::process_overrides(&module, &info, stage, &constants) {
            panic!("specialisation {bits:08b} fails: {e:?}");
        }
    }
}

/// The kernel's private scene copies hold `UNROLL_LIMIT` of each kind; the host must not bake in
/// a larger count.
#[test]
fn unroll_limit_matches_the_kernel() {
    let (module, _) = validate(&kernel_source()).unwrap();
    let (_, c) =
        module.constants.iter().find(|(_, c)| c.name.as_deref() == Some("UNROLL_LIMIT")).expect("UNROLL_LIMIT");
    let naga::Expression::Literal(naga::Literal::U32(v)) = module.global_expressions[c.init] else {
        panic!("UNROLL_LIMIT is not a u32 literal")
    };
    assert_eq!(v, shader::UNROLL_LIMIT);
}

fn tiny_scene() -> whitted::scene::Scene {
    let text = r#"
[camera]
eye = [0, 0, 5]
look_at = [0, 0, 0]
fov = 40
[materials.m]
type = "matte"
[[objects]]
type = "sphere"
center = [0, 0, 0]
radius = 1
material = "m"
"#;
    whitted::scene::load_str(text, std::path::Path::new("tiny.toml")).unwrap()
}

/// The slots each written-out loop in `shaders/registers.wgsl` visits: for every helper
/// `reg_*_k`, the constant first arguments of its calls, in call order.
fn fan_slots(source: &str) -> std::collections::BTreeMap<String, Vec<u32>> {
    let mut slots = std::collections::BTreeMap::<String, Vec<u32>>::new();
    let mut rest = source;
    while let Some(at) = rest.find("_k(") {
        let name_start = rest[..at].rfind(|c: char| !(c.is_alphanumeric() || c == '_')).map_or(0, |i| i + 1);
        let name = &rest[name_start..at + 2];
        let args = &rest[at + 3..];
        let digits: String = args.chars().take_while(char::is_ascii_digit).collect();
        // Calls pass a literal `Nu`; the definition `fn reg_x_k(k: u32 ...` does not.
        if !digits.is_empty() && args[digits.len()..].starts_with('u') {
            slots.entry(name.to_string()).or_default().push(digits.parse().unwrap());
        }
        rest = &rest[at + 3..];
    }
    slots
}

/// lavapipe keeps the register copies in registers only if every access has a constant index,
/// so `registers.wgsl` writes each loop over them out by hand: each must visit every slot below
/// `UNROLL_LIMIT` exactly once, in order (the material chain starts from slot 0 and picks among
/// the rest).
#[test]
fn written_out_loops_visit_every_register_slot() {
    let check = |source: &str| -> Result<(), String> {
        let slots = fan_slots(source);
        let helpers = [
            "reg_copy_k",
            "reg_sphere_closest_k",
            "reg_plane_closest_k",
            "reg_triangle_closest_k",
            "reg_occludes_k",
            "reg_light_k",
            "reg_material_k",
        ];
        for helper in helpers {
            let first = if helper == "reg_material_k" { 1 } else { 0 };
            let want: Vec<u32> = (first..shader::UNROLL_LIMIT).collect();
            match slots.get(helper) {
                Some(got) if *got == want => {}
                got => return Err(format!("{helper} visits {got:?}, want {want:?}")),
            }
        }
        Ok(())
    };
    let source = shader::file("registers.wgsl").unwrap().text;
    check(source).unwrap();
    // Negative controls: a slot visited twice (and another skipped), and a fan cut short.
    assert!(check(&source.replace("reg_light_k(7u", "reg_light_k(6u")).is_err());
    assert!(check(&source.replace("reg_occludes_k(15u, ray, sh, t_max, &hit);", "")).is_err());
}

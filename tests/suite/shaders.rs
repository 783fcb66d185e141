//! The kernel parses and validates with naga, without a GPU: as written (the general kernel),
//! in f64, under every combination of the switches the host can set (override constants
//! processed the way wgpu processes them at pipeline creation), and file by file with the files
//! each one's `// Needs:` line gives, each of them needed.

use rayon::prelude::*;
use whitted::gpu::shader::{self, ShaderFile, kernel_source, kernel_source_in, validate, validate_in};
use whitted::scene::Precision;

#[test]
fn kernel_parses_and_validates() {
    let src = kernel_source();
    if let Err(e) = validate(&src) {
        panic!("{}", e);
    }
}

/// The f64 kernel is the same source with the declarations of precision.wgsl replaced: each is
/// there exactly once to be replaced, the result validates with naga's FLOAT64 capability, and
/// (the negative control) it does not validate without it, so its geometry really is f64.
#[test]
fn f64_kernel_validates_and_is_f64() {
    let text = shader::file("precision.wgsl").unwrap().text;
    for (f32, f64) in shader::PRECISION_DECLARATIONS {
        assert_eq!(text.matches(f32).count(), 1, "{f32} is not in precision.wgsl exactly once");
        assert!(!text.contains(f64));
    }
    let src = kernel_source_in(Precision::F64);
    assert!(src.contains("alias real = f64;") && !src.contains("alias real = f32;"));
    if let Err(e) = validate_in(&src, Precision::F64) {
        panic!("{e}");
    }
    let e = validate_in(&src, Precision::F32).expect_err("the f64 kernel validated without FLOAT64");
    assert!(e.message.contains("FLOAT64") || e.message.contains("f64"), "{e}");
    // And the f32 kernel needs no f64 at all.
    validate_in(&kernel_source(), Precision::F32).unwrap();
}

/// The kernel built for the driver's acceleration structures (`Accel::Driver`): accel.wgsl in
/// bvh.wgsl's place, so exactly one `bvh_closest`, none of the BVH walk, and ray queries
/// enabled; it validates with naga's RAY_QUERY capability and (the negative control) not
/// without it.
#[test]
fn driver_kernel_validates_with_ray_queries() {
    let src = shader::kernel_source_with(Precision::F32, &[], whitted::gpu::Accel::Driver);
    assert!(src.starts_with("enable wgpu_ray_query;"));
    assert_eq!(src.matches("fn bvh_closest(").count(), 1);
    assert!(!src.contains("fn load_node(") && src.contains("rayQueryProceed"));
    if let Err(e) = shader::validate_with_ray_queries(&src) {
        panic!("{e}");
    }
    assert!(validate(&src).is_err(), "the driver kernel validated without ray queries");
    let bvh = shader::kernel_source_with(Precision::F32, &[], whitted::gpu::Accel::Bvh);
    assert_eq!(bvh, shader::kernel_source_for(Precision::F32, &[]));
}

/// A kernel that cannot walk the BVH (no triangles, and no spheres or quadrics in a tree) is
/// built without the walk, which NIR would otherwise inline before removing it; one that can
/// keeps it: a tree of spheres alone, or of quadrics alone. All validate.
#[test]
fn kernels_that_cannot_walk_leave_the_walk_out() {
    let none = [("HAS_TRIANGLES", 0.0), ("BVH_SPHERES", 0.0), ("BVH_QUADRICS", 0.0)];
    let src = shader::kernel_source_for(Precision::F32, &none);
    assert!(!src.contains("fn load_node(") && src.matches("fn bvh_closest(").count() == 1);
    validate(&src).unwrap();
    for (kind, spheres, quadrics) in [("spheres", 1.0, 0.0), ("quadrics", 0.0, 1.0)] {
        let tree = [("HAS_TRIANGLES", 0.0), ("BVH_SPHERES", spheres), ("BVH_QUADRICS", quadrics)];
        let src = shader::kernel_source_for(Precision::F32, &tree);
        assert!(src.contains("fn load_node("), "a tree of {kind} lost its walk");
        validate(&src).unwrap();
    }
}

/// A kernel specialised to a transmitting scene gets a stack of exactly `STACK_DEPTH` entries
/// (`Features::stack_depth`: `max_depth` up to `STACK_SIZE`) and validates; the general kernel
/// keeps `STACK_SIZE`; a kernel without transmission has no stack at all.
#[test]
fn the_stack_is_sized_from_the_scene() {
    let general = format!("const STACK_SIZE: u32 = {}u;", whitted::scene::STACK_SIZE);
    assert!(shader::kernel_source_for(Precision::F32, &[]).contains(&general));
    let src = shader::kernel_source_for(Precision::F32, &[("HAS_TRANSMISSION", 1.0), ("STACK_DEPTH", 8.0)]);
    assert!(src.contains("const STACK_SIZE: u32 = 8u;") && !src.contains(&general));
    validate(&src).unwrap();
    let none = shader::kernel_source_for(Precision::F32, &[("HAS_TRANSMISSION", 0.0)]);
    assert!(!none.contains("array<Pending"), "a kernel without transmission kept its stack");
    let mut s =
        whitted::load_str(&std::fs::read_to_string("scenes/transparent_sphere.toml").unwrap(), "t.toml".as_ref())
            .unwrap();
    assert_eq!(whitted::scene::Features::of(&s).stack_depth(), 8);
    s.render.max_depth = 100;
    assert_eq!(whitted::scene::Features::of(&s).stack_depth(), whitted::scene::STACK_SIZE);
}

#[test]
fn every_specialisation_validates() {
    for precision in [Precision::F32, Precision::F64] {
        every_specialisation_validates_in(precision);
    }
}

fn every_specialisation_validates_in(precision: Precision) {
    let (module, info) = validate_in(&kernel_source_in(precision), precision).unwrap();
    let flags = [
        "HAS_SPHERES",
        "HAS_PLANES",
        "HAS_TRIANGLES",
        "HAS_QUADRICS",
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
        [1, 1, 1, 1, 1, 1],
        true,
        shader::InBvh { triangles: true, spheres: true, quadrics: true },
        &whitted::gpu::Tuning::for_adapter(wgpu::DeviceType::Cpu),
    ) {
        assert!(declared.contains(&name), "override {name} is not declared in the kernel");
    }
    for f in flags {
        assert!(declared.contains(&f), "{f} missing from the kernel");
    }
    // Each switch the host can set is its own bit, so every combination of them is validated:
    // the feature flags, the ray-offset strategy, the small-scene block, the register copies,
    // baked-in primitive, light and material counts, and a baked-in triangle count (with the
    // others baked in and the register copies on, the triangles go to registers too).
    let switches = flags.len() + 5;
    let failures: Vec<String> = (0u32..1 << switches)
        .into_par_iter()
        .filter_map(|bits| {
            let on = |i: usize| ((bits >> i) & 1) as f64;
            let mut constants = naga::back::PipelineConstants::default();
            for (i, f) in flags.iter().enumerate() {
                constants.insert(f.to_string(), on(i));
            }
            // HAS_MIRRORS takes every value the host gives it (never off with HAS_REFLECTION on)
            // without a bit of its own, which would double the combinations: on with
            // reflection, else with emission's bit.
            let flag = |name: &str| flags.iter().position(|f| *f == name).map_or(0.0, on);
            constants.insert("HAS_MIRRORS".into(), flag("HAS_REFLECTION").max(flag("HAS_EMISSION")));
            let n = flags.len();
            constants.insert("BOOK_EPSILON".into(), on(n));
            constants.insert("SMALL_SCENE".into(), on(n + 1));
            // Spheres in the BVH never come with the small-scene block (src/gpu/pack.rs).
            constants.insert("BVH_SPHERES".into(), 1.0 - on(n + 1));
            constants.insert("REGISTER_COPIES".into(), on(n + 2));
            // Count values and rows per invocation vary across the combinations too.
            let count = [0.0, 1.0, 5.0, shader::UNROLL_LIMIT as f64][bits as usize % 4];
            if on(n + 3) == 1.0 {
                for name in shader::COUNT_NAMES[..4].iter().copied() {
                    constants.insert(name.into(), count);
                }
            }
            if on(n + 4) == 1.0 {
                constants.insert("TRIANGLE_COUNT".into(), count);
            }
            constants.insert("WG_X".into(), 8.0);
            constants.insert("WG_Y".into(), 8.0);
            constants.insert("ROWS_PER_INVOCATION".into(), [1.0, 4.0][(bits.count_ones() & 1) as usize]);
            let stage = Some((naga::ShaderStage::Compute, shader::ENTRY_POINT));
            naga::back::pipeline_constants::process_overrides(&module, &info, stage, &constants)
                .err()
                .map(|e| format!("{precision:?} specialisation {bits:014b}: {e:?}"))
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} specialisations fail; first: {}",
        failures.len(),
        1 << switches,
        failures[0]
    );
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
            "reg_quadric_closest_k",
            "reg_triangle_closest_k",
            "reg_occludes_k",
            "reg_light_k",
            "reg_material_k",
        ];
        for helper in helpers {
            // The material and light chains start from slot 0 and pick among the rest.
            let first = if helper == "reg_material_k" || helper == "reg_light_k" { 1 } else { 0 };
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

/// A copy of `files` in which `name`'s `// Needs:` line lists `needs` instead.
fn with_needs(files: &[ShaderFile], name: &str, needs: &[&str]) -> Vec<ShaderFile> {
    let line = |needs: &[&str]| match needs {
        [] => "// Needs: nothing.".to_string(),
        _ => format!("// Needs: {}.", needs.join(", ")),
    };
    let mut files = files.to_vec();
    let f = files.iter_mut().find(|f| f.name == name).unwrap_or_else(|| panic!("no file {name}"));
    let text = f.text.replacen(&line(&f.needs()), &line(needs), 1);
    f.text = Box::leak(text.into_boxed_str());
    files
}

/// Checks the `// Needs:` line of file `name` among `files` with naga alone (`validate` says
/// whether a module does). The rule: a file lists the fewest files whose closure it validates
/// with, not every file it names a declaration of.
/// - Sufficient: the file and its needs' closure (`shader::closure_in`) validate.
/// - Necessary: dropping any one need, with what only it brings (the closure of the file
///   with the others), makes validation fail.
/// - Not redundant: no need is in the closure of the others, since it would come anyway. In a
///   cycle (scene.wgsl, bvh.wgsl, registers.wgsl, shade.wgsl use one another) the closure is
///   followed through the file with its own line shortened, so two files cannot each leave a
///   need out on the grounds that the other brings it.
fn check_needs(files: &[ShaderFile], name: &str, validate: &dyn Fn(&str) -> bool) -> Result<(), String> {
    let module =
        |files: &[ShaderFile]| shader::closure_in(files, &[name]).iter().map(|f| f.text).collect::<Vec<_>>().join("\n");
    let needs = files.iter().find(|f| f.name == name).ok_or(format!("no file {name}"))?.needs();
    if let Some(unknown) = needs.iter().find(|n| !files.iter().any(|f| f.name == **n)) {
        return Err(format!("{name} needs {unknown}, which is not a kernel file"));
    }
    if !validate(&module(files)) {
        return Err(format!("{name} does not validate with its needs {needs:?}"));
    }
    for dropped in &needs {
        let others: Vec<&str> = needs.iter().copied().filter(|n| n != dropped).collect();
        let without = with_needs(files, name, &others);
        if shader::closure_in(&without, &[name]).iter().any(|f| f.name == *dropped) {
            return Err(format!("{name}: {dropped} is redundant, the other needs bring it"));
        }
        if validate(&module(&without)) {
            return Err(format!("{name} validates without {dropped}, which it lists"));
        }
    }
    Ok(())
}

/// Each file's `// Needs:` line holds (`check_needs`), so a test module that takes one file
/// gets everything it uses; accel.wgsl's too, in bvh.wgsl's place and with ray queries, as the
/// driver kernel has it. Negative controls: a dropped need, an unneeded one, and a redundant one.
#[test]
fn every_file_states_what_it_needs() {
    let plain = |source: &str| validate(source).is_ok();
    let files = shader::SOURCES;
    for f in &files {
        check_needs(&files, f.name, &plain).unwrap();
    }
    let mut driver = files.to_vec();
    let bvh = driver.iter_mut().find(|f| f.name == "bvh.wgsl").unwrap();
    bvh.text = shader::DRIVER_WALK.text;
    let ray_queries =
        |source: &str| shader::validate_with_ray_queries(&format!("enable wgpu_ray_query;\n{source}")).is_ok();
    check_needs(&driver, "bvh.wgsl", &ray_queries).unwrap_or_else(|e| panic!("accel.wgsl as {e}"));

    let dropped = with_needs(&files, "intersect.wgsl", &[]);
    assert!(check_needs(&dropped, "intersect.wgsl", &plain).unwrap_err().contains("does not validate"));
    let unneeded = with_needs(&files, "camera.wgsl", &["pack.wgsl", "precision.wgsl", "sampling.wgsl"]);
    assert!(check_needs(&unneeded, "camera.wgsl", &plain).unwrap_err().contains("validates without sampling.wgsl"));
    let redundant = with_needs(&files, "intersect.wgsl", &["camera.wgsl", "pack.wgsl"]);
    assert!(check_needs(&redundant, "intersect.wgsl", &plain).unwrap_err().contains("pack.wgsl is redundant"));
}

/// The source a pipeline compiles keeps, of each written-out loop, exactly the slots its
/// constants let run (`shader::prune_register_fans`), and still validates; a kernel not in
/// registers keeps none. Negative control: the unpruned source has all sixteen of each.
#[test]
fn pruned_fans_keep_exactly_the_slots_that_can_run() {
    let mut constants: Vec<(&str, f64)> = vec![("SMALL_SCENE", 1.0), ("REGISTER_COPIES", 1.0)];
    let counts = [
        ("SPHERE_COUNT", 3.0),
        ("PLANE_COUNT", 2.0),
        ("QUADRIC_COUNT", 1.0),
        ("LIGHT_COUNT", 3.0),
        ("MATERIAL_COUNT", 4.0),
    ];
    constants.extend(counts);
    constants.push(("TRIANGLE_COUNT", 5.0));
    let pruned = shader::kernel_source_for(whitted::scene::Precision::F32, &constants);
    shader::validate(&pruned).unwrap();
    let slots = fan_slots(&pruned);
    let want = |helper: &str, from: u32, to: u32| (helper.to_string(), (from..to).collect::<Vec<u32>>());
    let expected: std::collections::BTreeMap<String, Vec<u32>> = [
        want("reg_copy_k", 0, 5),
        want("reg_sphere_closest_k", 0, 3),
        want("reg_plane_closest_k", 0, 2),
        want("reg_quadric_closest_k", 0, 1),
        want("reg_triangle_closest_k", 0, 5),
        want("reg_occludes_k", 0, 5),
        want("reg_light_k", 1, 3),
        want("reg_material_k", 1, 4),
    ]
    .into_iter()
    .collect();
    assert_eq!(slots, expected);

    // More than UNROLL_LIMIT triangles go through the BVH: no triangle slots, the rest as before.
    constants.retain(|(n, _)| *n != "TRIANGLE_COUNT");
    let slots = fan_slots(&shader::kernel_source_for(whitted::scene::Precision::F32, &constants));
    assert_eq!(slots.get("reg_triangle_closest_k"), None);
    assert_eq!(slots["reg_occludes_k"], (0..3).collect::<Vec<u32>>());

    // Not in registers (the general kernel, or a GPU adapter): every call goes.
    for off in [vec![], vec![("SMALL_SCENE", 1.0)], vec![("SMALL_SCENE", 1.0), ("REGISTER_COPIES", 0.0)]] {
        let source = shader::kernel_source_for(whitted::scene::Precision::F32, &off);
        shader::validate(&source).unwrap();
        assert!(fan_slots(&source).is_empty(), "{off:?}");
    }
    // Negative control.
    let full = fan_slots(&shader::kernel_source());
    assert!(full.values().all(|s| s.len() >= shader::UNROLL_LIMIT as usize - 1), "{full:?}");
}

/// The lane-counting kernel (src/gpu/lanes.rs): the hooks are comments in the files, so no
/// kernel that renders calls one; instrumented, every loop's hook is called and the kernel
/// validates with naga's SUBGROUP capability, in f32 and f64, general and specialised (sampled
/// over the switches `every_specialisation_validates` runs), and with the walk or the branching
/// loop stubbed out; without SUBGROUP it does not (the negative control). A hook switched off is
/// written into the mask, so it folds away.
#[test]
fn the_lane_counting_kernel_validates_and_the_rendering_one_has_no_hooks() {
    use whitted::gpu::lanes::{self, Loop, Loops};
    let general = kernel_source();
    assert!(general.lines().any(|l| l.trim_start().starts_with(lanes::HOOK)), "the kernel has no hooks");
    assert!(!general.contains("lane_counts"));
    let calls = |source: &str, what: &str| {
        source.lines().filter(|l| !l.trim_start().starts_with("//") && l.contains(what)).count()
    };
    assert_eq!(calls(&general, "lanes_tick("), 0);
    let counting = lanes::instrument(&general, Loops::ALL);
    for l in Loop::ALL {
        assert!(calls(&counting, l.constant()) >= 2, "{l:?} has no hook (or no constant)");
    }
    assert_eq!(calls(&counting, "lanes_flush();"), 1);
    // The hooks' indices are `Loop::index`.
    for l in Loop::ALL {
        let decl = format!("const {}: u32 = {}u;", l.constant(), l.index());
        assert!(lanes::LANE_STATS.text.contains(&decl), "lanes.wgsl lacks `{decl}`");
    }
    let off = lanes::instrument(&general, Loops::ALL.without(Loop::Bounce));
    assert!(off.contains("const LANES_ON: u32 = 0x3feu;"));

    for precision in [Precision::F32, Precision::F64] {
        let (module, info) =
            shader::validate_with_subgroups(&lanes::instrument(&kernel_source_in(precision), Loops::ALL), precision)
                .unwrap_or_else(|e| panic!("{precision:?}: {e}"));
        // A sample of the specialisations: the switches of `every_specialisation_validates`.
        let stage = Some((naga::ShaderStage::Compute, shader::ENTRY_POINT));
        for bits in 0u32..16 {
            let on = |i: u32| ((bits >> i) & 1) as f64;
            let mut constants = naga::back::PipelineConstants::default();
            for (i, f) in ["HAS_SHADOWS", "HAS_REFLECTION", "HAS_TRIANGLES", "ONE_SAMPLE"].iter().enumerate() {
                constants.insert(f.to_string(), on(i as u32));
            }
            constants.insert("ROWS_PER_INVOCATION".into(), 4.0);
            naga::back::pipeline_constants::process_overrides(&module, &info, stage, &constants)
                .unwrap_or_else(|e| panic!("{precision:?} {bits:04b}: {e:?}"));
        }
    }
    for constants in [
        vec![("HAS_TRIANGLES", 0.0), ("BVH_SPHERES", 0.0)],
        vec![("HAS_TRANSMISSION", 0.0)],
        vec![("HAS_TRANSMISSION", 1.0), ("STACK_DEPTH", 4.0)],
    ] {
        let source = lanes::instrument(&shader::kernel_source_for(Precision::F32, &constants), Loops::ALL);
        shader::validate_with_subgroups(&source, Precision::F32).unwrap_or_else(|e| panic!("{constants:?}: {e}"));
    }
    let e = validate(&counting).expect_err("the lane-counting kernel validated without SUBGROUP");
    assert!(e.message.to_lowercase().contains("subgroup"), "{e}");
}

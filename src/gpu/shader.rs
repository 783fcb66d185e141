//! The kernel's WGSL source, its specialisation constants, and naga validation (no GPU needed).

use super::accel::Accel;
use super::tuning::Tuning;
use crate::scene::{Features, Precision, RayOffset};

/// One WGSL file of the kernel. WGSL declarations at module scope may come in any order, so a
/// module is just files concatenated; which files a piece needs is stated once, by the `// Needs:`
/// line at the top of each file (`needs`), so that a test module (tests/suite/twins/) can take one
/// function and what it depends on. A file lists the fewest files whose closure it validates with:
/// none of them comes anyway through another, and each is needed (tests/suite/shaders.rs checks
/// both with naga).
#[derive(Clone, Copy, Debug)]
pub struct ShaderFile {
    /// The file's name in shaders/.
    pub name: &'static str,
    /// Its text.
    pub text: &'static str,
    /// The Rust file that computes the same thing, from the repository's root, with the same
    /// stem as `name` (tests/suite/twins_named.rs checks both); `None` where there is none.
    pub twin: Option<&'static str>,
}

impl ShaderFile {
    /// The files this one needs, from its `// Needs: a.wgsl, b.wgsl.` (or `// Needs: nothing.`)
    /// line; panics where it has none (every file has one, tests/suite/shaders.rs checks).
    pub fn needs(&self) -> Vec<&'static str> {
        let text: &'static str = self.text;
        let line = text.lines().find_map(|l| l.strip_prefix("// Needs: "));
        let list = line.and_then(|l| l.strip_suffix('.'));
        match list.unwrap_or_else(|| panic!("shaders/{} has no `// Needs: ...` line", self.name)) {
            "nothing" => Vec::new(),
            list => list.split(", ").collect(),
        }
    }
}

/// Every file of the kernel, each named after its twin.
pub const SOURCES: [ShaderFile; 10] = [
    // Buffer layouts.
    ShaderFile { name: "pack.wgsl", text: include_str!("../../shaders/pack.wgsl"), twin: Some("src/gpu/pack.rs") },
    // The precision of the geometry. No twin, as the CPU reference is f64 throughout.
    ShaderFile { name: "precision.wgsl", text: include_str!("../../shaders/precision.wgsl"), twin: None },
    // Sample positions.
    ShaderFile {
        name: "sampling.wgsl",
        text: include_str!("../../shaders/sampling.wgsl"),
        twin: Some("src/sampling.rs"),
    },
    // Primary rays.
    ShaderFile { name: "camera.wgsl", text: include_str!("../../shaders/camera.wgsl"), twin: Some("src/camera.rs") },
    // One ray against one primitive.
    ShaderFile {
        name: "intersect.wgsl",
        text: include_str!("../../shaders/intersect.wgsl"),
        twin: Some("src/cpu/intersect.rs"),
    },
    // The scene's bindings and the queries over it.
    ShaderFile { name: "scene.wgsl", text: include_str!("../../shaders/scene.wgsl"), twin: Some("src/cpu/scene.rs") },
    // The BVH walk. Its twin is the builder, whose layout and grid the walk assumes (the CPU
    // reference stays brute force on purpose).
    ShaderFile { name: "bvh.wgsl", text: include_str!("../../shaders/bvh.wgsl"), twin: Some("src/gpu/bvh.rs") },
    // The small-scene register path of CPU adapters. No twin; it is the GPU's way of reading
    // the same data, held to the general path's image by tests/suite/parity.rs.
    ShaderFile { name: "registers.wgsl", text: include_str!("../../shaders/registers.wgsl"), twin: None },
    // Whitted shading.
    ShaderFile { name: "shade.wgsl", text: include_str!("../../shaders/shade.wgsl"), twin: Some("src/cpu/shade.rs") },
    // The entry point, the film and the counters.
    ShaderFile {
        name: "render.wgsl",
        text: include_str!("../../shaders/render.wgsl"),
        twin: Some("src/cpu/render.rs"),
    },
];

/// The other way of finding triangle hits: `bvh_closest` through the driver's acceleration
/// structures, which takes bvh.wgsl's place in the kernel built for `Accel::Driver`
/// (`kernel_source_with`). Not in `SOURCES`: it validates only with naga's ray query capability
/// and `enable wgpu_ray_query;` at the top (tests/suite/shaders.rs checks it so). Its twin is
/// the host side, which builds the structures.
pub const DRIVER_WALK: ShaderFile =
    ShaderFile { name: "accel.wgsl", text: include_str!("../../shaders/accel.wgsl"), twin: Some("src/gpu/accel.rs") };

/// The file called `name`.
pub fn file(name: &str) -> Option<&'static ShaderFile> {
    SOURCES.iter().find(|f| f.name == name)
}

/// `roots` and every file they need, transitively, in `SOURCES` order.
fn closure(roots: &[&str]) -> Vec<&'static ShaderFile> {
    closure_in(&SOURCES, roots)
}

/// `roots` and every file they need, transitively, among `files` and in their order; panics on a
/// name that is not in `files` (a typo in a test or in a `// Needs:` line).
pub fn closure_in<'a>(files: &'a [ShaderFile], roots: &[&str]) -> Vec<&'a ShaderFile> {
    let find = |name: &str| files.iter().find(|f| f.name == name).unwrap_or_else(|| panic!("no shader file {name}"));
    let mut wanted = std::collections::BTreeSet::new();
    let mut todo: Vec<&str> = roots.to_vec();
    while let Some(name) = todo.pop() {
        let f = find(name);
        if wanted.insert(f.name) {
            todo.extend(f.needs());
        }
    }
    files.iter().filter(|f| wanted.contains(f.name)).collect()
}

/// The WGSL of `roots` and what they need, as one module, in f32.
pub fn module_source(roots: &[&str]) -> String {
    module_source_in(roots, Precision::F32)
}

/// The WGSL of `roots` and what they need, as one module whose geometry is in `precision`.
pub fn module_source_in(roots: &[&str], precision: Precision) -> String {
    let mut s = String::new();
    for f in closure(roots) {
        s.push_str(&format!("// ---- {} ----\n", f.name));
        if f.name == "precision.wgsl" {
            s.push_str(&precision_source(precision));
        } else {
            s.push_str(f.text);
        }
        s.push('\n');
    }
    s
}

/// The kernel's compute entry point.
pub const ENTRY_POINT: &str = "render";
/// The whole kernel as one WGSL module, in f32.
pub fn kernel_source() -> String {
    module_source(&["render.wgsl"])
}

/// The whole kernel with its geometry in `precision`.
pub fn kernel_source_in(precision: Precision) -> String {
    module_source_in(&["render.wgsl"], precision)
}

/// The kernel in `precision` as the pipeline built with `constants` compiles it: the source with
/// the register path's written-out loops cut to the slots those constants can reach
/// (`prune_register_fans`).
pub fn kernel_source_for(precision: Precision, constants: &[(&str, f64)]) -> String {
    let mut source = prune_register_fans(&kernel_source_in(precision), constants);
    if !walks_bvh(constants) {
        source = replace_section(&source, "bvh.wgsl", "bvh.wgsl, no walk", NO_WALK);
    }
    if constant(constants, "HAS_TRANSMISSION") == Some(0.0) {
        source = replace_section(&source, "shade.wgsl: branching", "shade.wgsl: no branching", NO_BRANCHING);
    }
    // WGSL sizes a function-space array by a constant, not an override: a kernel specialised
    // to a scene gets a stack of exactly the entries it uses (`Features::stack_depth`).
    if let Some(depth) = constant(constants, "STACK_DEPTH") {
        let general = format!("const STACK_SIZE: u32 = {}u;", crate::scene::STACK_SIZE);
        assert_eq!(source.matches(&general).count(), 1, "shade.wgsl declares STACK_SIZE once");
        source = source.replacen(&general, &format!("const STACK_SIZE: u32 = {}u;", depth as u32), 1);
    }
    source
}

/// `trace_branching` for a kernel that never calls it (`HAS_TRANSMISSION` false in
/// shaders/shade.wgsl): Mesa inlines the branching loop, a second copy of the hit and shading
/// code and its stack, before the constant removes them, which cost four_orbs' specialised
/// kernel 17 MB of peak memory at 64x64 (156 MB against 139 MB, `/usr/bin/time` with
/// MESA_SHADER_CACHE_DISABLE on Mesa 25) before this stub.
const NO_BRANCHING: &str = "fn trace_branching(primary: Ray, counts: ptr<function, Counts>) -> vec3<f32> {
    return vec3<f32>(0.0);
}
";

/// `bvh_closest` for a kernel that never calls it (`BVH_WALK` false in shaders/scene.wgsl): NIR
/// inlines the walk, its stack and its primitive loops at both call sites before the constants
/// remove them. With the 8-wide walk that took hall_of_mirrors at 64x64 from 146 to 152 MB peak
/// (benches/startup.sh); with this stub it is 139 MB, four_orbs 116 instead of 128. It declares
/// and reads nothing.
const NO_WALK: &str = "fn bvh_closest(ray: Ray, t_max: real, any_hit: bool) -> Closest {
    var best: Closest;
    best.t = t_max;
    best.kind = KIND_MISS;
    return best;
}
";

/// `BVH_WALK` in shaders/scene.wgsl for the kernel built with `constants`: false where the
/// triangles are tested from registers, or where there are neither triangles nor spheres nor
/// quadrics in a tree (triangles tested one by one are not in it). The general kernel (no constants) walks.
fn walks_bvh(constants: &[(&str, f64)]) -> bool {
    let off = |name| constant(constants, name) == Some(0.0);
    let no_triangles = off("HAS_TRIANGLES") || off("BVH_TRIANGLES");
    !(triangles_in_registers(constants) || no_triangles && off("BVH_SPHERES") && off("BVH_QUADRICS"))
}

/// `source` with the section of file `name` (`module_source_in` heads each with its name)
/// replaced by `text`, under the heading `as_name`.
fn replace_section(source: &str, name: &str, as_name: &str, text: &str) -> String {
    let header = format!("// ---- {name} ----\n");
    let start = source.find(&header).unwrap_or_else(|| panic!("the kernel holds {name}"));
    let body = start + header.len();
    let end = source[body..].find("// ---- ").map_or(source.len(), |i| body + i);
    format!("{}// ---- {as_name} ----\n{text}\n{}", &source[..start], &source[end..])
}

/// `kernel_source_for` with the triangle hits found as `accel` says: for `Accel::Driver`,
/// accel.wgsl in bvh.wgsl's place, and ray queries enabled.
pub fn kernel_source_with(precision: Precision, constants: &[(&str, f64)], accel: Accel) -> String {
    let source = kernel_source_for(precision, constants);
    match accel {
        Accel::Bvh => source,
        // Only kernels that walk (render.rs resolves the others to `Accel::Bvh`).
        Accel::Driver => {
            format!("enable wgpu_ray_query;\n{}", replace_section(&source, "bvh.wgsl", "accel.wgsl", DRIVER_WALK.text))
        }
    }
}

/// How many slots of each `reg_*_k` fan in shaders/registers.wgsl the kernel built with
/// `constants` can reach: a call for slot k does nothing unless k is below its count (each
/// helper's `if k < COUNT`), and nothing at all unless the scene is in registers.
fn fan_counts(constants: &[(&str, f64)]) -> impl Fn(&str) -> u32 {
    let in_registers = scene_in_registers(constants);
    let n = |name: &str| if in_registers { baked_count(constants, name).unwrap_or(0) } else { 0 };
    let (spheres, planes, quadrics, lights, materials, triangles) = (
        n("SPHERE_COUNT"),
        n("PLANE_COUNT"),
        n("QUADRIC_COUNT"),
        n("LIGHT_COUNT"),
        n("MATERIAL_COUNT"),
        n("TRIANGLE_COUNT"),
    );
    move |helper: &str| match helper {
        "reg_copy_k" => spheres.max(planes).max(quadrics).max(lights).max(materials).max(triangles),
        "reg_sphere_closest_k" => spheres,
        "reg_plane_closest_k" => planes,
        "reg_quadric_closest_k" => quadrics,
        "reg_triangle_closest_k" => triangles,
        "reg_occludes_k" => spheres.max(planes).max(quadrics).max(triangles),
        "reg_light_k" => lights,
        "reg_material_k" => materials,
        _ => UNROLL_LIMIT,
    }
}

/// The kernel source without the register fans' calls that `constants` make no-ops.
///
/// Why at all: NIR inlines every function before it folds a constant, so every call of a fan is
/// a copy of its helper's code until `k < COUNT` removes it; when the lights were a fan too,
/// sixteen copies of a light term with its shadow ray and occlusion fan (768 intersection tests)
/// took lavapipe about 1.5 s and 400 MB per pipeline, every run, before any pixel (Mesa's
/// shader cache keys on the optimised NIR, so it never saved this; docs/lavapipe.md). Dropping
/// the calls here removes only code that could not run, so the image is unchanged bit for bit
/// (tests/suite/parity.rs renders both kernels against each other and the CPU).
pub fn prune_register_fans(source: &str, constants: &[(&str, f64)]) -> String {
    let reach = fan_counts(constants);
    let mut out = String::with_capacity(source.len());
    for line in source.lines() {
        let body = line.trim_start();
        if !(body.starts_with("reg_") && body.contains("_k(")) {
            out.push_str(line);
            out.push('\n');
            continue;
        }
        let indent = &line[..line.len() - body.len()];
        let kept: Vec<&str> = body
            .split_inclusive(';')
            .map(str::trim)
            .filter(|call| {
                let Some((helper, args)) = call.split_once('(') else { return true };
                let slot: String = args.chars().take_while(char::is_ascii_digit).collect();
                slot.parse::<u32>().map_or(true, |k| k < reach(helper))
            })
            .collect();
        if !kept.is_empty() {
            out.push_str(indent);
            out.push_str(&kept.join(" "));
            out.push('\n');
        }
    }
    out
}

/// The declarations of shaders/precision.wgsl as written (f32), and what the f64 kernel puts in
/// their place: the type of the geometry and its unit roundoff, 2^-53.
pub const PRECISION_DECLARATIONS: [(&str, &str); 2] = [
    ("alias real = f32;", "alias real = f64;"),
    ("const UNIT_ROUNDOFF: real = 5.9604645e-8;", "const UNIT_ROUNDOFF: real = 1.1102230246251565e-16;"),
];

/// shaders/precision.wgsl for a kernel in `precision`. Override constants cannot change a type,
/// so the f64 kernel is the same source with the two declarations replaced; each must appear
/// exactly once (tests/suite/shaders.rs checks it, so an edit to the file cannot leave the f64 kernel
/// silently f32).
pub fn precision_source(precision: Precision) -> String {
    let text = file("precision.wgsl").expect("precision.wgsl").text;
    match precision {
        Precision::F32 => text.to_string(),
        Precision::F64 => PRECISION_DECLARATIONS.iter().fold(text.to_string(), |s, (f32, f64)| s.replace(f32, f64)),
    }
}

/// Which kinds a scene's BVH holds (`pack::GpuSettings::num_bvh_spheres`, `num_bvh_quadrics`,
/// `flat_triangles`). The default: triangles only.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InBvh {
    /// The triangles are in the tree (else tested one by one beside it: `FLAT_TRIANGLES`).
    pub triangles: bool,
    /// The spheres are in the tree.
    pub spheres: bool,
    /// The quadrics are in the tree.
    pub quadrics: bool,
}

impl Default for InBvh {
    fn default() -> InBvh {
        InBvh { triangles: true, spheres: false, quadrics: false }
    }
}

/// Override constants that specialise the kernel to a scene's features (`HAS_*` in
/// `shaders/scene.wgsl` and `shaders/shade.wgsl`). `None` gives the general kernel (every
/// override at its default).
///
/// The ray-offset strategy is a setting rather than a feature, and the workgroup shape and rows
/// per invocation come from the `Tuning`, so both kernels take those. `counts` (spheres, planes,
/// quadrics, lights, materials, packed triangles) fixes the loop trip counts of a specialised kernel when
/// each is at most `UNROLL_LIMIT`; `small` selects the uniform copy of a scene that fits
/// `pack::GpuSmallScene`; `in_bvh` says whether the scene's spheres and its quadrics are in the
/// BVH (`BVH_SPHERES`, `BVH_QUADRICS`). With `tuning.register_copies` (CPU adapters), a small scene whose counts
/// are all baked in is copied into registers, its triangles too when there are at most
/// `UNROLL_LIMIT` (`IN_REGISTERS`, `TRIS_IN_REGISTERS` in shaders/registers.wgsl); more triangles
/// go through the BVH.
pub fn constants(
    features: Option<&Features>,
    offset: RayOffset,
    counts: [u32; 6],
    small: bool,
    in_bvh: InBvh,
    tuning: &Tuning,
) -> Vec<(&'static str, f64)> {
    let (wx, wy) = tuning.workgroup;
    let book = if offset == RayOffset::BookEpsilon { 1.0 } else { 0.0 };
    let mut v = vec![
        ("WG_X", wx as f64),
        ("WG_Y", wy as f64),
        ("ROWS_PER_INVOCATION", tuning.rows_per_invocation as f64),
        ("BOOK_EPSILON", book),
        ("BVH_TEXELS", if tuning.bvh_texels { 1.0 } else { 0.0 }),
    ];
    let Some(f) = features else { return v };
    let b = |x: bool| if x { 1.0 } else { 0.0 };
    v.extend([
        ("SMALL_SCENE", b(small)),
        ("BVH_SPHERES", b(in_bvh.spheres)),
        ("BVH_QUADRICS", b(in_bvh.quadrics)),
        ("BVH_TRIANGLES", b(in_bvh.triangles)),
        ("FLAT_TRIANGLES", b(!in_bvh.triangles)),
        ("REGISTER_COPIES", b(tuning.register_copies)),
        ("HAS_SPHERES", b(f.spheres)),
        ("HAS_PLANES", b(f.planes)),
        ("HAS_TRIANGLES", b(f.triangles)),
        ("HAS_QUADRICS", b(f.quadrics)),
        ("HAS_SMOOTH", b(f.smooth_triangles)),
        ("HAS_SHADOWS", b(f.shadows)),
        ("SHADOW_LOOP", b(f.shadowless_lights)),
        ("HAS_SPECULAR", b(f.specular)),
        ("HAS_REFLECTION", b(f.reflection)),
        ("HAS_MIRRORS", b(f.mirrors)),
        ("HAS_EMISSION", b(f.emission)),
        ("HAS_TRANSMISSION", b(f.transmission)),
        ("HAS_FILTERS", b(f.filters)),
        ("HAS_BAILOUT", b(f.bailout)),
        ("ONE_SAMPLE", b(f.samples == 1)),
    ]);
    // Declared in the branching section, which a kernel without transmission stubs out.
    if f.transmission {
        v.push(("STACK_DEPTH", f.stack_depth() as f64));
    }
    for (name, n) in COUNT_NAMES.into_iter().zip(counts) {
        if n <= UNROLL_LIMIT {
            v.push((name, n as f64));
        }
    }
    v
}

/// The count constants, in the order of `constants`' `counts`: spheres, planes, quadrics,
/// lights, materials, packed triangles.
pub const COUNT_NAMES: [&str; 6] =
    ["SPHERE_COUNT", "PLANE_COUNT", "QUADRIC_COUNT", "LIGHT_COUNT", "MATERIAL_COUNT", "TRIANGLE_COUNT"];

/// The value `constants` give the override `name`, if any.
fn constant(constants: &[(&str, f64)], name: &str) -> Option<f64> {
    constants.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
}

/// The count `name` (one of `COUNT_NAMES`) where `constants` bake it in (at most `UNROLL_LIMIT`).
fn baked_count(constants: &[(&str, f64)], name: &str) -> Option<u32> {
    constant(constants, name).filter(|&v| v <= UNROLL_LIMIT as f64).map(|v| v as u32)
}

/// `IN_REGISTERS` in shaders/registers.wgsl for the kernel built with `constants`: the
/// small-scene block, the register copies, and the sphere, plane, quadric, light and material
/// counts baked in.
fn scene_in_registers(constants: &[(&str, f64)]) -> bool {
    constant(constants, "SMALL_SCENE") == Some(1.0)
        && constant(constants, "REGISTER_COPIES") == Some(1.0)
        && COUNT_NAMES[..5].iter().all(|n| baked_count(constants, n).is_some())
}

/// Whether the kernel built with `constants` tests triangles brute force from registers:
/// `TRIS_IN_REGISTERS` in shaders/registers.wgsl, which needs the scene in registers and the
/// triangle count baked in too.
pub fn triangles_in_registers(constants: &[(&str, f64)]) -> bool {
    scene_in_registers(constants) && baked_count(constants, "TRIANGLE_COUNT").is_some()
}

/// The largest primitive, light or material count a specialised kernel bakes in (and so
/// unrolls); also the capacity of the kernel's private copies (`UNROLL_LIMIT` in
/// shaders/registers.wgsl). Larger scenes loop over the count in `Settings`, as the general kernel
/// always does.
pub const UNROLL_LIMIT: u32 = 16;
// A small scene's triangles are copied into registers only when the uniform copy holds them all.
const _: () = assert!(super::pack::SMALL_TRIANGLES == UNROLL_LIMIT as usize);

/// naga's verdict on a kernel source.
#[derive(Debug, thiserror::Error)]
#[error("shader {stage} failed: {message}")]
pub struct ShaderError {
    /// What failed: parsing or validation.
    pub stage: &'static str,
    /// naga's message.
    pub message: String,
}

/// Parses and validates an f32 kernel with naga, as wgpu would on an adapter without
/// `SHADER_F64`, and returns the module with its validation info (the layout test reads struct
/// layouts from it).
pub fn validate(source: &str) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
    validate_in(source, Precision::F32)
}

/// `validate` for the kernel built for `Accel::Driver` (`kernel_source_with`): with naga's
/// ray-query capability, which wgpu grants a device opened with `EXPERIMENTAL_RAY_QUERY`.
pub fn validate_with_ray_queries(source: &str) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
    validate_with(source, naga::valid::Capabilities::default() | naga::valid::Capabilities::RAY_QUERY)
}

/// `validate` for the kernel instrumented to count lanes (`lanes::instrument`): with naga's
/// SUBGROUP capability, which wgpu grants a device opened with `Features::SUBGROUP`, and FLOAT64
/// for the f64 kernel.
pub fn validate_with_subgroups(
    source: &str,
    precision: Precision,
) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
    let mut capabilities = naga::valid::Capabilities::default() | naga::valid::Capabilities::SUBGROUP;
    if precision == Precision::F64 {
        capabilities |= naga::valid::Capabilities::FLOAT64;
    }
    validate_with(source, capabilities)
}

/// `validate` for a kernel in `precision`: f64 only with the `FLOAT64` capability, which wgpu
/// grants a device opened with `SHADER_F64`, and an f32 kernel without it, so no f64 slips in.
pub fn validate_in(source: &str, precision: Precision) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
    let capabilities = match precision {
        Precision::F32 => naga::valid::Capabilities::default(),
        Precision::F64 => naga::valid::Capabilities::default() | naga::valid::Capabilities::FLOAT64,
    };
    validate_with(source, capabilities)
}

fn validate_with(
    source: &str,
    capabilities: naga::valid::Capabilities,
) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| ShaderError { stage: "parse", message: e.emit_to_string(source) })?;
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities)
        .validate(&module)
        .map_err(|e| ShaderError { stage: "validation", message: e.emit_to_string(source) })?;
    Ok((module, info))
}

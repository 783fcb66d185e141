//! The kernel's WGSL source, its specialisation constants, and naga validation (no GPU needed).

use crate::scene::{Features, RayOffset};

/// The files that make up the kernel, in the order they are concatenated.
pub const SOURCES: [(&str, &str); 5] = [
    ("types.wgsl", include_str!("../../shaders/types.wgsl")),
    ("sampling.wgsl", include_str!("../../shaders/sampling.wgsl")),
    ("intersect.wgsl", include_str!("../../shaders/intersect.wgsl")),
    ("registers.wgsl", include_str!("../../shaders/registers.wgsl")),
    ("trace.wgsl", include_str!("../../shaders/trace.wgsl")),
];

pub const ENTRY_POINT: &str = "render";
/// The workgroup shape (`WG_X`, `WG_Y` in `shaders/trace.wgsl`); `WHITTED_WORKGROUP=16x8`
/// overrides it for tuning.
pub fn workgroup() -> (u32, u32) {
    if let Ok(v) = std::env::var("WHITTED_WORKGROUP")
        && let Some((x, y)) = v.split_once('x')
        && let (Ok(x), Ok(y)) = (x.parse(), y.parse())
    {
        return (x, y);
    }
    (8, 8)
}

/// Image rows per kernel invocation (`ROWS_PER_INVOCATION` in shaders/trace.wgsl). On a CPU
/// adapter (lavapipe) each group of SIMD lanes pays the kernel's prologue (copying the settings
/// and small scene out of uniform buffers) and its counter atomics once per invocation, so each
/// invocation renders several rows. GPUs want the parallelism instead. `WHITTED_ROWS=N`
/// overrides it for tuning.
pub fn rows_per_invocation(device_type: wgpu::DeviceType) -> u32 {
    if let Ok(v) = std::env::var("WHITTED_ROWS")
        && let Ok(n) = v.parse::<u32>()
        && n > 0
    {
        return n;
    }
    if device_type == wgpu::DeviceType::Cpu { CPU_ROWS_PER_INVOCATION } else { 1 }
}

/// Rows per invocation on CPU adapters (see `rows_per_invocation`).
pub const CPU_ROWS_PER_INVOCATION: u32 = 4;

/// The whole kernel as one WGSL module.
pub fn kernel_source() -> String {
    let mut s = String::new();
    for (name, text) in SOURCES {
        s.push_str(&format!("// ---- {name} ----\n"));
        s.push_str(text);
        s.push('\n');
    }
    s
}

/// Override constants that specialise the kernel to a scene's features (`HAS_*` in
/// `shaders/trace.wgsl`). `None` gives the general kernel (every override at its default).
///
/// The ray-offset strategy is a setting rather than a feature, so both kernels take it.
/// `counts` (spheres, planes, lights, materials, packed triangles) fixes the loop trip counts of
/// a specialised kernel when each is at most `UNROLL_LIMIT`; `small` selects the uniform copy of
/// a scene that fits `pack::GpuSmallScene`. With `register_copies` (CPU adapters), a small scene
/// whose counts are all baked in is copied into registers, its triangles too when there are at
/// most `UNROLL_LIMIT` (`IN_REGISTERS`, `TRIS_IN_REGISTERS` in shaders/registers.wgsl); more
/// triangles go through the BVH.
pub fn constants(
    features: Option<&Features>,
    offset: RayOffset,
    counts: [u32; 5],
    small: bool,
    rows: u32,
    register_copies: bool,
) -> Vec<(&'static str, f64)> {
    let (wx, wy) = workgroup();
    let book = if offset == RayOffset::BookEpsilon { 1.0 } else { 0.0 };
    let mut v =
        vec![("WG_X", wx as f64), ("WG_Y", wy as f64), ("ROWS_PER_INVOCATION", rows as f64), ("BOOK_EPSILON", book)];
    let Some(f) = features else { return v };
    let b = |x: bool| if x { 1.0 } else { 0.0 };
    v.extend([
        ("SMALL_SCENE", b(small)),
        ("REGISTER_COPIES", b(register_copies)),
        ("HAS_SPHERES", b(f.spheres)),
        ("HAS_PLANES", b(f.planes)),
        ("HAS_TRIANGLES", b(f.triangles)),
        ("HAS_SMOOTH", b(f.smooth_triangles)),
        ("HAS_SHADOWS", b(f.shadows)),
        ("HAS_SPECULAR", b(f.specular)),
        ("HAS_REFLECTION", b(f.reflection)),
        ("HAS_EMISSION", b(f.emission)),
        ("ONE_SAMPLE", b(f.samples == 1)),
    ]);
    let names = ["SPHERE_COUNT", "PLANE_COUNT", "LIGHT_COUNT", "MATERIAL_COUNT", "TRIANGLE_COUNT"];
    for (name, n) in names.into_iter().zip(counts) {
        if n <= UNROLL_LIMIT {
            v.push((name, n as f64));
        }
    }
    v
}

/// The largest primitive, light or material count a specialised kernel bakes in (and so
/// unrolls); also the capacity of the kernel's private copies (`UNROLL_LIMIT` in
/// shaders/registers.wgsl). Larger scenes loop over the count in `Settings`, as the general kernel
/// always does.
pub const UNROLL_LIMIT: u32 = 16;

#[derive(Debug, thiserror::Error)]
#[error("shader {stage} failed: {message}")]
pub struct ShaderError {
    pub stage: &'static str,
    pub message: String,
}

/// Parses and validates the kernel with naga, as wgpu would, and returns the module with its
/// validation info (the layout test reads struct layouts from it).
pub fn validate(source: &str) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| ShaderError { stage: "parse", message: e.emit_to_string(source) })?;
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
        .validate(&module)
        .map_err(|e| ShaderError { stage: "validation", message: e.emit_to_string(source) })?;
    Ok((module, info))
}

//! Each WGSL file and its Rust twin are tied by the build, not only by comments: the twin table
//! (`ShaderFile::twin` in src/gpu/shader.rs) names files that exist and carry the shader's stem,
//! and every file of shaders/ is in the table.

use std::path::Path;

use whitted::gpu::shader::{self, ShaderFile};

/// The repository's root, which twin paths are relative to.
fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every file of the table: the kernel's, and the driver walk that replaces bvh.wgsl.
fn table() -> Vec<ShaderFile> {
    let mut files = shader::SOURCES.to_vec();
    files.push(shader::DRIVER_WALK);
    files
}

/// `Ok` when each twin in `files` is a Rust file of src/ that exists and has its shader's stem,
/// and `on_disk` (the names of shaders/'s WGSL files) and the table hold the same files.
fn check_table(files: &[ShaderFile], on_disk: &[String]) -> Result<(), String> {
    let stem = |p: &str| Path::new(p).file_stem().and_then(|s| s.to_str()).map(str::to_owned);
    for f in files {
        let Some(twin) = f.twin else { continue };
        if !(twin.starts_with("src/") && twin.ends_with(".rs") && root().join(twin).is_file()) {
            return Err(format!("{}: its twin {twin} is not a Rust file of src/", f.name));
        }
        if stem(twin) != stem(f.name) {
            return Err(format!("{}: its twin {twin} has another name", f.name));
        }
    }
    for name in on_disk {
        if files.iter().filter(|f| f.name == name).count() != 1 {
            return Err(format!("shaders/{name} is not in the table exactly once"));
        }
    }
    match files.iter().find(|f| !on_disk.iter().any(|n| n == f.name)) {
        Some(f) => Err(format!("{} is in the table but not in shaders/", f.name)),
        None => Ok(()),
    }
}

/// The WGSL files in shaders/.
fn shader_files() -> Vec<String> {
    let dir = std::fs::read_dir(root().join("shaders")).unwrap();
    let names = dir.map(|e| e.unwrap().file_name().into_string().unwrap());
    names.filter(|n| n.ends_with(".wgsl")).collect()
}

/// Negative controls: a twin under another name, a twin that does not exist, and a shader
/// file missing from the table.
#[test]
fn every_twin_exists_under_its_shader_s_name() {
    let on_disk = shader_files();
    check_table(&table(), &on_disk).unwrap();
    let with_twin = |name: &str, twin: &'static str| {
        let mut files = table();
        files.iter_mut().find(|f| f.name == name).unwrap().twin = Some(twin);
        check_table(&files, &on_disk)
    };
    assert!(with_twin("render.wgsl", "src/cpu/mod.rs").unwrap_err().contains("another name"));
    assert!(with_twin("render.wgsl", "src/render.rs").unwrap_err().contains("not a Rust file"));
    let mut missing = table();
    missing.retain(|f| f.name != "registers.wgsl");
    assert!(check_table(&missing, &on_disk).unwrap_err().contains("registers.wgsl"));
}

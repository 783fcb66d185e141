//! Each WGSL file and its Rust twin are tied by the build, not only by comments: the twin table
//! (`ShaderFile::twin` in src/gpu/shader.rs) names files that exist and carry the shader's stem,
//! every file of shaders/ is in the table, and every twin comment (`twin:` and backticked names)
//! names what its twin declares.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use whitted::gpu::shader::{self, ShaderFile};

/// The repository's root, which twin paths are relative to.
fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every file of the table: the kernel's, the driver walk that replaces bvh.wgsl, and the lane
/// counters that the diagnostic kernel appends (src/gpu/lanes.rs).
fn table() -> Vec<ShaderFile> {
    let mut files = shader::SOURCES.to_vec();
    files.push(shader::DRIVER_WALK);
    files.push(whitted::gpu::lanes::LANE_STATS);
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

/// The shader files and the library's Rust files, by path from the repository's root: the
/// files twin comments may stand in and name.
fn sources() -> BTreeMap<String, String> {
    fn walk(dir: &Path, files: &mut BTreeMap<String, String>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.strip_prefix(root()).unwrap().to_str().unwrap().to_owned();
            if path.is_dir() {
                walk(&path, files);
            } else if name.ends_with(".rs") || name.ends_with(".wgsl") {
                files.insert(name, std::fs::read_to_string(&path).unwrap());
            }
        }
    }
    let mut files = BTreeMap::new();
    walk(&root().join("shaders"), &mut files);
    walk(&root().join("src"), &mut files);
    files
}

/// The comments of `text` (Rust or WGSL), each with the line it starts on: a run of comment
/// lines joined into one, so that a twin comment may wrap, or a comment after code on its line.
fn comments(text: &str) -> Vec<(usize, String)> {
    let mut out: Vec<(usize, String)> = Vec::new();
    let mut run: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        let Some(at) = line.find("//") else {
            out.extend(run.take());
            continue;
        };
        let comment = line[at..].trim_start_matches(['/', '!']).trim();
        if line[..at].trim().is_empty() {
            let (_, joined) = run.get_or_insert((i + 1, String::new()));
            joined.push(' ');
            joined.push_str(comment);
        } else {
            out.extend(run.take());
            out.push((i + 1, comment.to_owned()));
        }
    }
    out.extend(run);
    out
}

/// One twin comment: the names it gives, and the file it says they are declared in.
#[derive(Debug)]
struct Marker {
    names: Vec<String>,
    file: Option<String>,
}

/// The twin comments in `comment`, in the one form they take: `twin: ` (any case), then one or
/// more backticked names (`a`, `b` and `c`; a name may be a path, `Type::method`), then
/// optionally ` in path/to/file`. A `twin:` in any other form is an error, so that free-form
/// ones cannot come back unchecked.
fn markers(comment: &str) -> Result<Vec<Marker>, String> {
    let is_name = |n: &str| !n.is_empty() && n.split("::").all(|s| !s.is_empty() && s.chars().all(is_ident_char));
    let mut out = Vec::new();
    for (at, _) in comment.to_ascii_lowercase().match_indices("twin:") {
        let excerpt: String = comment[at..].chars().take(60).collect();
        let mut rest =
            comment[at + 5..].strip_prefix(" `").ok_or(format!("not a backticked name after \"{excerpt}\""))?;
        let mut names = Vec::new();
        loop {
            let end = rest.find('`').ok_or(format!("an unclosed backtick in \"{excerpt}\""))?;
            if !is_name(&rest[..end]) {
                return Err(format!("`{}` is not a name, in \"{excerpt}\"", &rest[..end]));
            }
            names.push(rest[..end].to_owned());
            rest = &rest[end + 1..];
            match [", and `", ", `", " and `"].iter().find_map(|sep| rest.strip_prefix(sep)) {
                Some(next) => rest = next,
                None => break,
            }
        }
        let file = rest.strip_prefix(" in ").map(|r| {
            let word = r.split_whitespace().next().unwrap_or("");
            word.trim_end_matches(|c| ".,;:)`".contains(c)).trim_start_matches('`').to_owned()
        });
        if let Some(f) = file.as_deref().filter(|f| !(f.ends_with(".rs") || f.ends_with(".wgsl"))) {
            return Err(format!("`in {f}` is not a file, in \"{excerpt}\""));
        }
        out.push(Marker { names, file });
    }
    Ok(out)
}

fn is_ident_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The names `text` (Rust or WGSL) declares after a keyword: functions, structs, enums,
/// constants, statics, type aliases, traits and overrides, wherever they stand (an `impl`
/// block's methods too). Comments are left out, and `var<...>`'s address space.
fn declared_names(text: &str) -> BTreeSet<String> {
    const KEYWORDS: [&str; 10] =
        ["fn", "struct", "enum", "const", "static", "type", "trait", "override", "alias", "var"];
    let mut code: String = text.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n");
    while let Some(at) = code.find("var<") {
        let end = code[at..].find('>').map_or(code.len(), |i| at + i + 1);
        code.replace_range(at..end, "var ");
    }
    let words: Vec<&str> = code.split(|c: char| !is_ident_char(c)).filter(|w| !w.is_empty()).collect();
    // The word after a keyword is the name it declares: `pub(crate) fn name(`, `const N: u32`.
    words.windows(2).filter(|w| KEYWORDS.contains(&w[0])).map(|w| w[1].to_owned()).collect()
}

/// Checks every twin comment of `files` (`sources()`): each is in the one form `markers`
/// reads, and names what the file it points to declares. Without ` in file`, a shader's twin
/// comment points to its twin (`ShaderFile::twin`), and a twin's to its shader; a file that is
/// neither must say. A twin is in the other language. Returns how many names were checked.
fn check_twin_comments(files: &BTreeMap<String, String>) -> Result<usize, String> {
    let table = table();
    let counterpart = |path: &str| match path.strip_prefix("shaders/") {
        Some(name) => table.iter().find(|f| f.name == name).and_then(|f| f.twin).map(str::to_owned),
        None => table.iter().find(|f| f.twin == Some(path)).map(|f| format!("shaders/{}", f.name)),
    };
    let mut checked = 0;
    for (path, text) in files {
        for (line, comment) in comments(text) {
            let at = format!("{path}:{line}");
            for m in markers(&comment).map_err(|e| format!("{at}: {e}"))? {
                let target = m
                    .file
                    .or_else(|| counterpart(path))
                    .ok_or(format!("{at}: names {:?}, but has no twin: say in which file they are", m.names))?;
                if target.ends_with(".rs") == path.ends_with(".rs") {
                    return Err(format!("{at}: its twin {target} is in the same language"));
                }
                let declared = declared_names(files.get(&target).ok_or(format!("{at}: no file {target}"))?);
                for name in &m.names {
                    if let Some(part) = name.split("::").find(|part| !declared.contains(*part)) {
                        return Err(format!("{at}: `{name}`: {target} declares no {part}"));
                    }
                    checked += 1;
                }
            }
        }
    }
    Ok(checked)
}

/// Every twin comment, in shaders/ and src/, names what its twin declares. Negative controls
/// on in-memory copies: a misspelt name on either side, a name declared on the wrong side
/// only, a free-form twin comment, and a twin comment in a file without a twin that does not
/// say where its names are.
#[test]
fn twin_comments_name_what_their_twin_declares() {
    let files = sources();
    let checked = check_twin_comments(&files).unwrap();
    assert!(checked >= 30, "only {checked} names in twin comments");
    let with = |path: &str, from: &str, to: &str| {
        let mut files = files.clone();
        let text = files.get_mut(path).unwrap();
        assert!(text.contains(from), "{path} holds no {from}");
        *text = text.replacen(from, to, 1);
        check_twin_comments(&files)
    };
    let e = with("shaders/render.wgsl", "Twin: `pixel_census`", "Twin: `pixel_censis`").unwrap_err();
    assert!(e.contains("src/stats.rs declares no pixel_censis"), "{e}");
    let e = with("src/cpu/scene.rs", "`closest_hit` and `occluded`", "`closest_hit` and `occludes`").unwrap_err();
    assert!(e.contains("shaders/scene.wgsl declares no occludes"), "{e}");
    let e = with("src/sampling.rs", "`sample_unit` in", "`sampler_code` in").unwrap_err();
    assert!(e.contains("declares no sampler_code"), "{e}");
    let e = with("shaders/camera.wgsl", "CPU twin: `Ray`, `primary_ray` in src/camera.rs", "CPU twin: src/camera.rs")
        .unwrap_err();
    assert!(e.contains("not a backticked name"), "{e}");
    let e =
        with("shaders/registers.wgsl", "fn reg_copy_scene()", "// Twin: `Scene`.\nfn reg_copy_scene()").unwrap_err();
    assert!(e.contains("has no twin"), "{e}");
}

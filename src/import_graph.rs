//! The import graph between the library's files, and the test that it has no cycle.
//!
//! A file imports another when it names an item defined there: through a `use` tree, or a
//! `crate::`, `super::` or `self::` path (or a path that starts with a name in scope) in its
//! code. A name re-exported with `pub use` is followed to the file that defines it, and a
//! re-export is itself an import only where its file's code uses the name; a `mod child;`
//! declaration is not an import. A method of an inherent `impl` block in another file than its
//! type's is defined in the block's file, and named by `Type::method` or by a call `.method(` in
//! a file that names the type. Comments, strings and character literals are stripped first.
//!
//! The parser is small and reads the crate's own style; it does not expand macros, and a name is
//! looked up in the module that holds the path (its items, child modules, `use` bindings and
//! globs), not in blocks.

mod tokens;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use tokens::{impl_type, tokens, use_tree};

/// The files of src/ that belong to the binary crate, not the library.
const BINARY: [&str; 5] = ["main.rs", "cli/", "accuracy/", "bench.rs", "bench/"];

type ModPath = Vec<String>;

/// Each file's imports: the files it names items of, and the names.
type Graph = BTreeMap<String, BTreeMap<String, BTreeSet<String>>>;

/// One name a `use` tree binds (`*` for a glob), the path it stands for, and whether the `use`
/// is a re-export (`pub` in any form).
#[derive(Clone, Debug)]
struct Binding {
    name: String,
    path: Vec<String>,
    reexport: bool,
}

/// A module: the file it is in, the items it defines, its child modules and its `use` bindings.
#[derive(Debug, Default)]
struct Module {
    file: String,
    items: BTreeSet<String>,
    children: BTreeSet<String>,
    uses: Vec<Binding>,
}

/// A name that a file's code or `use` tree refers to, in the module it stands in.
#[derive(Debug)]
enum Reference {
    Use(ModPath, Binding),
    Path(ModPath, Vec<String>),
    /// A method call, `.name(`.
    Method(ModPath, String),
}

/// A method of an inherent `impl` block: the module the block stands in, the type it names, the
/// method, and the file.
#[derive(Debug)]
struct Method {
    module: ModPath,
    ty: String,
    name: String,
    file: String,
}

/// What a path resolves to.
#[derive(Clone, Debug)]
enum Target {
    Module(ModPath),
    /// An item: the file that defines it, and its name.
    Item(String, String),
}

/// The module path of a file of src/: `lib.rs` is the crate, `a/mod.rs` and `a.rs` are `a`.
fn module_path(file: &str) -> ModPath {
    let mut parts: Vec<String> = file.trim_end_matches(".rs").split('/').map(String::from).collect();
    if matches!(parts.last().map(String::as_str), Some("lib" | "mod")) {
        parts.pop();
    }
    parts
}

/// The files of a crate, parsed: its modules, and each file's references and the identifiers
/// its code (outside `use` items) names.
#[derive(Debug, Default)]
struct Crate {
    modules: BTreeMap<ModPath, Module>,
    references: BTreeMap<String, Vec<Reference>>,
    methods: Vec<Method>,
    code_words: BTreeMap<String, BTreeSet<String>>,
}

impl Crate {
    /// Parses `files`: (path under src/, text) pairs.
    fn parse<'a>(files: impl IntoIterator<Item = (&'a str, &'a str)>) -> Crate {
        let mut krate = Crate::default();
        for (file, text) in files {
            krate.parse_file(file, &tokens(text));
        }
        krate
    }

    fn parse_file(&mut self, file: &str, t: &[String]) {
        let is = |i: usize, s: &str| t.get(i).is_some_and(|w| w == s);
        let word = |i: usize| t.get(i).filter(|w| w.chars().next().is_some_and(|c| c.is_alphabetic() || c == '_'));
        let root = module_path(file);
        self.modules.entry(root.clone()).or_default().file = file.into();
        let mut references = Vec::new();
        let mut code_words = BTreeSet::new();
        // The modules open at this point, each with the brace depth of its body.
        let mut open: Vec<(ModPath, usize)> = vec![(root, 0)];
        let mut depth = 0;
        let mut inline_mod: Option<String> = None;
        // The inherent `impl` block about to open or open, its type and body depth.
        let mut pending_impl: Option<String> = None;
        let mut open_impl: Option<(String, usize)> = None;
        let mut i = 0;
        while i < t.len() {
            let (module, body) = open.last().cloned().expect("the file's own module stays open");
            let top = depth == body;
            match t[i].as_str() {
                "{" => {
                    depth += 1;
                    if let Some(name) = inline_mod.take() {
                        let mut path = module.clone();
                        path.push(name);
                        self.modules.entry(path.clone()).or_default().file = file.into();
                        open.push((path, depth));
                    }
                    if let Some(ty) = pending_impl.take() {
                        open_impl = Some((ty, depth));
                    }
                }
                "}" => {
                    if open.len() > 1 && body == depth {
                        open.pop();
                    }
                    if open_impl.as_ref().is_some_and(|(_, d)| *d == depth) {
                        open_impl = None;
                    }
                    depth = depth.saturating_sub(1);
                }
                "impl" if top && (i == 0 || ["}", ";", "]", "unsafe"].iter().any(|w| is(i - 1, w))) => {
                    pending_impl = impl_type(&t[i + 1..]);
                }
                "fn" if open_impl.as_ref().is_some_and(|(_, d)| *d == depth) => {
                    if let (Some((ty, _)), Some(name)) = (&open_impl, word(i + 1)) {
                        let (module, ty, name, file) = (module.clone(), ty.clone(), name.clone(), file.into());
                        self.methods.push(Method { module, ty, name, file });
                    }
                }
                "use" => {
                    let mut v = i;
                    if is(v.wrapping_sub(1), ")") {
                        while v > 0 && !is(v, "(") {
                            v -= 1;
                        }
                    }
                    let reexport = is(v.wrapping_sub(1), "pub");
                    let mut pos = i + 1;
                    let mut bound = Vec::new();
                    use_tree(t, &mut pos, &[], &mut bound);
                    for (name, path) in bound {
                        let binding = Binding { name, path, reexport };
                        if top {
                            self.modules.get_mut(&module).expect("open").uses.push(binding.clone());
                        }
                        references.push(Reference::Use(module.clone(), binding));
                    }
                    i = pos;
                    continue;
                }
                "fn" | "struct" | "enum" | "trait" | "type" | "union" | "const" | "static" | "mod" if top => {
                    let mut n = i + 1;
                    if is(n, "mut") {
                        n += 1;
                    }
                    if let Some(name) = word(n).filter(|w| !matches!(w.as_str(), "fn" | "_")) {
                        let m = self.modules.get_mut(&module).expect("open");
                        if t[i] == "mod" {
                            m.children.insert(name.clone());
                            if is(n + 1, "{") {
                                inline_mod = Some(name.clone());
                            }
                        } else {
                            m.items.insert(name.clone());
                        }
                    }
                }
                w if word(i).is_some() => {
                    code_words.insert(w.to_string());
                    if is(i.wrapping_sub(1), ".") && (is(i + 1, "(") || is(i + 1, "::")) {
                        references.push(Reference::Method(module.clone(), w.into()));
                    }
                    if !is(i.wrapping_sub(1), "::") && is(i + 1, "::") && word(i + 2).is_some() {
                        let mut path = vec![w.to_string()];
                        let mut n = i + 1;
                        while is(n, "::") && word(n + 1).is_some() {
                            path.push(t[n + 1].clone());
                            code_words.insert(t[n + 1].clone());
                            n += 2;
                        }
                        references.push(Reference::Path(module.clone(), path));
                        i = n;
                        continue;
                    }
                }
                _ => {}
            }
            i += 1;
        }
        self.references.insert(file.into(), references);
        self.code_words.insert(file.into(), code_words);
    }

    /// What `path` names from module `from`, following `use` bindings and globs.
    fn resolve(&self, from: &[String], path: &[String], seen: &mut Vec<(ModPath, String)>) -> Option<Target> {
        let mut module = from.to_vec();
        let mut rest = path;
        match path.first().map(String::as_str) {
            Some("crate") => {
                module.clear();
                rest = &path[1..];
            }
            Some("self") => rest = &path[1..],
            Some("super") => {
                while rest.first().is_some_and(|s| s == "super") {
                    module.pop()?;
                    rest = &rest[1..];
                }
            }
            _ => {}
        }
        let mut target = Target::Module(module);
        for name in rest {
            target = match target {
                Target::Module(m) => self.lookup(&m, name, seen)?,
                Target::Item(..) => break,
            };
        }
        Some(target)
    }

    /// What `name` is in module `m`: a child module, an item, or what a binding of it names.
    fn lookup(&self, m: &[String], name: &str, seen: &mut Vec<(ModPath, String)>) -> Option<Target> {
        let module = self.modules.get(m)?;
        if module.children.contains(name) {
            let mut child = m.to_vec();
            child.push(name.into());
            return Some(Target::Module(child));
        }
        if module.items.contains(name) {
            return Some(Target::Item(module.file.clone(), name.into()));
        }
        let key = (m.to_vec(), name.to_string());
        if seen.contains(&key) {
            return None;
        }
        seen.push(key);
        let found =
            module.uses.iter().filter(|b| b.name == name).find_map(|b| self.resolve(m, &b.path, seen)).or_else(|| {
                module.uses.iter().filter(|b| b.name == "*").find_map(|b| match self.resolve(m, &b.path, seen)? {
                    Target::Module(g) => self.lookup(&g, name, seen),
                    Target::Item(..) => None,
                })
            });
        seen.pop();
        found
    }

    /// The methods of inherent `impl` blocks that stand in another file than their type: by
    /// the type's file and name, and the method.
    fn foreign_methods(&self) -> Vec<(String, String, &Method)> {
        let mut out = Vec::new();
        for m in &self.methods {
            if let Some(Target::Item(file, ty)) = self.resolve(&m.module, std::slice::from_ref(&m.ty), &mut Vec::new())
                && file != m.file
            {
                out.push((file, ty, m));
            }
        }
        out
    }

    /// Each file's imports: the files it names items of, with those names. A method of an
    /// `impl` block in another file than its type's counts as defined in the block's file, named
    /// by a path `Type::method` or by a call `.method(` in a file that names the type (and has no
    /// other type of that name in scope).
    fn imports(&self) -> Graph {
        let foreign = self.foreign_methods();
        let mut graph = Graph::new();
        for (file, references) in &self.references {
            let words = &self.code_words[file];
            let edges = graph.entry(file.clone()).or_default();
            let mut add = |to: &str, what: String| {
                if to != file {
                    edges.entry(to.into()).or_default().insert(what);
                }
            };
            for reference in references {
                let (target, what) = match reference {
                    Reference::Path(m, path) => {
                        let (ty, method) = path.split_at(path.len() - 1);
                        if let Some(Target::Item(f, t)) = self.resolve(m, ty, &mut Vec::new()) {
                            for (_, _, found) in
                                foreign.iter().filter(|(ff, tt, fm)| *ff == f && *tt == t && fm.name == method[0])
                            {
                                add(&found.file, path.join("::"));
                            }
                        }
                        (self.resolve(m, path, &mut Vec::new()), path.join("::"))
                    }
                    Reference::Method(m, name) => {
                        for (tf, ty, found) in
                            foreign.iter().filter(|(_, ty, fm)| fm.name == *name && words.contains(ty))
                        {
                            // Where the file's scope has a type of that name, it must be this one.
                            match self.lookup(m, ty, &mut Vec::new()) {
                                Some(Target::Item(f, t)) if (&f, &t) != (tf, ty) => {}
                                _ => add(&found.file, format!("{ty}::{name}")),
                            }
                        }
                        continue;
                    }
                    Reference::Use(m, b) if b.name == "*" => {
                        if let Some(Target::Module(g)) = self.resolve(m, &b.path, &mut Vec::new()) {
                            for w in words {
                                if let Some(Target::Item(to, _)) = self.lookup(&g, w, &mut Vec::new()) {
                                    add(&to, w.clone());
                                }
                            }
                        }
                        continue;
                    }
                    Reference::Use(m, b) if !b.reexport || words.contains(&b.name) => {
                        (self.resolve(m, &b.path, &mut Vec::new()), b.path.join("::"))
                    }
                    Reference::Use(..) => continue,
                };
                if let Some(Target::Item(to, _)) = target {
                    add(&to, what);
                }
            }
        }
        graph
    }
}

/// The cycles of `graph`: one for each strongly connected component of more than one file,
/// written `a.rs -> b.rs -> a.rs`, each followed by the names behind its edges.
fn cycles(graph: &Graph) -> Vec<String> {
    let files: Vec<&String> = graph.keys().collect();
    fn reaches<'g>(graph: &'g Graph, from: &'g String) -> BTreeSet<&'g String> {
        let mut seen = BTreeSet::from([from]);
        let mut todo = vec![from];
        while let Some(f) = todo.pop() {
            for to in graph.get(f).into_iter().flat_map(|e| e.keys()) {
                if seen.insert(to) {
                    todo.push(to);
                }
            }
        }
        seen
    }
    let reach: BTreeMap<&String, BTreeSet<&String>> = files.iter().map(|&f| (f, reaches(graph, f))).collect();
    let mut done = BTreeSet::new();
    let mut out = Vec::new();
    for &f in &files {
        if done.contains(f) {
            continue;
        }
        let component: BTreeSet<&String> =
            reach[f].iter().copied().filter(|g| reach.get(g).is_some_and(|r| r.contains(f))).collect();
        done.extend(component.iter().copied());
        if component.len() < 2 {
            continue;
        }
        // The shortest way back to `f` inside the component, by breadth-first search.
        let mut back: BTreeMap<&String, &String> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::from([f]);
        'search: while let Some(g) = queue.pop_front() {
            for to in graph[g].keys().filter(|to| component.contains(to)) {
                if to == f {
                    back.insert(f, g);
                    break 'search;
                }
                if !back.contains_key(to) {
                    back.insert(to, g);
                    queue.push_back(to);
                }
            }
        }
        let mut path = vec![f];
        let mut g = back[f];
        while g != f {
            path.push(g);
            g = back[g];
        }
        path.push(f);
        path.reverse();
        let mut text = path.iter().map(|p| p.as_str()).collect::<Vec<_>>().join(" -> ");
        for pair in path.windows(2) {
            let names: Vec<&str> = graph[pair[0]][pair[1]].iter().map(String::as_str).collect();
            text += &format!("\n    {} -> {}: {}", pair[0], pair[1], names.join(", "));
        }
        if component.len() > path.len() - 1 {
            text += &format!(
                "\n    (the component also holds {})",
                component.iter().filter(|c| !path.contains(c)).map(|c| c.as_str()).collect::<Vec<_>>().join(", ")
            );
        }
        out.push(text);
    }
    out
}

/// The library's files under `src`, as (path under src/ with `/`, text), the binary's left out.
fn library_files(src: &Path) -> Vec<(String, String)> {
    let mut files = Vec::new();
    let mut dirs = vec![src.to_path_buf()];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).expect("src/ is readable") {
            let path = entry.expect("src/ is readable").path();
            let name = path.strip_prefix(src).expect("under src/").to_string_lossy().replace('\\', "/");
            if BINARY.iter().any(|b| name == b.trim_end_matches('/') || (b.ends_with('/') && name.starts_with(b))) {
                continue;
            }
            if path.is_dir() {
                dirs.push(path);
            } else if name.ends_with(".rs") {
                files.push((name, std::fs::read_to_string(&path).expect("a source file is readable")));
            }
        }
    }
    files.sort();
    files
}

#[test]
fn no_file_of_the_library_imports_from_a_file_that_imports_it_back() {
    let files = library_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    assert!(files.iter().any(|(f, _)| f == "lib.rs") && files.len() > 20, "src/ was read: {} files", files.len());
    let krate = Crate::parse(files.iter().map(|(f, t)| (f.as_str(), t.as_str())));
    let found = cycles(&krate.imports());
    assert!(
        found.is_empty(),
        "import cycles between files of src/ (move what both sides need to where it belongs, so that \
         the imports run one way):\n{}",
        found.join("\n")
    );
}

/// The import graph of an in-memory crate of (path under src/, text) files.
fn imports_of(files: &[(&str, &str)]) -> Graph {
    Crate::parse(files.iter().copied()).imports()
}

#[test]
fn two_files_that_import_each_other_are_a_cycle() {
    let graph = imports_of(&[
        ("lib.rs", "mod a;\nmod b;\nmod c;"),
        ("a.rs", "use crate::b::B;\npub struct A(B);"),
        ("b.rs", "pub struct B;\npub fn make() -> super::a::A { todo!() }"),
        ("c.rs", "// use crate::a::A;\nconst S: &str = \"crate::b::B\";\nfn f<'a>(c: &'a char) -> char { 'x' }"),
    ]);
    assert_eq!(cycles(&graph), ["a.rs -> b.rs -> a.rs\n    a.rs -> b.rs: crate::b::B\n    b.rs -> a.rs: super::a::A"]);
    assert!(graph["c.rs"].is_empty(), "comments and strings are no imports: {:?}", graph["c.rs"]);
}

#[test]
fn a_reexport_resolves_to_the_file_that_defines_the_item() {
    // `m/mod.rs` re-exports `d`'s item and defines one that `d` uses: no cycle, since the
    // re-export is not used in `m/mod.rs` itself.
    let graph = imports_of(&[
        ("lib.rs", "mod m;\nmod c;\npub use m::Thing;"),
        ("m/mod.rs", "mod d;\npub use d::*;\npub use self::d::Other as Renamed;\npub const LIMIT: u32 = 3;"),
        ("m/d.rs", "use super::LIMIT;\npub struct Thing([u8; LIMIT as usize]);\npub struct Other;"),
        ("c.rs", "use crate::Thing;\nuse crate::m::{self, Renamed};\nfn f() { let _ = m::LIMIT; }"),
    ]);
    assert!(cycles(&graph).is_empty(), "{:?}", cycles(&graph));
    let to = |f: &str| graph[f].keys().map(String::as_str).collect::<Vec<_>>();
    assert_eq!(to("c.rs"), ["m/d.rs", "m/mod.rs"]);
    assert_eq!(graph["c.rs"]["m/d.rs"], BTreeSet::from(["crate::Thing".to_string(), "crate::m::Renamed".to_string()]));
    assert_eq!(to("m/d.rs"), ["m/mod.rs"]);
    assert!(graph["lib.rs"].is_empty() && graph["m/mod.rs"].is_empty(), "{graph:?}");
}

#[test]
fn a_method_of_an_impl_in_another_file_is_defined_there() {
    // `b.rs` adds a method to `a`'s type and names the type; `a.rs` calls the method.
    let graph = imports_of(&[
        ("lib.rs", "mod a;\nmod b;\nmod c;"),
        (
            "a.rs",
            "pub struct S;\nimpl S {\n    pub fn own(&self) {}\n}\nfn f(s: &S) -> bool {\n    s.own();\n    s.added()\n}",
        ),
        ("b.rs", "use crate::a::S;\nimpl S {\n    pub fn added(&self) -> bool {\n        true\n    }\n}"),
        // Another type of the same name, with a method of the same name: not `a`'s.
        (
            "c.rs",
            "struct S;\nimpl S {\n    fn added(&self) -> bool {\n        false\n    }\n}\nfn g(s: &S) -> bool {\n    s.added()\n}",
        ),
    ]);
    assert_eq!(cycles(&graph), ["a.rs -> b.rs -> a.rs\n    a.rs -> b.rs: S::added\n    b.rs -> a.rs: crate::a::S"]);
    assert!(graph["c.rs"].is_empty(), "{:?}", graph["c.rs"]);
}

#[test]
fn a_glob_import_counts_the_names_the_code_uses() {
    let graph = imports_of(&[
        ("lib.rs", "mod a;\nmod b;"),
        ("a.rs", "pub struct Used;\npub struct Unused;"),
        (
            "b.rs",
            "use super::a::*;\nfn f(_: Used) {}\n#[cfg(test)]\nmod tests {\n    use super::*;\n    fn g(_: Used) {}\n}",
        ),
    ]);
    assert_eq!(graph["b.rs"]["a.rs"], BTreeSet::from(["Used".to_string()]));
    assert!(graph["a.rs"].is_empty());
}

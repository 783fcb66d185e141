//! Which types of object and material there are and which keys each takes: the one table that
//! the loader builds from and checks the keys of every `[[objects]]` and `[materials.NAME]` table
//! against (`scene::load`), whose lists its errors print, and which docs/scene-format.md
//! transcribes.
//!
//! `tests/suite/loader.rs` checks that the loader reads every key listed here for its type (giving it
//! another value changes the loaded scene), so the table cannot list a key the loader ignores;
//! and a key not listed for a type is an error, so the loader cannot read one the table lacks.

use std::marker::PhantomData;

use super::types::MaterialKind;

/// What the `type` of a table names, and the keys each type takes beyond the common ones: the
/// one list of types (the enum, spelt by strum as the scene file writes it) and of their keys
/// (`own_keys`, a `match` the compiler holds to every type).
pub trait TableType: Copy + Eq + std::str::FromStr + Into<&'static str> + strum::VariantArray + 'static {
    /// This type's own keys, in the order messages and docs list them.
    fn own_keys(self) -> &'static [&'static str];
}

spelled! {
    /// The `type` of an `[[objects]]` table: what the loader builds, and which keys it takes.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum ObjectKind {
        /// `Sphere`.
        Sphere,
        /// `Plane`.
        Plane,
        /// One `Triangle`, with or without vertex normals.
        Triangle,
        /// The book's rectangle: corner `p0` and edges `a`, `b`; two triangles.
        Rectangle,
        /// A tessellated disk.
        Disk,
        /// An axis-aligned box; twelve triangles.
        Box,
        /// A tessellated open or solid cylinder along y.
        Cylinder,
        /// A Sierpinski tetrahedron (gasket) of `level` subdivisions.
        Sierpinski,
        /// A triangle mesh from an OBJ or PLY file (`scene::mesh`).
        Mesh,
    }
}

impl TableType for ObjectKind {
    fn own_keys(self) -> &'static [&'static str] {
        match self {
            ObjectKind::Sphere => &["center", "radius"],
            ObjectKind::Plane => &["point", "normal"],
            ObjectKind::Triangle => &["v0", "v1", "v2", "n0", "n1", "n2"],
            ObjectKind::Rectangle => &["p0", "a", "b", "transform"],
            ObjectKind::Disk => &["center", "normal", "radius", "segments", "transform"],
            ObjectKind::Box => &["min", "max", "transform"],
            ObjectKind::Cylinder => &["y0", "y1", "radius", "solid", "segments", "transform"],
            ObjectKind::Sierpinski => &["center", "size", "level", "transform"],
            ObjectKind::Mesh => &["file", "smooth", "transform"],
        }
    }
}

impl TableType for MaterialKind {
    fn own_keys(self) -> &'static [&'static str] {
        match self {
            MaterialKind::Matte => &["ka", "kd", "cd"],
            MaterialKind::Phong => &["ka", "kd", "cd", "ks", "cs", "exp"],
            MaterialKind::Reflective => &["ka", "kd", "cd", "ks", "cs", "exp", "kr", "cr"],
            MaterialKind::Emissive => &["ls", "ce"],
            MaterialKind::Transparent => &["ka", "kd", "cd", "ks", "cs", "exp", "kr", "cr", "kt", "ior"],
            MaterialKind::Dielectric => &["ka", "kd", "cd", "ks", "cs", "exp", "eta_in", "eta_out", "cf_in", "cf_out"],
        }
    }
}

/// The keys of one kind of table: those every type takes, and per type (`T`) the others.
pub struct KeyTable<T> {
    /// What the tables are called in messages: `"object"`, `"material"`.
    pub noun: &'static str,
    /// Keys of every type (`type` among them).
    pub common: &'static [&'static str],
    types: PhantomData<T>,
}

/// `[[objects]]`.
pub const OBJECT_KEYS: KeyTable<ObjectKind> =
    KeyTable { noun: "object", common: &["type", "material", "shadows"], types: PhantomData };

/// `[materials.NAME]`.
pub const MATERIAL_KEYS: KeyTable<MaterialKind> = KeyTable { noun: "material", common: &["type"], types: PhantomData };

impl<T: TableType> KeyTable<T> {
    /// Every type, in the order messages and docs list them.
    pub fn types(&self) -> &'static [T] {
        T::VARIANTS
    }

    /// The type names, in table order.
    pub fn type_names(&self) -> Vec<&'static str> {
        self.types().iter().map(|&t| t.into()).collect()
    }

    /// Every key a table of type `kind` takes, the common keys first.
    pub fn keys_of(&self, kind: T) -> Vec<&'static str> {
        self.common.iter().chain(kind.own_keys()).copied().collect()
    }

    /// `Ok` if a table of type `kind` takes `key`; else the message for the error, which lists
    /// the keys it does take and suggests the nearest one to a misspelt key. The loader prefixes
    /// the file, line, column and the table's path (`objects[2]`).
    pub fn check(&self, kind: T, key: &str) -> Result<(), String> {
        let valid = self.keys_of(kind);
        if valid.contains(&key) {
            return Ok(());
        }
        let own = kind.own_keys();
        let this = self.describe(kind);
        let others: Vec<&str> =
            self.types().iter().filter(|t| t.own_keys().contains(&key)).map(|&t| t.into()).collect();
        let of_others = !others.is_empty();
        let others = format!("{} {}s", and_list(&others), self.noun);
        if of_others && key == "transform" {
            // Spheres, planes and triangles are written in world coordinates; a transform places
            // the shapes the loader tessellates from a canonical position.
            return Err(format!(
                "{this} takes no transform: give its {} in world coordinates (only {others} take a transform)",
                and_list(own),
            ));
        }
        if of_others {
            return Err(format!("{this} takes no {key} ({others} do); its keys are {}", valid.join(", ")));
        }
        let takes = format!("{this} takes {}", valid.join(", "));
        match suggestion(key, &valid) {
            Some(near) => Err(format!("unknown key {key}; did you mean {near}? ({takes})")),
            None => Err(format!("unknown key {key} ({takes})")),
        }
    }

    /// "a sphere", "an emissive material".
    fn describe(&self, kind: T) -> String {
        let kind: &str = kind.into();
        let article = if kind.starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" };
        match self.noun {
            "object" => format!("{article} {kind}"),
            noun => format!("{article} {kind} {noun}"),
        }
    }
}

/// "plane and disk", "rectangle, disk, box, cylinder, sierpinski and mesh".
fn and_list(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => one.to_string(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// The valid key nearest to `key` in optimal-string-alignment distance (edits and swaps of
/// neighbouring letters, ignoring case), if it is near enough to be a slip: at most one edit in
/// a key of up to 4 letters, two in a longer one. Ties go to the first in `valid`.
pub fn suggestion<'a>(key: &str, valid: &[&'a str]) -> Option<&'a str> {
    let limit = if key.chars().count() <= 4 { 1 } else { 2 };
    let key = key.to_lowercase();
    let mut best: Option<(usize, &'a str)> = None;
    for v in valid {
        let d = osa_distance(&key, &v.to_lowercase());
        if d <= limit && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, v));
        }
    }
    best.map(|(_, v)| v)
}

/// Levenshtein distance with transpositions of adjacent characters counted as one edit.
fn osa_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let w = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * w];
    for i in 0..=a.len() {
        d[i * w] = i;
    }
    for (j, x) in d.iter_mut().enumerate().take(w) {
        *x = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[(i - 1) * w + j] + 1).min(d[i * w + j - 1] + 1).min(d[(i - 1) * w + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[(i - 2) * w + j - 2] + 1);
            }
            d[i * w + j] = v;
        }
    }
    d[a.len() * w + b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        assert_eq!(osa_distance("raduis", "radius"), 1);
        assert_eq!(osa_distance("radus", "radius"), 1);
        assert_eq!(osa_distance("", "ka"), 2);
        assert_eq!(osa_distance("kd", "kd"), 0);
        assert_eq!(osa_distance("centre", "center"), 1);
        assert_eq!(osa_distance("colour", "color"), 1);
    }

    #[test]
    fn suggestions_are_near_misses_only() {
        let keys = OBJECT_KEYS.keys_of(ObjectKind::Sphere);
        assert_eq!(suggestion("raduis", &keys), Some("radius"));
        assert_eq!(suggestion("Center", &keys), Some("center"));
        assert_eq!(suggestion("colour", &keys), None);
        assert_eq!(suggestion("spin", &keys), None);
    }

    /// No type lists a key twice or repeats a common key.
    fn no_key_twice<T: TableType + std::fmt::Debug>(t: &KeyTable<T>) {
        for &kind in t.types() {
            let keys = t.keys_of(kind);
            for (i, k) in keys.iter().enumerate() {
                assert!(!keys[..i].contains(k), "{kind:?}: key {k} listed twice");
            }
        }
    }

    #[test]
    fn tables_have_no_duplicates() {
        no_key_twice(&OBJECT_KEYS);
        no_key_twice(&MATERIAL_KEYS);
    }
}

//! Which keys each type of object and material takes: the one table that the loader checks the
//! keys of every `[[objects]]` and `[materials.NAME]` table against (`scene::load`), whose
//! lists its errors print, and which docs/scene-format.md transcribes.
//!
//! `tests/loader.rs` checks that the loader reads every key listed here for its type (giving it
//! another value changes the loaded scene), so the table cannot list a key the loader ignores;
//! and a key not listed for a type is an error, so the loader cannot read one the table lacks.

/// The keys of one kind of table: those every type takes, and per type the others.
pub struct KeyTable {
    /// What the tables are called in messages: `"object"`, `"material"`.
    pub noun: &'static str,
    /// Keys of every type (`type` among them).
    pub common: &'static [&'static str],
    /// Each type's name and its own keys, in the order messages and docs list them.
    pub types: &'static [(&'static str, &'static [&'static str])],
}

/// `[[objects]]`.
pub const OBJECT_KEYS: KeyTable = KeyTable {
    noun: "object",
    common: &["type", "material", "shadows"],
    types: &[
        ("sphere", &["center", "radius"]),
        ("plane", &["point", "normal"]),
        ("triangle", &["v0", "v1", "v2", "n0", "n1", "n2"]),
        ("rectangle", &["p0", "a", "b", "transform"]),
        ("disk", &["center", "normal", "radius", "segments", "transform"]),
        ("box", &["min", "max", "transform"]),
        ("cylinder", &["y0", "y1", "radius", "solid", "segments", "transform"]),
        ("sierpinski", &["center", "size", "level", "transform"]),
        ("mesh", &["file", "smooth", "transform"]),
    ],
};

/// `[materials.NAME]`.
pub const MATERIAL_KEYS: KeyTable = KeyTable {
    noun: "material",
    common: &["type"],
    types: &[
        ("matte", &["ka", "kd", "cd"]),
        ("phong", &["ka", "kd", "cd", "ks", "cs", "exp"]),
        ("reflective", &["ka", "kd", "cd", "ks", "cs", "exp", "kr", "cr"]),
        ("emissive", &["ls", "ce"]),
    ],
};

impl KeyTable {
    /// The type names, in table order.
    pub fn type_names(&self) -> Vec<&'static str> {
        self.types.iter().map(|(t, _)| *t).collect()
    }

    /// Every key a table of type `kind` takes (the common keys first), or `None` for a type the
    /// table does not know.
    pub fn keys_of(&self, kind: &str) -> Option<Vec<&'static str>> {
        let (_, own) = self.types.iter().find(|(t, _)| *t == kind)?;
        Some(self.common.iter().chain(own.iter()).copied().collect())
    }

    /// `Ok` if a table of type `kind` (a type the table knows) takes `key`; else the message for
    /// the error, which lists the keys it does take and suggests the nearest one to a misspelt
    /// key. The loader prefixes the file, line, column and the table's path (`objects[2]`).
    pub fn check(&self, kind: &str, key: &str) -> Result<(), String> {
        let valid = self.keys_of(kind).unwrap_or_else(|| panic!("unknown {} type {kind}", self.noun));
        if valid.contains(&key) {
            return Ok(());
        }
        let own: Vec<_> = valid.iter().copied().filter(|k| !self.common.contains(k)).collect();
        let this = self.describe(kind);
        let others: Vec<_> = self.types.iter().filter(|(_, ks)| ks.contains(&key)).map(|(t, _)| *t).collect();
        let of_others = !others.is_empty();
        let others = format!("{} {}s", and_list(&others), self.noun);
        if of_others && key == "transform" {
            // Spheres, planes and triangles are written in world coordinates; a transform places
            // the shapes the loader tessellates from a canonical position.
            return Err(format!(
                "{this} takes no transform: give its {} in world coordinates (only {others} take a transform)",
                and_list(&own),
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
    fn describe(&self, kind: &str) -> String {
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
        let keys = OBJECT_KEYS.keys_of("sphere").unwrap();
        assert_eq!(suggestion("raduis", &keys), Some("radius"));
        assert_eq!(suggestion("Center", &keys), Some("center"));
        assert_eq!(suggestion("colour", &keys), None);
        assert_eq!(suggestion("spin", &keys), None);
    }

    /// No type lists a key twice or repeats a common key, and every type name is distinct.
    #[test]
    fn tables_have_no_duplicates() {
        for t in [&OBJECT_KEYS, &MATERIAL_KEYS] {
            let names = t.type_names();
            for (i, n) in names.iter().enumerate() {
                assert!(!names[..i].contains(n), "{} type {n} listed twice", t.noun);
            }
            for (kind, _) in t.types {
                let keys = t.keys_of(kind).unwrap();
                for (i, k) in keys.iter().enumerate() {
                    assert!(!keys[..i].contains(k), "{kind}: key {k} listed twice");
                }
            }
        }
    }
}

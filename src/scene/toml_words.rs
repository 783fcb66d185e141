//! serde's messages for a TOML value of the wrong type, in the words of the scene format, with
//! the key the value belongs to. serde speaks of Rust types ("invalid type: string "wide",
//! expected f64"); a user wrote TOML, so the loader says "camera.fov: expected a number, found
//! the string "wide"".

use std::ops::Range;

use toml::de::{DeTable, DeValue};

/// The dotted path of the deepest key whose value holds byte `offset` of `text`
/// (`lights[1].position`), or "" where none does or the text does not parse. Arrays of tables
/// count their elements (`objects[2]`); an element of an array of numbers belongs to its key.
pub fn key_path_at(text: &str, offset: usize) -> String {
    let Ok(doc) = DeTable::parse(text) else { return String::new() };
    let mut path = String::new();
    walk_table(doc.get_ref(), offset, &mut path);
    path
}

fn contains(span: &Range<usize>, offset: usize) -> bool {
    span.start <= offset && offset < span.end.max(span.start + 1)
}

fn walk_table(t: &DeTable, offset: usize, path: &mut String) {
    for (key, value) in t.iter() {
        // The offset is on a key of this table (an unknown key): the path is the table's.
        if contains(&key.span(), offset) {
            return;
        }
        // A table's value span may not cover its keys' values (a `[table]` header's span is the
        // header), so a key is entered when its value holds the offset or, for a table, when
        // one of its own keys does.
        let inside = contains(&value.span(), offset) || holds(value.get_ref(), offset);
        if inside {
            if !path.is_empty() {
                path.push('.');
            }
            path.push_str(key.get_ref());
            walk_value(value.get_ref(), offset, path);
            return;
        }
    }
}

/// Whether some key or value inside `v` holds the offset.
fn holds(v: &DeValue, offset: usize) -> bool {
    match v {
        DeValue::Table(t) => t
            .iter()
            .any(|(k, x)| contains(&k.span(), offset) || contains(&x.span(), offset) || holds(x.get_ref(), offset)),
        DeValue::Array(a) => a.iter().any(|x| contains(&x.span(), offset) || holds(x.get_ref(), offset)),
        _ => false,
    }
}

fn walk_value(v: &DeValue, offset: usize, path: &mut String) {
    match v {
        DeValue::Table(t) => walk_table(t, offset, path),
        DeValue::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                if let DeValue::Table(t) = x.get_ref()
                    && (contains(&x.span(), offset) || holds(x.get_ref(), offset))
                {
                    path.push_str(&format!("[{i}]"));
                    walk_table(t, offset, path);
                    return;
                }
            }
        }
        _ => {}
    }
}

/// serde's `invalid type: FOUND, expected WANTED` in the format's words:
/// `expected a number, found the string "wide"`; its `unknown field `x`, expected one of ...`
/// as the loader words an unknown key, with the nearest valid one. Other messages pass through
/// unchanged.
pub fn plain_message(msg: &str) -> String {
    if let Some(rest) = msg.strip_prefix("unknown field `")
        && let Some((key, rest)) = rest.split_once('`')
    {
        let valid: Vec<&str> = rest.split('`').skip(1).step_by(2).collect();
        let takes = if valid.is_empty() { String::new() } else { format!(" (valid: {})", valid.join(", ")) };
        return match super::keys::suggestion(key, &valid) {
            Some(near) => format!("unknown key {key}; did you mean {near}?{takes}"),
            None => format!("unknown key {key}{takes}"),
        };
    }
    let Some(rest) = msg.strip_prefix("invalid type: ") else { return msg.to_string() };
    let Some((found, expected)) = rest.rsplit_once(", expected ") else { return msg.to_string() };
    format!("expected {}, found {}", expected_words(expected), found_words(found))
}

fn expected_words(rust: &str) -> String {
    match rust {
        "f32" | "f64" => "a number".into(),
        "i8" | "i16" | "i32" | "i64" | "u8" | "u16" | "u32" | "u64" | "usize" => "an integer".into(),
        "a sequence" => "a list".into(),
        "a map" => "a table".into(),
        "a boolean" | "a string" => rust.into(),
        s if s.starts_with("struct ") => "a table".into(),
        s => s.into(),
    }
}

fn found_words(serde: &str) -> String {
    let quoted = |prefix: &str| serde.strip_prefix(prefix).map(|v| v.trim_matches('`').to_string());
    if let Some(v) = serde.strip_prefix("string ") {
        format!("the string {v}")
    } else if let Some(v) = quoted("floating point ") {
        format!("the number {v}")
    } else if let Some(v) = quoted("integer ") {
        format!("the integer {v}")
    } else if let Some(v) = quoted("boolean ") {
        v
    } else {
        match serde {
            "sequence" => "a list".into(),
            "map" => "a table".into(),
            s => s.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rust_type_names_become_format_words() {
        assert_eq!(
            plain_message("invalid type: string \"wide\", expected f64"),
            "expected a number, found the string \"wide\""
        );
        assert_eq!(
            plain_message("invalid type: floating point `1.5`, expected i64"),
            "expected an integer, found the number 1.5"
        );
        assert_eq!(
            plain_message("invalid type: integer `1`, expected a boolean"),
            "expected a boolean, found the integer 1"
        );
        assert_eq!(plain_message("invalid type: sequence, expected f64"), "expected a number, found a list");
        assert_eq!(
            plain_message("invalid type: integer `3`, expected struct RawCamera"),
            "expected a table, found the integer 3"
        );
        assert_eq!(
            plain_message("unknown field `widht`, expected one of `width`, `height`"),
            "unknown key widht; did you mean width? (valid: width, height)"
        );
        assert_eq!(
            plain_message("unknown field `rendr`, expected one of `render`, `camera`, `ambient`"),
            "unknown key rendr; did you mean render? (valid: render, camera, ambient)"
        );
        // Anything else is left as serde wrote it.
        assert_eq!(plain_message("unclosed table, expected `]`"), "unclosed table, expected `]`");
    }

    #[test]
    fn the_path_names_the_key_and_the_array_element() {
        let text = "[camera]\nfov = \"wide\"\n[[lights]]\ntype = \"point\"\n[[lights]]\nposition = [1, 2, \"x\"]\n";
        assert_eq!(key_path_at(text, text.find("\"wide\"").unwrap()), "camera.fov");
        assert_eq!(key_path_at(text, text.find("\"x\"").unwrap()), "lights[1].position");
        // On a key, the path is its table's.
        assert_eq!(key_path_at(text, text.find("position").unwrap()), "lights[1]");
        // Negative control: an offset past every value names nothing.
        assert_eq!(key_path_at(text, text.len() + 5), "");
    }
}

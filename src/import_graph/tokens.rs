//! The import graph's reading of Rust text: its words, with comments, strings and character
//! literals stripped, and the two constructs read straight from them (a `use` tree, the type of
//! an `impl` block).

/// The words of a file with comments, strings, character literals and lifetimes removed:
/// identifiers (raw ones keep their `r#`), `::`, and single punctuation characters.
pub(super) fn tokens(src: &str) -> Vec<String> {
    let c: Vec<char> = src.chars().collect();
    let at = |i: usize| c.get(i).copied().unwrap_or('\0');
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && at(i + 1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && at(i + 1) == '*' {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if let Some(end) = string_end(&c, i) {
            i = end;
        } else if ch == '\'' || (ch == 'b' && at(i + 1) == '\'') {
            let q = if ch == 'b' { i + 1 } else { i };
            if at(q + 1) == '\\' {
                i = q + 3;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if at(q + 2) == '\'' {
                i = q + 3;
            } else {
                // A lifetime or label: its name is not a path.
                i = q + 1;
                while ident(at(i)) {
                    i += 1;
                }
            }
        } else if ident(ch) && !ch.is_ascii_digit() {
            let start = i;
            if ch == 'r' && at(i + 1) == '#' && ident(at(i + 2)) {
                i += 2;
            }
            while ident(at(i)) {
                i += 1;
            }
            out.push(c[start..i].iter().collect());
        } else if ch.is_ascii_digit() {
            while ident(at(i)) || (at(i) == '.' && at(i + 1).is_ascii_digit()) {
                i += 1;
            }
        } else if ch == ':' && at(i + 1) == ':' {
            out.push("::".into());
            i += 2;
        } else {
            out.push(ch.to_string());
            i += 1;
        }
    }
    out
}

/// Where the string literal starting at `i` ends (plain, byte, C or raw), if one starts there.
fn string_end(c: &[char], i: usize) -> Option<usize> {
    let at = |i: usize| c.get(i).copied().unwrap_or('\0');
    let mut j = i;
    if matches!(at(j), 'b' | 'c') {
        j += 1;
    }
    if at(j) == 'r' && matches!(at(j + 1), '#' | '"') {
        let hashes = c[j + 1..].iter().take_while(|&&h| h == '#').count();
        if at(j + 1 + hashes) != '"' {
            return None;
        }
        let mut k = j + 2 + hashes;
        while k < c.len() {
            if c[k] == '"' && (1..=hashes).all(|h| at(k + h) == '#') {
                return Some(k + 1 + hashes);
            }
            k += 1;
        }
        return Some(c.len());
    }
    if at(j) != '"' {
        return None;
    }
    let mut k = j + 1;
    while k < c.len() {
        match c[k] {
            '\\' => k += 2,
            '"' => return Some(k + 1),
            _ => k += 1,
        }
    }
    Some(c.len())
}

/// The type an `impl` block is for, from the tokens after `impl`: its last path segment, or
/// `None` for a trait's impl (`impl Trait for Type`).
pub(super) fn impl_type(t: &[String]) -> Option<String> {
    let mut angle = 0;
    let mut ty = None;
    for w in t.iter().take_while(|w| *w != "{") {
        match w.as_str() {
            "<" => angle += 1,
            ">" => angle -= 1,
            "for" | "where" => return None,
            _ if angle == 0 && w.chars().next().is_some_and(|c| c.is_alphabetic() || c == '_') => ty = Some(w.clone()),
            _ => {}
        }
    }
    ty
}

/// Reads a `use` tree from `t[*pos]` (after `use`) into `out`, below `prefix`.
pub(super) fn use_tree(t: &[String], pos: &mut usize, prefix: &[String], out: &mut Vec<(String, Vec<String>)>) {
    let mut path = prefix.to_vec();
    while *pos < t.len() {
        match t[*pos].as_str() {
            "::" => *pos += 1,
            "{" => {
                *pos += 1;
                while *pos < t.len() && t[*pos] != "}" {
                    use_tree(t, pos, &path, out);
                    if t.get(*pos).is_some_and(|s| s == ",") {
                        *pos += 1;
                    }
                }
                *pos += 1;
                return;
            }
            "*" => {
                *pos += 1;
                out.push(("*".into(), path));
                return;
            }
            word => {
                *pos += 1;
                if word != "self" || path.is_empty() {
                    path.push(word.into());
                }
                if t.get(*pos).is_some_and(|s| s == "::") {
                    continue;
                }
                let mut name = path.last().cloned().unwrap_or_default();
                if t.get(*pos).is_some_and(|s| s == "as") {
                    name = t.get(*pos + 1).cloned().unwrap_or_default();
                    *pos += 2;
                }
                out.push((name, path));
                return;
            }
        }
    }
}

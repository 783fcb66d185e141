//! Wavefront OBJ: the `v`, `vn` and `f` statements, everything else (texture coordinates,
//! groups, materials, free-form geometry) skipped. Errors give the line and column.
//!
//! Indices count from 1, or back from the last record defined so far when negative. A positive
//! index may refer to a vertex defined further down the file (nothing in the format forbids
//! it), so those beyond the count so far are checked once the file has been read.

use std::path::Path;

use glam::DVec3;

use super::{Located, MeshData, NO_NORMAL, Normals};
use crate::scene::error::{SceneError, end_error, text_error};

/// One whitespace-separated word of a statement, where it is in the file.
#[derive(Clone, Copy)]
struct Token<'a> {
    text: &'a [u8],
    line: usize,
    /// Byte offset in the file.
    at: usize,
}

/// A positive index beyond the records defined when its face was read.
struct Forward {
    index: i64,
    normal: bool,
    line: usize,
    at: usize,
}

struct Reader<'a> {
    path: &'a Path,
    bytes: &'a [u8],
    positions: Vec<DVec3>,
    normals: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    normal_index: Vec<[u32; 3]>,
    face_at: Vec<u64>,
    forward: Vec<Forward>,
    any_normal: bool,
}

pub fn parse(bytes: &[u8], path: &Path) -> Result<MeshData, SceneError> {
    let mut r = Reader {
        path,
        bytes,
        positions: Vec::new(),
        normals: Vec::new(),
        triangles: Vec::new(),
        normal_index: Vec::new(),
        face_at: Vec::new(),
        forward: Vec::new(),
        any_normal: false,
    };
    let mut tokens = Vec::new();
    let mut corners = Vec::new();
    let mut pos = 0;
    let mut line = 0;
    while pos < bytes.len() {
        tokens.clear();
        // A statement is one line, or several joined by a `\` at the end of each but the last.
        loop {
            line += 1;
            let end = bytes[pos..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |i| pos + i);
            let start = pos;
            pos = end + 1;
            let mut text = &bytes[start..end];
            if let Some(hash) = text.iter().position(|&b| b == b'#') {
                text = &text[..hash];
            }
            let text = text.trim_ascii_end();
            let (text, continued) = match text.strip_suffix(b"\\") {
                Some(t) => (t, true),
                None => (text, false),
            };
            split(text, start, line, &mut tokens);
            if !continued || pos >= bytes.len() {
                break;
            }
        }
        let Some(first) = tokens.first() else { continue };
        match first.text {
            b"v" => {
                let p = r.vector(&tokens, "v")?;
                r.positions.push(p);
            }
            b"vn" => {
                let n = r.vector(&tokens, "vn")?;
                r.normals.push(n);
            }
            b"f" => r.face(&tokens, &mut corners)?,
            _ => {}
        }
    }
    r.finish()
}

/// Appends the words of `text` (which starts at byte `start` of the file) to `out`.
fn split<'a>(text: &'a [u8], start: usize, line: usize, out: &mut Vec<Token<'a>>) {
    out.extend(crate::scene::words::words(text).map(|(at, text)| Token { text, line, at: start + at }));
}

fn show(text: &[u8]) -> String {
    String::from_utf8_lossy(text).into_owned()
}

impl Reader<'_> {
    fn err(&self, line: usize, at: usize, field: &str, message: impl Into<String>) -> SceneError {
        text_error(self.path, self.bytes, line, at, field, message)
    }

    fn at(&self, t: &Token, field: &str, message: impl Into<String>) -> SceneError {
        self.err(t.line, t.at, field, message)
    }

    /// `v x y z` or `vn x y z`. Values after the third (a `v`'s w or vertex colour) are ignored.
    fn vector(&self, tokens: &[Token], what: &str) -> Result<DVec3, SceneError> {
        if tokens.len() < 4 {
            let got = tokens.len() - 1;
            return Err(self.at(&tokens[0], what, format!("needs 3 coordinates, got {got}")));
        }
        let mut c = [0.0; 3];
        for (x, t) in c.iter_mut().zip(&tokens[1..4]) {
            let v = std::str::from_utf8(t.text).ok().and_then(|s| s.parse::<f64>().ok());
            *x = match v {
                Some(v) if v.is_finite() => v,
                Some(_) => return Err(self.at(t, what, format!("`{}` is not a finite number", show(t.text)))),
                None => return Err(self.at(t, what, format!("`{}` is not a number", show(t.text)))),
            };
        }
        Ok(DVec3::from_array(c))
    }

    /// `f a b c ...`, each corner `v`, `v/vt`, `v//vn` or `v/vt/vn`; fanned from its first
    /// corner, which is right for the convex polygons OBJ files hold.
    fn face(&mut self, tokens: &[Token], corners: &mut Vec<(u32, u32)>) -> Result<(), SceneError> {
        let f = &tokens[0];
        if tokens.len() < 4 {
            let got = tokens.len() - 1;
            return Err(self.at(f, "f", format!("a face needs at least 3 vertices, got {got}")));
        }
        corners.clear();
        for t in &tokens[1..] {
            let mut parts = t.text.split(|&b| b == b'/');
            let v = parts.next().unwrap_or_default();
            let vt = parts.next().unwrap_or_default();
            let vn = parts.next();
            if parts.next().is_some() {
                return Err(self.at(t, "f", format!("`{}` is not a corner (v, v/vt, v//vn or v/vt/vn)", show(t.text))));
            }
            if !vt.is_empty() && index_value(vt).is_none() {
                return Err(self.at(t, "f", format!("`{}` is not a texture coordinate index", show(vt))));
            }
            let vi = self.index(Token { text: v, ..*t }, false)?;
            let ni = match vn {
                Some(n) if !n.is_empty() => {
                    self.any_normal = true;
                    // The normal index ends the corner; its own column, for an error about it.
                    let at = t.at + t.text.len() - n.len();
                    self.index(Token { text: n, at, ..*t }, true)?
                }
                _ => NO_NORMAL,
            };
            corners.push((vi, ni));
        }
        for k in 1..corners.len() - 1 {
            let (a, b, c) = (corners[0], corners[k], corners[k + 1]);
            self.triangles.push([a.0, b.0, c.0]);
            self.normal_index.push([a.1, b.1, c.1]);
            self.face_at.push(f.line as u64);
        }
        Ok(())
    }

    /// The 0-based record the index `t` refers to: a `vn` if `normal`, else a `v`.
    fn index(&mut self, t: Token, normal: bool) -> Result<u32, SceneError> {
        let (what, records) = if normal { ("normal", self.normals.len()) } else { ("vertex", self.positions.len()) };
        let at = t.at;
        let Some(i) = index_value(t.text) else {
            return Err(self.err(t.line, at, "f", format!("`{}` is not a {what} index", show(t.text))));
        };
        let records = records as i64;
        let resolved = match i {
            0 => return Err(self.err(t.line, at, "f", format!("{what} index 0: OBJ indices count from 1"))),
            i if i < 0 => {
                if records + i < 0 {
                    return Err(self.err(
                        t.line,
                        at,
                        "f",
                        format!("{what} index {i} reaches before the first {what}: {records} defined above this line"),
                    ));
                }
                records + i
            }
            i => {
                if i > records {
                    self.forward.push(Forward { index: i, normal, line: t.line, at });
                }
                i - 1
            }
        };
        // NO_NORMAL is u32::MAX, so the largest usable index is one below it.
        if resolved >= i64::from(NO_NORMAL) {
            return Err(self.err(t.line, at, "f", format!("{what} index {i} is too large (at most {NO_NORMAL})")));
        }
        Ok(resolved as u32)
    }

    /// Checks forward references against the final counts and gives the mesh.
    fn finish(self) -> Result<MeshData, SceneError> {
        for f in &self.forward {
            let (what, records, lines) = match f.normal {
                true => ("normal", self.normals.len(), ["normal", "normals", "vn"]),
                false => ("vertex", self.positions.len(), ["vertex", "vertices", "v"]),
            };
            if f.index > records as i64 {
                let noun = if records == 1 { lines[0] } else { lines[1] };
                let msg = format!(
                    "{what} index {} is out of range: the file has {records} {noun} (`{}` lines)",
                    f.index, lines[2]
                );
                return Err(self.err(f.line, f.at, "f", msg));
            }
        }
        if self.triangles.is_empty() {
            return Err(end_error(self.path, self.bytes, "", "the file ends with no faces (`f` statements)"));
        }
        let normals = if self.any_normal {
            Normals::PerCorner { normals: self.normals, index: self.normal_index }
        } else {
            Normals::None
        };
        Ok(MeshData {
            positions: self.positions,
            triangles: self.triangles,
            normals,
            face_at: self.face_at,
            located: Located::Line,
        })
    }
}

/// An integer index, or `None` for anything else.
fn index_value(text: &[u8]) -> Option<i64> {
    std::str::from_utf8(text).ok()?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obj(text: &str) -> Result<MeshData, SceneError> {
        parse(text.as_bytes(), Path::new("m.obj"))
    }

    #[track_caller]
    fn fails(text: &str, at: &str, message: &str) {
        let e = obj(text).expect_err("parsed").to_string();
        assert!(e.starts_with(&format!("m.obj:{at}: ")), "{e}");
        assert!(e.contains(message), "{e}");
    }

    const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

    #[test]
    fn quads_and_n_gons_are_fanned_from_their_first_corner() {
        let m = obj(&format!("{SQUARE}v 0.5 2 0\nf 1 2 3 4\nf 1 2 3 5 4\n")).unwrap();
        assert_eq!(m.triangles, [[0, 1, 2], [0, 2, 3], [0, 1, 2], [0, 2, 4], [0, 4, 3]]);
        assert_eq!(m.face_at, [6, 6, 7, 7, 7]);
        assert_eq!(m.normals, Normals::None);
        assert_eq!(m.positions[4], DVec3::new(0.5, 2.0, 0.0));
    }

    #[test]
    fn corner_forms_and_negative_indices() {
        let text =
            format!("{SQUARE}vt 0 0\nvn 0 0 1\nvn 0 1 0\nf 1/1 2/1 3/1\nf 1//2 2//1 3//2\nf -4/1/-1 -3/1/-2 -2\n");
        let m = obj(&text).unwrap();
        assert_eq!(m.triangles, [[0, 1, 2], [0, 1, 2], [0, 1, 2]]);
        let Normals::PerCorner { normals, index } = m.normals else { panic!("no normals") };
        assert_eq!(normals, [DVec3::Z, DVec3::Y]);
        assert_eq!(index, [[NO_NORMAL; 3], [1, 0, 1], [1, 0, NO_NORMAL]]);
    }

    #[test]
    fn comments_blank_lines_crlf_and_continuations() {
        let text = "# a comment\r\n\r\nv 0 0 0 # the origin\r\nv 1 0 0\r\nv 0 1 0 1.0 0.5 0.5\r\n\
                    o thing\r\ng a b\r\nusemtl red\r\nf 1 \\\r\n  2 \\\n 3\r\nf 3 2 1\n";
        let m = obj(text).unwrap();
        assert_eq!(m.triangles, [[0, 1, 2], [2, 1, 0]]);
        // The continued face is at its first line; the next statement's line counts all three.
        assert_eq!(m.face_at, [9, 12]);
        assert_eq!(m.positions[2], DVec3::Y, "a vertex colour after x y z is ignored");
    }

    #[test]
    fn positive_indices_may_refer_forward() {
        let m = obj("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
        assert_eq!(m.triangles, [[0, 1, 2]]);
        fails("f 1 2 4\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", "1:7", "vertex index 4 is out of range: the file has 3 vertices");
    }

    #[test]
    fn bad_indices_are_located() {
        fails(&format!("{SQUARE}f 1 2 5\n"), "5:7", "vertex index 5 is out of range: the file has 4 vertices");
        fails(&format!("{SQUARE}f 1 -5 2\n"), "5:5", "vertex index -5 reaches before the first vertex: 4 defined");
        fails(&format!("{SQUARE}f 0 1 2\n"), "5:3", "vertex index 0: OBJ indices count from 1");
        fails(&format!("{SQUARE}vn 0 0 1\nf 1//1 2//1 3//2\n"), "6:16", "normal index 2 is out of range");
        fails(&format!("{SQUARE}f 1//0 2 3\n"), "5:6", "normal index 0");
        fails(&format!("{SQUARE}f 1 x 3\n"), "5:5", "`x` is not a vertex index");
        fails(&format!("{SQUARE}f 1 2/q 3\n"), "5:5", "`q` is not a texture coordinate index");
        fails(&format!("{SQUARE}f 1 2 3/1/1/1\n"), "5:7", "is not a corner");
        fails(&format!("{SQUARE}f 1 2 99999999999\n"), "5:7", "too large");
    }

    #[test]
    fn bad_vertices_and_faces_are_located() {
        fails("v 0 0\nf 1 1 1\n", "1:1", "v: needs 3 coordinates, got 2");
        fails("v 0 0 nan\n", "1:7", "`nan` is not a finite number");
        fails("v 0 -inf 0\n", "1:5", "`-inf` is not a finite number");
        fails("vn 0 0 1e400\n", "1:8", "vn: `1e400` is not a finite number");
        fails("v 0 0 1,5\n", "1:7", "`1,5` is not a number");
        fails(&format!("{SQUARE}f 1 2\n"), "5:1", "a face needs at least 3 vertices, got 2");
        fails(&format!("{SQUARE}f\n"), "5:1", "got 0");
    }

    #[test]
    fn a_file_without_faces_is_an_error_at_its_end() {
        fails(SQUARE, "5:1", "the file ends with no faces");
        fails("", "1:1", "no faces");
        fails("v 0 0 0\nl 1 1", "2:6", "no faces");
    }

    /// Columns count characters, as the scene loader's do, not bytes.
    #[test]
    fn columns_count_characters() {
        fails("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nvn é 0 0\n", "5:4", "`é` is not a number");
    }
}

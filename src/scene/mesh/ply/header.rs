//! The PLY header: its elements and their properties, their types, and what the reader does with
//! each; `read_header` reads and checks it.

use std::path::Path;

use crate::scene::error::{SceneError, end_error, text_error};

/// PLY's scalar types.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Ty {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Ty {
    pub(super) fn parse(name: &str) -> Option<Ty> {
        Some(match name {
            "char" | "int8" => Ty::I8,
            "uchar" | "uint8" => Ty::U8,
            "short" | "int16" => Ty::I16,
            "ushort" | "uint16" => Ty::U16,
            "int" | "int32" => Ty::I32,
            "uint" | "uint32" => Ty::U32,
            "float" | "float32" => Ty::F32,
            "double" | "float64" => Ty::F64,
            _ => return None,
        })
    }

    pub(super) fn size(self) -> usize {
        match self {
            Ty::I8 | Ty::U8 => 1,
            Ty::I16 | Ty::U16 => 2,
            Ty::I32 | Ty::U32 | Ty::F32 => 4,
            Ty::F64 => 8,
        }
    }

    pub(super) fn is_int(self) -> bool {
        !matches!(self, Ty::F32 | Ty::F64)
    }
}

const TYPES: &str = "char, uchar, short, ushort, int, uint, float, double (or int8 ... float64)";

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Scalar(Ty),
    List { count: Ty, item: Ty },
}

/// What the reader does with a property's values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Use {
    Skip,
    /// x, y, z, nx, ny, nz: slot 0..6 of a vertex.
    Vertex(usize),
    FaceIndices,
}

pub(super) struct Property {
    pub(super) name: String,
    pub(super) kind: Kind,
    pub(super) used: Use,
}

pub(super) struct Element {
    pub(super) name: String,
    pub(super) count: u64,
    pub(super) properties: Vec<Property>,
    pub(super) line: usize,
    /// Byte offset of its `element` line.
    pub(super) at: usize,
}

impl Element {
    /// The fewest bytes one element takes in binary: every list empty.
    pub(super) fn min_size(&self) -> u64 {
        let size = |p: &Property| match p.kind {
            Kind::Scalar(t) => t.size(),
            Kind::List { count, .. } => count.size(),
        };
        self.properties.iter().map(size).sum::<usize>() as u64
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Encoding {
    Ascii,
    Binary { big: bool },
}

pub(super) struct Header {
    pub(super) encoding: Encoding,
    pub(super) elements: Vec<Element>,
    /// Offset of the first byte after `end_header`'s line.
    pub(super) data: usize,
    /// Lines up to and including `end_header`.
    pub(super) lines: usize,
    /// The `vertex` element's count.
    pub(super) vertices: u64,
    pub(super) has_normals: bool,
}

pub(super) fn read_header(bytes: &[u8], path: &Path) -> Result<Header, SceneError> {
    let err = |line, at, field: &str, msg: String| text_error(path, bytes, line, at, field, msg);
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut pos = 0;
    let mut line = 0;
    loop {
        if pos >= bytes.len() {
            let msg = "the file ends inside the header (no `end_header` line)";
            return Err(end_error(path, bytes, "header", msg));
        }
        line += 1;
        let start = pos;
        let end = bytes[pos..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |i| pos + i);
        pos = end + 1;
        let text = bytes[start..end].trim_ascii_end();
        if line == 1 {
            if text != b"ply" {
                let msg = "not a PLY file: its first line must be `ply`".to_string();
                return Err(err(1, 0, "header", msg));
            }
            continue;
        }
        let Ok(text) = std::str::from_utf8(text) else {
            return Err(err(line, start, "header", "the header line is not text".to_string()));
        };
        // Each word with its byte offset in the file, for columns.
        let words: Vec<(&str, usize)> = text
            .split_ascii_whitespace()
            .map(|w| (w, start + (w.as_ptr() as usize - text.as_ptr() as usize)))
            .collect();
        let Some(&(keyword, _)) = words.first() else { continue };
        let word = |k: usize| words.get(k).copied();
        match keyword {
            "comment" | "obj_info" => {}
            "format" => {
                let (Some((f, f_at)), Some((v, v_at))) = (word(1), word(2)) else {
                    return Err(err(line, start, "format", "expected `format ENCODING 1.0`".into()));
                };
                encoding = Some(match f {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::Binary { big: false },
                    "binary_big_endian" => Encoding::Binary { big: true },
                    _ => {
                        let msg = format!(
                            "unsupported format `{f}` (expected ascii, binary_little_endian or binary_big_endian)"
                        );
                        return Err(err(line, f_at, "format", msg));
                    }
                });
                if v != "1.0" {
                    return Err(err(line, v_at, "format", format!("unsupported PLY version `{v}` (only 1.0)")));
                }
            }
            "element" => {
                let (Some((name, _)), Some((count, count_at))) = (word(1), word(2)) else {
                    return Err(err(line, start, "element", "expected `element NAME COUNT`".into()));
                };
                let Ok(count) = count.parse::<u64>() else {
                    let msg = format!("`{count}` is not an element count");
                    return Err(err(line, count_at, name, msg));
                };
                elements.push(Element { name: name.to_string(), count, properties: Vec::new(), line, at: start });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(err(line, start, "property", "a property before any `element` line".into()));
                };
                let ty = |(name, at): (&str, usize)| {
                    Ty::parse(name).ok_or_else(|| {
                        let msg = format!("unsupported property type `{name}` (PLY's types are {TYPES})");
                        err(line, at, &element.name, msg)
                    })
                };
                let (kind, name) = match (word(1), word(2), word(3), word(4)) {
                    (Some(("list", _)), Some(c), Some(i), Some((name, _))) => {
                        let count = ty(c)?;
                        if !count.is_int() {
                            let msg = format!("a list's length type must be an integer type, not `{}`", c.0);
                            return Err(err(line, c.1, &element.name, msg));
                        }
                        (Kind::List { count, item: ty(i)? }, name)
                    }
                    (Some(("list", _)), ..) => {
                        let msg = "expected `property list COUNT_TYPE ITEM_TYPE NAME`".into();
                        return Err(err(line, start, &element.name, msg));
                    }
                    (Some(t), Some((name, _)), None, _) => (Kind::Scalar(ty(t)?), name),
                    _ => return Err(err(line, start, &element.name, "expected `property TYPE NAME`".into())),
                };
                element.properties.push(Property { name: name.to_string(), kind, used: Use::Skip });
            }
            "end_header" => {
                let Some(encoding) = encoding else {
                    return Err(err(line, start, "format", "the header has no `format` line".into()));
                };
                let mut header = Header {
                    encoding,
                    elements,
                    data: pos.min(bytes.len()),
                    lines: line,
                    vertices: 0,
                    has_normals: false,
                };
                plan(&mut header, &err, (line, start))?;
                return Ok(header);
            }
            other => {
                return Err(err(line, start, "header", format!("unknown header keyword `{other}`")));
            }
        }
    }
}

/// Marks the properties the mesh needs and checks that the header has them: the `vertex`
/// element with `x`, `y`, `z` numbers (and all or none of `nx`, `ny`, `nz`), the `face` element
/// with an integer list of vertex indices. `end` is the line and offset of `end_header`.
fn plan(
    header: &mut Header,
    err: &impl Fn(usize, usize, &str, String) -> SceneError,
    end: (usize, usize),
) -> Result<(), SceneError> {
    let Some(v) = header.elements.iter_mut().find(|e| e.name == "vertex") else {
        return Err(err(end.0, end.1, "header", "the header declares no `vertex` element".into()));
    };
    for (slot, name) in ["x", "y", "z", "nx", "ny", "nz"].iter().enumerate() {
        if let Some(p) = v.properties.iter_mut().find(|p| p.name == *name) {
            if !matches!(p.kind, Kind::Scalar(_)) {
                return Err(err(v.line, v.at, "vertex", format!("property `{name}` is a list, not a number")));
            }
            p.used = Use::Vertex(slot);
        }
    }
    let has = |n: &str| v.properties.iter().any(|p| p.name == n);
    for axis in ["x", "y", "z"] {
        if !has(axis) {
            return Err(err(v.line, v.at, "vertex", format!("the vertex element has no `{axis}` property")));
        }
    }
    let normals = ["nx", "ny", "nz"].map(has);
    if normals.contains(&true) && normals.contains(&false) {
        return Err(err(v.line, v.at, "vertex", "give all three of nx, ny, nz or none".into()));
    }
    header.has_normals = normals[0];
    header.vertices = v.count;
    let Some(f) = header.elements.iter_mut().find(|e| e.name == "face") else {
        return Err(err(end.0, end.1, "header", "the header declares no `face` element".into()));
    };
    let Some(p) = f.properties.iter_mut().find(|p| p.name == "vertex_indices" || p.name == "vertex_index") else {
        let msg = "the face element has no `vertex_indices` (or `vertex_index`) list".into();
        return Err(err(f.line, f.at, "face", msg));
    };
    match p.kind {
        Kind::List { item, .. } if item.is_int() => p.used = Use::FaceIndices,
        Kind::List { .. } => {
            return Err(err(f.line, f.at, "face", format!("`{}` must be a list of integers", p.name)));
        }
        Kind::Scalar(_) => return Err(err(f.line, f.at, "face", format!("`{}` must be a list", p.name))),
    }
    Ok(())
}

/// `element[i].property`, the field an error about a value names.
pub(super) fn field(e: &Element, i: u64, p: &Property) -> String {
    format!("{}[{i}].{}", e.name, p.name)
}

//! ASCII PLY data: one element per line, its values separated by spaces, in header order.

use std::path::Path;

use super::header::{Element, Header, Kind, Property, Ty, Use, field};
use super::out::Out;
use crate::scene::error::{SceneError, end_error, text_error};

/// One value as written, and its byte offset in the file.
type Word<'a> = (&'a [u8], usize);

pub(super) fn read(bytes: &[u8], path: &Path, header: &Header, out: &mut Out) -> Result<(), SceneError> {
    let err = |line, at, field: &str, msg: String| text_error(path, bytes, line, at, field, msg);
    let mut pos = header.data;
    let mut line = header.lines;
    let mut words: Vec<Word> = Vec::new();
    let mut corners = Vec::new();
    for e in &header.elements {
        // An element without properties has no values, so it takes no lines either.
        if e.properties.is_empty() {
            continue;
        }
        let is_vertex = e.properties.iter().any(|p| matches!(p.used, Use::Vertex(_)));
        let is_face = e.properties.iter().any(|p| p.used == Use::FaceIndices);
        // Each line holds at least one character and a separator per value: a count beyond what
        // the rest of the file could hold must not reserve memory for itself.
        let room = bytes.len().saturating_sub(pos) as u64 / (2 * e.properties.len() as u64);
        let expected = e.count.min(room) as usize;
        if is_vertex {
            out.positions.reserve(expected);
        }
        if is_face {
            out.triangles.reserve(expected);
        }
        for i in 0..e.count {
            let (text, start) = loop {
                if pos >= bytes.len() {
                    let msg =
                        format!("the file ends after {i} of the {} `{}` elements the header declares", e.count, e.name);
                    return Err(end_error(path, bytes, &e.name, msg));
                }
                line += 1;
                let start = pos;
                let end = bytes[pos..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |k| pos + k);
                pos = end + 1;
                let text = bytes[start..end].trim_ascii();
                if !text.is_empty() {
                    let lead = bytes[start..end].len() - bytes[start..end].trim_ascii_start().len();
                    break (text, start + lead);
                }
            };
            words.clear();
            split(text, start, &mut words);
            let mut w = words.iter().copied();
            let end_of_line = start + text.len();
            let mut next = |p: &Property| {
                w.next().ok_or_else(|| {
                    err(line, end_of_line, &field(e, i, p), format!("too few values: none for `{}`", p.name))
                })
            };
            let mut vertex = [0.0; 6];
            for p in &e.properties {
                let f = || field(e, i, p);
                match p.kind {
                    Kind::Scalar(ty) => {
                        let (t, at) = next(p)?;
                        let v = value(t, ty).map_err(|m| err(line, at, &f(), m))?;
                        if let Use::Vertex(slot) = p.used {
                            if !v.is_finite() {
                                return Err(err(line, at, &f(), format!("`{}` is not a finite number", show(t))));
                            }
                            vertex[slot] = v;
                        }
                    }
                    Kind::List { count, item } => {
                        let (t, at) = next(p)?;
                        let n = value(t, count).map_err(|m| err(line, at, &f(), m))?;
                        if n < 0.0 {
                            return Err(err(line, at, &f(), format!("negative list length {n}")));
                        }
                        if p.used == Use::FaceIndices && n < 3.0 {
                            let msg = format!("a face needs at least 3 vertices, got {n}");
                            return Err(err(line, at, &f(), msg));
                        }
                        corners.clear();
                        for _ in 0..n as u64 {
                            let (t, at) = next(p)?;
                            let x = value(t, item).map_err(|m| err(line, at, &f(), m))?;
                            if p.used == Use::FaceIndices {
                                if let Some(msg) = out.bad_index(x) {
                                    return Err(err(line, at, &f(), msg));
                                }
                                corners.push(x as u32);
                            }
                        }
                        if p.used == Use::FaceIndices {
                            out.face(&corners, line as u64);
                        }
                    }
                }
            }
            if let Some((t, at)) = w.next() {
                let msg = format!(
                    "`{}` is one value too many: the header gives `{}` {} properties",
                    show(t),
                    e.name,
                    e.properties.len()
                );
                return Err(err(line, at, &element_field(e, i), msg));
            }
            if is_vertex {
                out.vertex(&vertex);
            }
        }
    }
    Ok(())
}

fn element_field(e: &Element, i: u64) -> String {
    format!("{}[{i}]", e.name)
}

fn split<'a>(text: &'a [u8], start: usize, out: &mut Vec<Word<'a>>) {
    out.extend(crate::scene::words::words(text).map(|(at, w)| (w, start + at)));
}

fn show(t: &[u8]) -> String {
    String::from_utf8_lossy(t).into_owned()
}

/// The value `t` of type `ty`: integer types take integers in their range only.
fn value(t: &[u8], ty: Ty) -> Result<f64, String> {
    let s = std::str::from_utf8(t).unwrap_or("");
    if !ty.is_int() {
        return s.parse::<f64>().map_err(|_| format!("`{}` is not a number", show(t)));
    }
    let Ok(x) = s.parse::<i64>() else {
        return Err(format!("`{}` is not an integer", show(t)));
    };
    let (lo, hi) = match ty {
        Ty::I8 => (i8::MIN.into(), i8::MAX.into()),
        Ty::U8 => (0, u8::MAX.into()),
        Ty::I16 => (i16::MIN.into(), i16::MAX.into()),
        Ty::U16 => (0, u16::MAX.into()),
        Ty::I32 => (i32::MIN.into(), i32::MAX.into()),
        _ => (0, u32::MAX.into()),
    };
    if !(lo..=hi).contains(&x) {
        return Err(format!("{x} does not fit the property's type ({lo}..={hi})"));
    }
    Ok(x as f64)
}

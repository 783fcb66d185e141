//! Binary PLY data, either byte order: each element's properties packed in header order, a
//! list as its length then its items.

use std::path::Path;

use super::header::{Element, Header, Kind, Property, Ty, Use, field};
use super::out::Out;
use crate::scene::error::SceneError;

struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    big: bool,
}

impl Cursor<'_> {
    /// The next value of type `ty`, or `None` where the file ends first. Every type fits f64
    /// exactly, so one reader serves coordinates, lengths and indices.
    fn read(&mut self, ty: Ty) -> Option<f64> {
        let n = ty.size();
        let b = self.bytes.get(self.pos..self.pos + n)?;
        self.pos += n;
        macro_rules! num {
            ($t:ty) => {{
                let a = b.try_into().ok()?;
                (if self.big { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) }) as f64
            }};
        }
        Some(match ty {
            Ty::I8 => num!(i8),
            Ty::U8 => num!(u8),
            Ty::I16 => num!(i16),
            Ty::U16 => num!(u16),
            Ty::I32 => num!(i32),
            Ty::U32 => num!(u32),
            Ty::F32 => num!(f32),
            Ty::F64 => num!(f64),
        })
    }

    fn remaining(&self) -> u64 {
        (self.bytes.len() - self.pos) as u64
    }
}

pub(super) fn read(bytes: &[u8], path: &Path, header: &Header, big: bool, out: &mut Out) -> Result<(), SceneError> {
    let err = |offset: usize, field: String, message: String| SceneError::AtByte {
        path: path.to_path_buf(),
        offset: offset as u64,
        field,
        message,
    };
    let truncated = |at: usize, e: &Element, i: u64, p: &Property| {
        let msg = format!(
            "the file ends inside this value: truncated (the header declares {} `{}` elements)",
            e.count, e.name
        );
        err(at, field(e, i, p), msg)
    };
    let mut r = Cursor { bytes, pos: header.data, big };
    let mut corners = Vec::new();
    for e in &header.elements {
        let min = e.min_size();
        let need = u128::from(e.count) * u128::from(min);
        if need > u128::from(r.remaining()) {
            let msg = format!(
                "the header declares {} `{}` elements of at least {min} bytes each ({need} bytes), but only {} bytes follow",
                e.count,
                e.name,
                r.remaining()
            );
            return Err(err(r.pos, e.name.clone(), msg));
        }
        let is_vertex = e.properties.iter().any(|p| matches!(p.used, Use::Vertex(_)));
        let is_face = e.properties.iter().any(|p| p.used == Use::FaceIndices);
        let has_lists = e.properties.iter().any(|p| matches!(p.kind, Kind::List { .. }));
        if !is_vertex && !is_face && !has_lists {
            r.pos += need as usize;
            continue;
        }
        // The size check above bounds every count by the file's length.
        if is_vertex {
            out.positions.reserve(e.count as usize);
        }
        if is_face {
            out.triangles.reserve(e.count as usize);
        }
        for i in 0..e.count {
            let start = r.pos;
            let mut vertex = [0.0; 6];
            for p in &e.properties {
                let at = r.pos;
                match p.kind {
                    Kind::Scalar(ty) => {
                        let v = r.read(ty).ok_or_else(|| truncated(at, e, i, p))?;
                        if let Use::Vertex(slot) = p.used {
                            if !v.is_finite() {
                                return Err(err(at, field(e, i, p), format!("{v} is not a finite number")));
                            }
                            vertex[slot] = v;
                        }
                    }
                    Kind::List { count, item } => {
                        let n = r.read(count).ok_or_else(|| truncated(at, e, i, p))?;
                        if n < 0.0 {
                            return Err(err(at, field(e, i, p), format!("negative list length {n}")));
                        }
                        if p.used == Use::FaceIndices && n < 3.0 {
                            let msg = format!("a face needs at least 3 vertices, got {n}");
                            return Err(err(at, field(e, i, p), msg));
                        }
                        let len = n as u64 * item.size() as u64;
                        if len > r.remaining() {
                            return Err(truncated(r.pos, e, i, p));
                        }
                        if p.used != Use::FaceIndices {
                            r.pos += len as usize;
                            continue;
                        }
                        corners.clear();
                        for _ in 0..n as u64 {
                            let at = r.pos;
                            let x = r.read(item).ok_or_else(|| truncated(at, e, i, p))?;
                            if let Some(msg) = out.bad_index(x) {
                                return Err(err(at, field(e, i, p), msg));
                            }
                            corners.push(x as u32);
                        }
                        out.face(&corners, start as u64);
                    }
                }
            }
            if is_vertex {
                out.vertex(&vertex);
            }
        }
    }
    Ok(())
}

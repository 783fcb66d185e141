//! PLY 1.0 in its three encodings: `ascii`, `binary_little_endian`, `binary_big_endian`.
//!
//! Read: the `vertex` element's `x`, `y`, `z` (and `nx`, `ny`, `nz` when all three are there)
//! and the `face` element's `vertex_indices` (or `vertex_index`) list; every other property and
//! element is skipped. Errors in the header and in ASCII data give the line and column, errors
//! in binary data the byte offset.
//!
//! Nothing is allocated from a count the header declares before the file is known to be long
//! enough to hold that many elements: a header may claim 10^12 vertices.

use std::path::Path;

use header::{Encoding, read_header};
use out::Out;

use super::{Located, MeshData, Normals};
use crate::scene::error::{SceneError, text_error};

pub fn parse(bytes: &[u8], path: &Path) -> Result<MeshData, SceneError> {
    let header = read_header(bytes, path)?;
    let mut out = Out {
        positions: Vec::new(),
        normals: Vec::new(),
        triangles: Vec::new(),
        face_at: Vec::new(),
        vertices: header.vertices,
        has_normals: header.has_normals,
    };
    let located = match header.encoding {
        Encoding::Ascii => {
            ascii::read(bytes, path, &header, &mut out)?;
            Located::Line
        }
        Encoding::Binary { big } => {
            binary::read(bytes, path, &header, big, &mut out)?;
            Located::Byte
        }
    };
    let face = header.elements.iter().find(|e| e.name == "face").expect("read_header checked");
    if out.triangles.is_empty() {
        let message = "the mesh has no faces (its face element is empty)";
        return Err(text_error(path, bytes, face.line, face.at, "face", message));
    }
    // Checked only now, against vertices really read: a header's count alone is checked against
    // the file's length first, so that 10^12 declared vertices are reported as what they are.
    if out.positions.len() > u32::MAX as usize {
        let v = header.elements.iter().find(|e| e.name == "vertex").expect("read_header checked");
        let msg = format!("more than {} vertices, more than a mesh can index", u32::MAX);
        return Err(text_error(path, bytes, v.line, v.at, "vertex", msg));
    }
    let normals = if header.has_normals { Normals::PerVertex(out.normals) } else { Normals::None };
    Ok(MeshData { positions: out.positions, triangles: out.triangles, normals, face_at: out.face_at, located })
}

mod ascii;
mod binary;
mod header;
mod out;

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;

    /// A PLY file: `head` (the lines after `ply` and the format line) and binary `data`.
    fn file(format: &str, head: &str, data: &[u8]) -> Vec<u8> {
        let mut b = format!("ply\nformat {format} 1.0\n{head}end_header\n").into_bytes();
        b.extend_from_slice(data);
        b
    }

    fn ply(bytes: &[u8]) -> Result<MeshData, SceneError> {
        parse(bytes, Path::new("m.ply"))
    }

    #[track_caller]
    fn fails(bytes: &[u8], at: &str, message: &str) -> SceneError {
        let e = ply(bytes).expect_err("parsed");
        let s = e.to_string();
        assert!(s.starts_with(&format!("m.ply{at}: ")), "{s}");
        assert!(s.contains(message), "{s}");
        e
    }

    const XYZ: &str = "property float x\nproperty float y\nproperty float z\n";
    const FACE: &str = "element face 2\nproperty list uchar int vertex_indices\n";

    /// A unit square as two triangles (as a quad in the ascii file), in the three encodings.
    fn square(format: &str) -> Vec<u8> {
        let v = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
        let head = format!("element vertex 4\n{XYZ}{FACE}");
        if format == "ascii" {
            let data = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";
            return file(format, &head, data.as_bytes());
        }
        let big = format == "binary_big_endian";
        let mut data = Vec::new();
        for p in v.iter().flatten() {
            data.extend(if big { p.to_be_bytes() } else { p.to_le_bytes() });
        }
        for f in [[0i32, 1, 2], [0, 2, 3]] {
            data.push(3);
            for i in f {
                data.extend(if big { i.to_be_bytes() } else { i.to_le_bytes() });
            }
        }
        file(format, &head, &data)
    }

    #[test]
    fn the_three_encodings_read_the_same() {
        let a = ply(&square("ascii")).unwrap();
        assert_eq!(a.triangles, [[0, 1, 2], [0, 2, 3]]);
        assert_eq!(a.positions[2], DVec3::new(1.0, 1.0, 0.0));
        assert_eq!(a.face_at, [14, 15], "ascii faces by line");
        for f in ["binary_little_endian", "binary_big_endian"] {
            let b = ply(&square(f)).unwrap();
            assert_eq!((&b.positions, &b.triangles, &b.normals), (&a.positions, &a.triangles, &a.normals), "{f}");
            assert_eq!(b.located, Located::Byte);
        }
        // Negative control: the byte orders are not interchangeable.
        let big = square("binary_big_endian");
        let at = big.windows(3).position(|w| w == b"big").unwrap();
        let swapped = [&big[..at], b"little", &big[at + 3..]].concat();
        assert_ne!(ply(&swapped).ok().map(|m| m.positions), Some(a.positions), "big endian read as little");
    }

    #[test]
    fn other_properties_and_elements_are_skipped() {
        let head = "comment colour, an edge list, a face list of its own\nobj_info x\n\
                    element vertex 3\nproperty uchar red\nproperty double z\nproperty double y\nproperty list uchar float uv\n\
                    property double x\nproperty float nx\nproperty float ny\nproperty float nz\n\
                    element face 1\nproperty list ushort uint vertex_index\nproperty list uchar int other\n\
                    element edge 1\nproperty int a\nproperty int b\n";
        let mut d = Vec::new();
        for (x, y, z) in [(0.0f64, 0.0f64, 1.0f64), (1.0, 0.0, 1.0), (0.0, 1.0, 1.0)] {
            d.push(9);
            d.extend(z.to_le_bytes());
            d.extend(y.to_le_bytes());
            d.extend([2]);
            d.extend([0.5f32.to_le_bytes(), 0.5f32.to_le_bytes()].concat());
            d.extend(x.to_le_bytes());
            d.extend([0.0f32, 0.0, 2.0].iter().flat_map(|n| n.to_le_bytes()));
        }
        d.extend(3u16.to_le_bytes());
        d.extend([0u32, 1, 2].iter().flat_map(|i| i.to_le_bytes()));
        d.extend([1, 7, 0, 0, 0]);
        d.extend([0i32, 1].iter().flat_map(|i| i.to_le_bytes()));
        let m = ply(&file("binary_little_endian", head, &d)).unwrap();
        assert_eq!(m.positions, [DVec3::Z, DVec3::new(1.0, 0.0, 1.0), DVec3::new(0.0, 1.0, 1.0)]);
        assert_eq!(m.triangles, [[0, 1, 2]]);
        assert_eq!(m.normals, Normals::PerVertex(vec![DVec3::new(0.0, 0.0, 2.0); 3]));
    }

    #[test]
    fn header_errors_are_located() {
        fails(b"PLY\n", ":1:1", "not a PLY file");
        fails(b"ply\nformat ascii 1.0\nelement vertex 3\n", ":4:1", "the file ends inside the header");
        fails(&file("binary_middle_endian", "", b""), ":2:8", "unsupported format `binary_middle_endian`");
        fails(b"ply\nformat ascii 1.1\nend_header\n", ":2:14", "unsupported PLY version `1.1`");
        fails(b"ply\nend_header\n", ":2:1", "no `format` line");
        fails(
            &file("ascii", "element vertex 3\nproperty int64 x\n", b""),
            ":4:10",
            "unsupported property type `int64`",
        );
        fails(&file("ascii", "element vertex 3\nproperty list float int x\n", b""), ":4:15", "length type");
        fails(&file("ascii", "property float x\n", b""), ":3:1", "before any `element`");
        fails(&file("ascii", "element vertex many\n", b""), ":3:16", "`many` is not an element count");
        fails(&file("ascii", "elephant\n", b""), ":3:1", "unknown header keyword `elephant`");
        fails(&file("ascii", FACE, b""), ":5:1", "no `vertex` element");
        fails(&file("ascii", &format!("element vertex 3\n{XYZ}"), b""), ":7:1", "no `face` element");
        fails(
            &file("ascii", &format!("element vertex 3\nproperty float x\nproperty float y\n{FACE}"), b""),
            ":3:1",
            "no `z`",
        );
        let nx = format!("element vertex 3\n{XYZ}property float nx\n{FACE}");
        fails(&file("ascii", &nx, b""), ":3:1", "all three of nx, ny, nz");
        let list = format!("element vertex 3\n{XYZ}element face 1\nproperty list uchar float vertex_indices\n");
        fails(&file("ascii", &list, b""), ":7:1", "`vertex_indices` must be a list of integers");
        let scalar = format!("element vertex 3\n{XYZ}element face 1\nproperty int vertex_indices\n");
        fails(&file("ascii", &scalar, b""), ":7:1", "must be a list");
        fails(&file("ascii", &format!("element vertex 3\n{XYZ}element face 1\n"), b""), ":7:1", "no `vertex_indices`");
    }

    #[test]
    fn ascii_data_errors_are_located() {
        let head = format!("element vertex 3\n{XYZ}{FACE}");
        let a = |data: &str| file("ascii", &head, data.as_bytes());
        fails(&a("0 0 0\n1 0 0\n"), ":12:1", "the file ends after 2 of the 3 `vertex` elements");
        fails(&a("0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), ":14:1", "the file ends after 1 of the 2 `face` elements");
        fails(&a("0 0 0\n1 0\n"), ":11:4", "vertex[1].z: too few values");
        fails(&a("0 0 0\n1 0 0 1\n"), ":11:7", "vertex[1]: `1` is one value too many");
        fails(&a("0 0 0\n1 0 0\n0 nan 0\n"), ":12:3", "vertex[2].y: `nan` is not a finite number");
        fails(&a("0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), ":13:7", "face[0].vertex_indices: vertex index 3 is out of range");
        fails(&a("0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"), ":13:5", "vertex index -1 is negative");
        fails(&a("0 0 0\n1 0 0\n0 1 0\n2 0 1\n"), ":13:1", "a face needs at least 3 vertices, got 2");
        fails(&a("0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n"), ":13:5", "`1.5` is not an integer");
        fails(&a("0 0 0\n1 0 0\n0 1 0\n300 0 1 2\n"), ":13:1", "300 does not fit");
        // Blank lines between elements are allowed, and the line numbers count them.
        let m = ply(&a("0 0 0\n\n1 0 0\n0 1 0\n\n3 0 1 2\n3 2 1 0\n")).unwrap();
        assert_eq!(m.face_at, [15, 16]);
    }

    #[test]
    fn binary_data_errors_give_the_byte() {
        let good = square("binary_little_endian");
        let data = good.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        // Ends inside the second face's indices: the error is at the first of them.
        let short = &good[..good.len() - 2];
        let e = fails(short, &format!(": byte {}", good.len() - 12), "face[1].vertex_indices: the file ends inside");
        assert_eq!(e.byte_offset(), Some(good.len() as u64 - 12));
        assert_eq!(e.line_col(), None);
        // The second vertex's y is NaN.
        let mut nan = good.clone();
        nan[data + 16..data + 20].copy_from_slice(&f32::NAN.to_le_bytes());
        fails(&nan, &format!(": byte {}", data + 16), "vertex[1].y: NaN is not a finite number");
        // The first face's third index is 4.
        let mut index = good.clone();
        let face0 = data + 48;
        index[face0 + 9..face0 + 13].copy_from_slice(&4i32.to_le_bytes());
        fails(
            &index,
            &format!(": byte {}", face0 + 9),
            "face[0].vertex_indices: vertex index 4 is out of range: the file has 4",
        );
        index[face0 + 9..face0 + 13].copy_from_slice(&(-2i32).to_le_bytes());
        fails(&index, &format!(": byte {}", face0 + 9), "vertex index -2 is negative");
        let mut two = good.clone();
        two[face0] = 2;
        fails(&two, &format!(": byte {face0}"), "a face needs at least 3 vertices, got 2");
    }

    /// A header that declares more elements than the file could hold is refused by comparing
    /// sizes, before anything is allocated for them.
    #[test]
    fn declared_counts_are_checked_against_the_file_length() {
        let head = format!("element vertex 1000000000000\n{XYZ}{FACE}");
        let b = file("binary_little_endian", &head, &[0; 64]);
        let data = b.len() as u64 - 64;
        fails(
            &b,
            &format!(": byte {data}"),
            "vertex: the header declares 1000000000000 `vertex` elements of at least 12 bytes each (12000000000000 bytes), but only 64 bytes follow",
        );
        let head = format!("element vertex 3\n{XYZ}element face 4000000000\nproperty list uint int vertex_indices\n");
        let b = file("binary_big_endian", &head, &[0; 36]);
        fails(&b, &format!(": byte {}", b.len()), "4000000000 `face` elements of at least 4 bytes each");
        // A list longer than the rest of the file: the error is where its items begin.
        let head = format!("element vertex 3\n{XYZ}element face 1\nproperty list uint int vertex_indices\n");
        let mut b = file("binary_little_endian", &head, &[0; 36]);
        b.extend(u32::MAX.to_le_bytes());
        b.extend([0; 12]);
        fails(&b, &format!(": byte {}", b.len() - 12), "face[0].vertex_indices: the file ends inside");
        // ASCII: the count is met by the end of the file, not by an allocation.
        let b = file("ascii", &format!("element vertex 1000000000000\n{XYZ}{FACE}"), b"0 0 0\n");
        fails(&b, ":11:1", "the file ends after 1 of the 1000000000000 `vertex` elements");
    }

    #[test]
    fn an_empty_face_element_is_an_error() {
        let b = file(
            "ascii",
            &format!("element vertex 1\n{XYZ}element face 0\nproperty list uchar int vertex_indices\n"),
            b"0 0 0\n",
        );
        fails(&b, ":7:1", "face: the mesh has no faces");
    }
}

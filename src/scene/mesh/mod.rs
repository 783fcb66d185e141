//! Triangle meshes read from OBJ and PLY files (`type = "mesh"`): the readers (`obj`, `ply`)
//! turn a file into `MeshData`, which `MeshData::build` places with the object's transform and
//! turns into the scene's triangles, flat or smooth.
//!
//! Both readers are our own rather than `tobj` and `ply-rs`: a scene error must say where in
//! the mesh file the input is wrong (line and column, or byte offset for binary PLY), which
//! neither crate reports, and ply-rs stores every element as a hash map of named properties,
//! which costs seconds on a million faces where the loader has one second.

mod data;
mod obj;
mod ply;

use std::path::Path;

use super::error::SceneError;
pub use data::{Built, Located, MeshData, NO_NORMAL, Normals, area_weighted_normals};

/// The mesh file formats, chosen by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// PLY, ASCII or binary of either byte order.
    Ply,
}

impl Format {
    /// The format `path`'s extension names (case-insensitive), or the message for the error.
    pub fn of(path: &Path) -> Result<Format, String> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("obj") => Ok(Format::Obj),
            Some("ply") => Ok(Format::Ply),
            _ => Err(format!("{}: unknown mesh file type; a mesh file's name ends in .obj or .ply", path.display())),
        }
    }
}

/// Reads the mesh in `bytes`, the content of the file at `path` (used to name it in errors).
pub fn parse(bytes: &[u8], path: &Path, format: Format) -> Result<MeshData, SceneError> {
    match format {
        Format::Obj => obj::parse(bytes, path),
        Format::Ply => ply::parse(bytes, path),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_by_extension() {
        assert_eq!(Format::of(Path::new("a/b.OBJ")), Ok(Format::Obj));
        assert_eq!(Format::of(Path::new("b.Ply")), Ok(Format::Ply));
        let e = Format::of(Path::new("b.stl")).unwrap_err();
        assert!(e.contains("b.stl: unknown mesh file type") && e.contains(".obj or .ply"), "{e}");
        assert!(Format::of(Path::new("ply")).is_err());
    }

    /// Every prefix of valid files, and the files with single bytes changed, read without
    /// panicking: each gives a mesh or an error.
    #[test]
    fn no_prefix_or_corruption_panics() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mesh");
        let mut files = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let Ok(format) = Format::of(&path) else { continue };
            let bytes = std::fs::read(&path).unwrap();
            assert!(parse(&bytes, &path, format).is_ok(), "{}", path.display());
            files += 1;
            for n in 0..bytes.len() {
                let _ = parse(&bytes[..n], &path, format);
                for x in [0u8, 0x7f, 0xff, b'\n', b'-', b'9'] {
                    let mut b = bytes.clone();
                    b[n] = x;
                    let _ = parse(&b, &path, format);
                }
            }
        }
        assert!(files >= 6, "only {files} mesh files in {}", dir.display());
    }
}

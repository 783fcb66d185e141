//! A mesh as a reader gives it (`MeshData`: indexed triangles in the file's coordinates), and
//! `MeshData::build`, which places it with the object's transform and turns it into the scene's
//! triangles, flat or smooth.

use std::path::Path;

use glam::DVec3;

use crate::scene::shapes::{self, Transform};
use crate::scene::types::Triangle;

/// A corner whose file gives no normal (an OBJ `f 1 2//3 4`): smooth shading computes one.
pub const NO_NORMAL: u32 = u32::MAX;

/// The vertex normals a file gives, if any.
#[derive(Clone, Debug, PartialEq)]
pub enum Normals {
    /// None: smooth shading computes them.
    None,
    /// One per position, indexed as the positions are (PLY's `nx`, `ny`, `nz`).
    PerVertex(Vec<DVec3>),
    /// A list of its own, indexed per triangle corner (OBJ's `vn` and `f v//vn`); `NO_NORMAL`
    /// where a corner has none.
    PerCorner {
        /// The `vn` records.
        normals: Vec<DVec3>,
        /// Per triangle, the normal of each corner.
        index: Vec<[u32; 3]>,
    },
}

/// How `MeshData::face_at` reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Located {
    /// Line numbers from 1 (OBJ, ASCII PLY).
    Line,
    /// Byte offsets from 0 (binary PLY).
    Byte,
}

/// A mesh as read: indexed triangles (polygons already fanned), in the file's coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshData {
    /// Vertex positions, every one finite.
    pub positions: Vec<DVec3>,
    /// Per triangle, three indices into `positions`, every one in range.
    pub triangles: Vec<[u32; 3]>,
    /// The file's vertex normals, finite but not necessarily unit (or non-zero).
    pub normals: Normals,
    /// Per triangle, where its face is in the file, for messages about it.
    pub face_at: Vec<u64>,
    /// Whether `face_at` holds lines or byte offsets.
    pub located: Located,
}

/// What `MeshData::build` made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Built {
    /// Triangles the mesh has.
    pub made: usize,
    /// Those dropped for zero area.
    pub dropped: usize,
    /// Where the first dropped one's face is in the file (`MeshData::face_at`).
    pub first_dropped: Option<u64>,
    /// How `first_dropped` reads.
    pub located: Located,
}

impl Built {
    /// Where the first dropped triangle's face is: `mesh.obj:12` or `mesh.ply: byte 345`.
    pub fn first_dropped_in(&self, path: &Path) -> Option<String> {
        let at = self.first_dropped?;
        Some(match self.located {
            Located::Line => format!("{}:{at}", path.display()),
            Located::Byte => format!("{}: byte {at}", path.display()),
        })
    }
}

impl MeshData {
    /// Appends the mesh's triangles, placed by `transform`, to `out`, dropping those of zero
    /// area (`shapes::is_degenerate`, the test every other shape's triangles pass). `smooth`
    /// gives each triangle unit vertex normals: the file's, or for corners without one (or with
    /// a zero one) the area-weighted mean of the face normals around the vertex. A triangle some
    /// corner of which still has no direction is shaded flat.
    pub fn build(
        self,
        transform: &Transform,
        smooth: bool,
        material: u32,
        casts_shadows: bool,
        out: &mut Vec<Triangle>,
    ) -> Built {
        let MeshData { mut positions, triangles, normals, face_at, located } = self;
        // Each shared vertex once, not each corner: a closed mesh has about half as many
        // vertices as triangles, so this is a sixth of the work of transforming corners.
        if *transform != Transform::default() {
            let rot = transform.rotation();
            for p in &mut positions {
                *p = transform.point(&rot, *p);
            }
        }
        let smooth = smooth.then(|| Smooth::new(&positions, &triangles, normals, transform));

        let made = triangles.len();
        let mut dropped = 0;
        let mut first_dropped = None;
        out.reserve(made);
        for (t, tri) in triangles.iter().enumerate() {
            let v = tri.map(|i| positions[i as usize]);
            if shapes::is_degenerate(&v) {
                dropped += 1;
                first_dropped.get_or_insert(face_at[t]);
                continue;
            }
            let normals = smooth.as_ref().map(|s| s.corners(t, tri)).filter(|n| !n.contains(&DVec3::ZERO));
            out.push(Triangle { v, normals, material, casts_shadows });
        }
        Built { made, dropped, first_dropped, located }
    }
}

/// What smooth shading needs: the file's normals rotated with the mesh and made unit (zero
/// where the file's has no direction), and the computed ones where some corner needs them.
struct Smooth {
    file: Vec<DVec3>,
    /// Per triangle, the corners' indices into `file`; `None` when `file` is per vertex (or
    /// empty).
    index: Option<Vec<[u32; 3]>>,
    /// Area-weighted vertex normals; empty when every corner has a file normal.
    computed: Vec<DVec3>,
}

impl Smooth {
    fn new(positions: &[DVec3], triangles: &[[u32; 3]], normals: Normals, transform: &Transform) -> Smooth {
        let (mut file, index) = match normals {
            Normals::None => (Vec::new(), None),
            Normals::PerVertex(n) => (n, None),
            Normals::PerCorner { normals, index } => (normals, Some(index)),
        };
        // A uniform scale leaves directions alone; only the rotation turns normals.
        let rot = transform.rotation();
        for n in &mut file {
            *n = (rot * *n).normalize_or_zero();
        }
        let needs_computed = file.is_empty()
            || file.contains(&DVec3::ZERO)
            || index.as_ref().is_some_and(|ix| ix.iter().any(|c| c.contains(&NO_NORMAL)));
        // The computed normals come from the placed positions, so they are already rotated.
        let computed = if needs_computed { area_weighted_normals(positions, triangles) } else { Vec::new() };
        Smooth { file, index, computed }
    }

    /// Triangle `t`'s corner normals (`tri` its vertices), unit or zero.
    fn corners(&self, t: usize, tri: &[u32; 3]) -> [DVec3; 3] {
        [0, 1, 2].map(|k| {
            let i = match &self.index {
                Some(index) => index[t][k],
                None if self.file.is_empty() => NO_NORMAL,
                None => tri[k],
            };
            match i {
                NO_NORMAL => self.computed[tri[k] as usize],
                i if self.file[i as usize] == DVec3::ZERO => self.computed[tri[k] as usize],
                i => self.file[i as usize],
            }
        })
    }
}

/// Area-weighted vertex normals: the sum of the (unnormalised) cross products of the faces
/// around each vertex, whose length is twice the face's area, normalised; zero where the faces
/// around a vertex cancel or have no area.
pub fn area_weighted_normals(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; positions.len()];
    for tri in triangles {
        let [a, b, c] = tri.map(|i| positions[i as usize]);
        let face = (b - a).cross(c - a);
        for &i in tri {
            n[i as usize] += face;
        }
    }
    for x in &mut n {
        *x = x.normalize_or_zero();
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two unit right triangles folded 90 degrees along the z axis: one in the xz plane (area
    /// 1/2), one in the yz plane twice as large (area 1).
    fn fold() -> MeshData {
        let positions = vec![DVec3::ZERO, DVec3::Z, DVec3::X, DVec3::new(0.0, 2.0, 0.0)];
        MeshData {
            positions,
            triangles: vec![[0, 1, 2], [0, 3, 1]],
            normals: Normals::None,
            face_at: vec![3, 4],
            located: Located::Line,
        }
    }

    fn build(m: MeshData, transform: Transform, smooth: bool) -> (Vec<Triangle>, Built) {
        let mut out = Vec::new();
        let built = m.build(&transform, smooth, 7, false, &mut out);
        (out, built)
    }

    #[test]
    fn flat_shading_has_no_vertex_normals() {
        let (t, built) = build(fold(), Transform::default(), false);
        assert_eq!(built, Built { made: 2, dropped: 0, first_dropped: None, located: Located::Line });
        assert_eq!(t[0].v, [DVec3::ZERO, DVec3::Z, DVec3::X]);
        assert!(t.iter().all(|t| t.normals.is_none() && t.material == 7 && !t.casts_shadows));
    }

    /// The shared edge's vertices get the face normals weighted by area, 1 : 2; the others
    /// their own face's normal.
    #[test]
    fn computed_normals_are_area_weighted() {
        let (t, _) = build(fold(), Transform::default(), true);
        // Face 0's normal is (z x x) = +y, face 1's (2y x z) = +x with twice the weight.
        let shared = DVec3::new(2.0, 1.0, 0.0).normalize();
        assert_eq!(t[0].normals, Some([shared, shared, DVec3::Y]));
        assert_eq!(t[1].normals, Some([shared, DVec3::X, shared]));
        // Negative control: unweighted, the shared normal would be the diagonal.
        assert_ne!(shared, DVec3::new(1.0, 1.0, 0.0).normalize());
    }

    #[test]
    fn file_normals_are_used_and_missing_or_zero_ones_computed() {
        let mut m = fold();
        m.normals = Normals::PerCorner {
            normals: vec![DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO],
            index: vec![[0, 0, 0], [NO_NORMAL, 1, 0]],
        };
        let (t, _) = build(m, Transform::default(), true);
        let shared = DVec3::new(2.0, 1.0, 0.0).normalize();
        assert_eq!(t[0].normals, Some([DVec3::Z; 3]), "the file's, made unit");
        assert_eq!(t[1].normals, Some([shared, DVec3::X, DVec3::Z]), "computed where none or zero");
        let mut m = fold();
        m.normals = Normals::PerVertex(vec![DVec3::X, DVec3::Y, DVec3::Z, DVec3::new(0.0, 0.0, -1.0)]);
        let (t, _) = build(m, Transform::default(), true);
        assert_eq!(t[1].normals, Some([DVec3::X, DVec3::new(0.0, 0.0, -1.0), DVec3::Y]));
    }

    /// A vertex whose faces cancel has no normal: its triangles are shaded flat.
    #[test]
    fn a_corner_without_any_direction_shades_flat() {
        let m = MeshData {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
            triangles: vec![[0, 1, 2], [0, 2, 1]],
            normals: Normals::None,
            face_at: vec![1, 2],
            located: Located::Line,
        };
        let (t, _) = build(m, Transform::default(), true);
        assert_eq!((t.len(), t[0].normals, t[1].normals), (2, None, None));
    }

    /// Positions and normals move with the transform exactly as a tessellated shape's do.
    #[test]
    fn the_transform_places_vertices_and_turns_normals() {
        let tr = Transform { scale: 2.0, rotate_deg: DVec3::new(0.0, 90.0, 0.0), translate: DVec3::new(1.0, 2.0, 3.0) };
        let mut m = fold();
        m.normals = Normals::PerVertex(vec![DVec3::X; 4]);
        let (t, _) = build(m, tr, true);
        let (v, n) = tr.apply([DVec3::ZERO, DVec3::Z, DVec3::X], Some([DVec3::X; 3]));
        assert_eq!((t[0].v, t[0].normals), (v, n));
        // By hand: rotating +90 about y takes x to -z and z to x.
        assert!((t[0].v[1] - DVec3::new(3.0, 2.0, 3.0)).length() < 1e-12, "{:?}", t[0].v[1]);
        assert!((t[0].normals.unwrap()[0] - DVec3::new(0.0, 0.0, -1.0)).length() < 1e-12);
    }

    #[test]
    fn zero_area_triangles_are_dropped_and_the_first_located() {
        let mut m = fold();
        m.positions.push(DVec3::new(0.0, 0.0, 2.0));
        m.triangles.extend([[0, 1, 4], [2, 2, 3]]);
        m.face_at.extend([9, 10]);
        let (t, built) = build(m, Transform::default(), true);
        assert_eq!((t.len(), built.made, built.dropped, built.first_dropped), (2, 4, 2, Some(9)));
        assert_eq!(built.first_dropped_in(Path::new("m.obj")).as_deref(), Some("m.obj:9"));
        let b = Built { located: Located::Byte, ..built };
        assert_eq!(b.first_dropped_in(Path::new("m.ply")).as_deref(), Some("m.ply: byte 9"));
    }
}

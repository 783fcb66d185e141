//! What the data readers (`ascii`, `binary`) fill in from the header's elements.

use glam::DVec3;

/// What the data readers fill in.
pub(super) struct Out {
    pub(super) positions: Vec<DVec3>,
    pub(super) normals: Vec<DVec3>,
    pub(super) triangles: Vec<[u32; 3]>,
    pub(super) face_at: Vec<u64>,
    pub(super) vertices: u64,
    pub(super) has_normals: bool,
}

impl Out {
    pub(super) fn vertex(&mut self, v: &[f64; 6]) {
        self.positions.push(DVec3::new(v[0], v[1], v[2]));
        if self.has_normals {
            self.normals.push(DVec3::new(v[3], v[4], v[5]));
        }
    }

    /// Fans the polygon `corners` (at least 3, each checked) from its first corner.
    pub(super) fn face(&mut self, corners: &[u32], at: u64) {
        for k in 1..corners.len() - 1 {
            self.triangles.push([corners[0], corners[k], corners[k + 1]]);
            self.face_at.push(at);
        }
    }

    /// The message for index `i` of a face, if it is not a vertex.
    pub(super) fn bad_index(&self, i: f64) -> Option<String> {
        if i < 0.0 {
            Some(format!("vertex index {i} is negative"))
        } else if i >= self.vertices as f64 {
            Some(format!("vertex index {i} is out of range: the file has {} vertices", self.vertices))
        } else {
            None
        }
    }
}

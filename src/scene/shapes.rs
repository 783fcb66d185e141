//! Host-side tessellation: the GPU sees only spheres, planes and triangles, so rectangles, disks,
//! boxes, cylinders, Sierpinski gaskets and NFF polygons and cones become triangles here, once,
//! for both back ends.

use std::collections::HashMap;
use std::f64::consts::TAU;

use glam::{DMat3, DVec2, DVec3};

use super::types::Scene;

/// Vertices, and per-vertex normals for smooth shading.
pub type TriangleData = ([DVec3; 3], Option<[DVec3; 3]>);

/// Uniform scale, then rotation about x, y, z (degrees), then translation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Uniform scale, > 0.
    pub scale: f64,
    /// Rotations about x, y and z, in degrees.
    pub rotate_deg: DVec3,
    /// Translation.
    pub translate: DVec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform { scale: 1.0, rotate_deg: DVec3::ZERO, translate: DVec3::ZERO }
    }
}

impl Transform {
    /// The rotation part, for callers that transform many points with one transform (meshes
    /// transform each shared vertex once rather than each triangle's corners).
    pub fn rotation(&self) -> DMat3 {
        let r = self.rotate_deg * (std::f64::consts::PI / 180.0);
        DMat3::from_rotation_z(r.z) * DMat3::from_rotation_y(r.y) * DMat3::from_rotation_x(r.x)
    }

    /// `p` transformed, with `rot` = `self.rotation()`; the same arithmetic as `apply`, so a mesh
    /// and a tessellated shape with the same transform land on the same coordinates.
    pub fn point(&self, rot: &DMat3, p: DVec3) -> DVec3 {
        *rot * (p * self.scale) + self.translate
    }

    /// A triangle's vertices and normals transformed.
    pub fn apply(&self, v: [DVec3; 3], n: Option<[DVec3; 3]>) -> TriangleData {
        if *self == Transform::default() {
            return (v, n);
        }
        let rot = self.rotation();
        let p = v.map(|p| self.point(&rot, p));
        // A uniform scale leaves normals' directions alone; rotation turns them.
        (p, n.map(|n| n.map(|n| (rot * n).normalize())))
    }
}

/// The book's Rectangle: corner `p0` and edge vectors `a`, `b`.
pub fn rectangle(p0: DVec3, a: DVec3, b: DVec3, out: &mut Vec<TriangleData>) {
    out.push(([p0, p0 + a, p0 + a + b], None));
    out.push(([p0, p0 + a + b, p0 + b], None));
}

/// Two unit vectors perpendicular to `n` and to each other (Frisvad / Duff et al. 2017).
fn basis(n: DVec3) -> (DVec3, DVec3) {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), DVec3::new(b, sign + n.y * n.y * a, -n.y))
}

/// A disk as a fan of `segments` triangles inscribed in the circle.
pub fn disk(center: DVec3, normal: DVec3, radius: f64, segments: u32, out: &mut Vec<TriangleData>) {
    let (t, b) = basis(normal);
    let rim = |i: u32| {
        let phi = TAU * i as f64 / segments as f64;
        center + radius * (phi.cos() * t + phi.sin() * b)
    };
    for i in 0..segments {
        out.push(([center, rim(i), rim(i + 1)], None));
    }
}

/// An axis-aligned box as 12 triangles, each face wound so that its normal (`a x b`) points
/// out of the box: a transparent box needs inside and outside (`MaterialKind::Transparent`).
pub fn aabox(lo: DVec3, hi: DVec3, out: &mut Vec<TriangleData>) {
    let d = hi - lo;
    let (x, y, z) = (DVec3::X * d.x, DVec3::Y * d.y, DVec3::Z * d.z);
    for (p0, a, b) in [(lo, z, y), (lo + x, y, z), (lo, x, z), (lo + y, z, x), (lo, y, x), (lo + z, x, y)] {
        rectangle(p0, a, b, out);
    }
}

/// The book's OpenCylinder about the y axis from `y0` to `y1`, as `segments` quads with smooth
/// (analytic) vertex normals; `solid` adds flat end caps (the book's SolidCylinder).
pub fn cylinder(y0: f64, y1: f64, radius: f64, solid: bool, segments: u32, out: &mut Vec<TriangleData>) {
    let dir = |i: u32| {
        let phi = TAU * i as f64 / segments as f64;
        DVec3::new(phi.cos(), 0.0, phi.sin())
    };
    for i in 0..segments {
        let (n0, n1) = (dir(i), dir(i + 1));
        let (a, b) = (n0 * radius, n1 * radius);
        let (lo, hi) = (DVec3::Y * y0, DVec3::Y * y1);
        out.push(([a + lo, b + lo, b + hi], Some([n0, n1, n1])));
        out.push(([a + lo, b + hi, a + hi], Some([n0, n1, n0])));
    }
    if solid {
        disk(DVec3::Y * y0, DVec3::NEG_Y, radius, segments, out);
        disk(DVec3::Y * y1, DVec3::Y, radius, segments, out);
    }
}

/// The longest a stack of `cone` may be along its axis, in radii of its wider end.
pub const CONE_STACK_RADII: f64 = 4.0;
/// At most this many stacks along a cone's axis, however thin it is.
pub const MAX_CONE_STACKS: u32 = 64;

/// How many stacks `cone` cuts a cone of this axis length and wider radius into: enough that
/// none is longer than `CONE_STACK_RADII` radii. Independent of the segment count, so a finer
/// tessellation around (`--segments`) does not also multiply the stacks.
pub fn cone_stacks(length: f64, radius: f64) -> u32 {
    ((length / (CONE_STACK_RADII * radius)).ceil() as u32).clamp(1, MAX_CONE_STACKS)
}

/// An open cone or cylinder (no end caps) about the axis from `base` to `apex`, with radius
/// `base_radius` at the base and `apex_radius` at the apex (NFF's `c`), as `segments` quads
/// around and `cone_stacks` along the axis, with smooth (analytic) vertex normals. The rims are
/// inscribed in the true circles, as `cylinder`'s are. Where a radius is zero its end is a point,
/// and each quad there is the one triangle that has area. `base` and `apex` must differ and the radii must not be negative.
pub fn cone(base: DVec3, base_radius: f64, apex: DVec3, apex_radius: f64, segments: u32, out: &mut Vec<TriangleData>) {
    let axis = apex - base;
    let height = axis.length();
    let e = axis / height;
    let (t, b) = basis(e);
    let radial = |i: u32| {
        let phi = TAU * i as f64 / segments as f64;
        phi.cos() * t + phi.sin() * b
    };
    // The surface b + s axis + (r0 + s (r1 - r0)) radial has tangents d/dphi (along the rim) and
    // axis + (r1 - r0) radial (along the slant); height radial + (r0 - r1) e is perpendicular to
    // both, and is the radial direction itself for a cylinder.
    let normal = |d: DVec3| (height * d + (base_radius - apex_radius) * e).normalize();
    // A long, thin cone's facets are slivers whose bounding boxes each hold most of the cone's
    // box, so the BVH cannot tell them apart and a ray tests them all. Cut along the axis into
    // stacks of at most `CONE_STACK_RADII` radii: each facet is planar (a cone's facet between
    // two generators is), and the normals are constant along a generator, so the surface and
    // its shading stay as they were. SPD's rings (4200 cylinders 15 radii long) at 512x512 on
    // lavapipe: about 2.5 s in one stack, 1.3 s in stacks of 4 radii (`benches/spd.py`, whose
    // run is docs/spd.md); much shorter stacks grow the tree more than they save.
    let stacks = cone_stacks(height, base_radius.max(apex_radius));
    for j in 0..stacks {
        let (s0, s1) = (j as f64 / stacks as f64, (j + 1) as f64 / stacks as f64);
        let (c0, c1) = (base + s0 * axis, base + s1 * axis);
        let (r0, r1) = (base_radius + s0 * (apex_radius - base_radius), base_radius + s1 * (apex_radius - base_radius));
        for i in 0..segments {
            let (d0, d1) = (radial(i), radial(i + 1));
            let (n0, n1) = (normal(d0), normal(d1));
            let (b0, b1) = (c0 + r0 * d0, c0 + r0 * d1);
            let (a0, a1) = (c1 + r1 * d0, c1 + r1 * d1);
            if r0 > 0.0 {
                out.push(([b0, b1, a1], Some([n0, n1, n1])));
            }
            if r1 > 0.0 {
                out.push(([b0, a1, a0], Some([n0, n1, n0])));
            }
        }
    }
}

/// Triangulates the planar polygon whose vertices are `p`, in order (either winding), into
/// triangles of indices into `p`, appended to `out` in the polygon's own winding. Returns
/// whether the outline is simple (no two of its edges cross).
///
/// A convex polygon (every turn the same way, going round once, as every SPD polygon is)
/// becomes the fan from its first vertex: `[0, 1, 2], [0, 2, 3], ...`. Any other is ear-clipped
/// in its plane (projected along the largest axis of Newell's normal): a vertex is cut off where
/// it turns the polygon's way and no other vertex lies inside or on the triangle it makes with
/// its neighbours, and a vertex where the outline runs straight on (or doubles back along
/// itself) is dropped, as it encloses no area. That triangulates every simple polygon, concave
/// ones included (SPD's gears have 144-vertex concave outlines), into n - 2 triangles or fewer.
/// An outline that crosses itself has no right triangulation: it is ear-clipped as far as that
/// goes and the rest fanned from its first remaining vertex, and the result is false. A polygon
/// of zero area (every vertex on one line) is fanned as given; its triangles all have zero area,
/// for the caller to drop. Ear clipping tests each candidate against every remaining vertex,
/// and the crossing test every pair of edges: quadratic or worse in the vertex count, which the
/// NFF reader caps (`nff::MAX_POLYGON_VERTICES`).
pub fn triangulate_polygon(p: &[DVec3], out: &mut Vec<[usize; 3]>) -> bool {
    let n = p.len();
    let fan = |ring: &[usize], out: &mut Vec<[usize; 3]>| {
        for k in 1..ring.len().saturating_sub(1) {
            out.push([ring[0], ring[k], ring[k + 1]]);
        }
    };
    let all: Vec<usize> = (0..n).collect();
    if n <= 3 {
        fan(&all, out);
        return true;
    }
    let mut normal = DVec3::ZERO;
    for i in 0..n {
        let (a, b) = (p[i], p[(i + 1) % n]);
        normal += DVec3::new((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    if !(normal.length() > 0.0 && normal.is_finite()) {
        fan(&all, out);
        return true;
    }
    // Newell's component along axis k is twice the signed area of the polygon projected onto the
    // other two axes taken in cyclic order, so flipping the second by its sign winds the
    // projection counter-clockwise: convex vertices turn left.
    let k = normal.abs().max_position();
    let (ax, ay) = [(1, 2), (2, 0), (0, 1)][k];
    let sign = normal[k].signum();
    let q: Vec<DVec2> = p.iter().map(|v| DVec2::new(v[ax], sign * v[ay])).collect();
    // Positive: a left turn at b; relative to the edges' lengths, so straight runs read as 0.
    let turn = |a: usize, b: usize, c: usize| {
        let (e0, e1) = (q[b] - q[a], q[c] - q[b]);
        let t = e0.perp_dot(e1);
        if t.abs() <= 1e-12 * e0.length() * e1.length() { 0.0 } else { t }
    };
    // Every turn to the left and the turns summing to one full turn: convex. All to the left
    // and more than one full turn is a star polygon, which crosses itself.
    let convex = (0..n).all(|i| turn((i + n - 1) % n, i, (i + 1) % n) >= 0.0) && {
        let turning: f64 = (0..n)
            .map(|i| {
                let (e0, e1) = (q[i] - q[(i + n - 1) % n], q[(i + 1) % n] - q[i]);
                e0.perp_dot(e1).atan2(e0.dot(e1))
            })
            .sum();
        (turning - TAU).abs() < 1e-6
    };
    if convex {
        fan(&all, out);
        return true;
    }
    let simple = !crosses_itself(&q);
    let inside = |a: usize, b: usize, c: usize, v: usize| {
        let side = |s: usize, e: usize| (q[e] - q[s]).perp_dot(q[v] - q[s]) >= 0.0;
        side(a, b) && side(b, c) && side(c, a)
    };
    let mut ring = all;
    let (mut i, mut misses) = (0, 0);
    while ring.len() > 3 {
        let m = ring.len();
        i %= m;
        let (a, b, c) = (ring[(i + m - 1) % m], ring[i], ring[(i + 1) % m]);
        let t = turn(a, b, c);
        let ear = t > 0.0
            && ring.iter().all(|&v| {
                v == a || v == b || v == c || q[v] == q[a] || q[v] == q[b] || q[v] == q[c] || !inside(a, b, c, v)
            });
        if t == 0.0 || ear {
            if ear {
                out.push([a, b, c]);
            }
            ring.remove(i);
            misses = 0;
        } else {
            i += 1;
            misses += 1;
            if misses >= m {
                fan(&ring, out);
                return false;
            }
        }
    }
    out.push([ring[0], ring[1], ring[2]]);
    simple
}

/// Whether two edges of the closed outline `q` cross at a point inside both (touching at a
/// vertex, or running along each other, as the two sides of a cut into a hole do, is not
/// crossing).
fn crosses_itself(q: &[DVec2]) -> bool {
    let n = q.len();
    let side = |a: DVec2, b: DVec2, c: DVec2| (b - a).perp_dot(c - a);
    let cross = |p: DVec2, r: DVec2, s: DVec2, t: DVec2| {
        side(s, t, p) * side(s, t, r) < 0.0 && side(p, r, s) * side(p, r, t) < 0.0
    };
    (0..n).any(|i| (i + 2..n).any(|j| !(i == 0 && j == n - 1) && cross(q[i], q[(i + 1) % n], q[j], q[(j + 1) % n])))
}

/// A Sierpinski tetrahedron: a regular tetrahedron of edge `size`, base centroid at `center`,
/// apex toward +y, subdivided `level` times into 4^level tetrahedra (4 faces each).
pub fn sierpinski(center: DVec3, size: f64, level: u32, out: &mut Vec<TriangleData>) {
    let r = size / 3f64.sqrt(); // circumradius of the base triangle
    let h = size * (2.0f64 / 3.0).sqrt();
    let base = |k: f64| {
        let phi = TAU * k / 3.0 + TAU / 4.0;
        center + DVec3::new(r * phi.cos(), 0.0, r * phi.sin())
    };
    let tet = [base(0.0), base(1.0), base(2.0), center + DVec3::Y * h];
    subdivide(tet, level, out);
}

fn subdivide(t: [DVec3; 4], level: u32, out: &mut Vec<TriangleData>) {
    if level == 0 {
        for (a, b, c) in [(0, 1, 2), (0, 1, 3), (1, 2, 3), (2, 0, 3)] {
            out.push(([t[a], t[b], t[c]], None));
        }
        return;
    }
    let mid = |a: usize, b: usize| 0.5 * (t[a] + t[b]);
    for (corner, &apex) in t.iter().enumerate() {
        let mut s = [DVec3::ZERO; 4];
        for (other, slot) in s.iter_mut().enumerate() {
            *slot = if other == corner { apex } else { mid(corner, other) };
        }
        subdivide(s, level - 1, out);
    }
}

/// A closed icosphere: the icosahedron subdivided `level` times, midpoints pushed onto the unit
/// sphere and shared between neighbours (one vertex record per position), so every edge is
/// shared by exactly two triangles with bit-identical endpoints.
pub fn icosphere(level: u32) -> (Vec<DVec3>, Vec<[usize; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut verts: Vec<DVec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
    .collect();
    let mut faces = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut cache: HashMap<(usize, usize), usize> = HashMap::new();
        let mut mid = |a: usize, b: usize, verts: &mut Vec<DVec3>| {
            *cache.entry((a.min(b), a.max(b))).or_insert_with(|| {
                verts.push((0.5 * (verts[a] + verts[b])).normalize());
                verts.len() - 1
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            let (ab, bc, ca) = (mid(a, b, &mut verts), mid(b, c, &mut verts), mid(c, a, &mut verts));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    (verts, faces)
}

/// Each undirected edge of `faces` once, as (smaller, larger) vertex index, sorted.
pub fn edges(faces: &[[usize; 3]]) -> Vec<(usize, usize)> {
    let mut e: Vec<_> =
        faces.iter().flat_map(|f| (0..3).map(|i| (f[i].min(f[(i + 1) % 3]), f[i].max(f[(i + 1) % 3])))).collect();
    e.sort_unstable();
    e.dedup();
    e
}

/// Whether a triangle has zero area to f64 precision (collinear or repeated vertices) or a
/// non-finite vertex. Twice the area over the longest edge squared is ~ the sine of the smallest
/// angle; below 1e-14 the triangle is collinear within the rounding of its vertices.
pub fn is_degenerate(v: &[DVec3; 3]) -> bool {
    let longest = (0..3).map(|i| (v[(i + 1) % 3] - v[i]).length_squared()).fold(0.0, f64::max);
    let double_area = (v[1] - v[0]).cross(v[2] - v[0]).length();
    !(v.iter().all(|p| p.is_finite()) && double_area > 1e-14 * longest)
}

/// Drops primitives that no ray can hit meaningfully: zero-radius spheres and triangles whose
/// area is zero to f64 precision (collinear or repeated vertices). A warning says how many and
/// which. Such input comes from importers and generators; written TOML values are validated
/// before this and rejected with a line number instead.
pub fn drop_degenerate(scene: &mut Scene) {
    let before = scene.triangles.len();
    let mut first = None;
    let mut index = 0usize;
    scene.triangles.retain(|t| {
        let ok = !is_degenerate(&t.v);
        if !ok && first.is_none() {
            first = Some(index);
        }
        index += 1;
        ok
    });
    let dropped = before - scene.triangles.len();
    if dropped > 0 {
        scene.warnings.push(format!(
            "dropped {dropped} degenerate (zero-area) triangle(s) of {before}; the first was triangle {}",
            first.unwrap()
        ));
    }
    let before = scene.spheres.len();
    scene.spheres.retain(|s| s.radius > 0.0 && s.center.is_finite() && s.radius.is_finite());
    let dropped = before - scene.spheres.len();
    if dropped > 0 {
        scene.warnings.push(format!("dropped {dropped} zero-radius sphere(s) of {before}"));
    }
}

/// How many edges of `tris` belong to only one of them: 0 for a closed surface, which a ray that
/// enters must leave again (what a transparent object needs). Vertices are matched after
/// rounding to 2^-30 of the triangles' extent, so that a shape whose pieces were computed apart
/// (a cylinder's side and its caps: the same rim points, a few ulps apart) still closes.
pub fn open_edges(tris: &[[DVec3; 3]]) -> usize {
    let extent = tris.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs().max_element())).max(f64::MIN_POSITIVE);
    let step = extent * 2f64.powi(-30);
    let key = |v: DVec3| (v / step).round().as_i64vec3().to_array();
    let mut edges: std::collections::HashMap<([i64; 3], [i64; 3]), u32> = std::collections::HashMap::new();
    for t in tris {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let (a, b) = (key(a), key(b));
            *edges.entry(if a < b { (a, b) } else { (b, a) }).or_default() += 1;
        }
    }
    edges.values().filter(|&&n| n == 1).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box, a solid cylinder and a Sierpinski gasket (tetrahedra) are closed; a rectangle, a
    /// disk and an open cylinder are not, and say how many edges are open.
    #[test]
    fn closed_shapes_have_no_open_edges() {
        let v = |build: &dyn Fn(&mut Vec<TriangleData>)| {
            let mut out = Vec::new();
            build(&mut out);
            open_edges(&out.iter().map(|t| t.0).collect::<Vec<_>>())
        };
        assert_eq!(v(&|o| aabox(DVec3::ZERO, DVec3::new(1.0, 2.0, 3.0), o)), 0);
        assert_eq!(v(&|o| cylinder(-1.0, 1.0, 0.5, true, 24, o)), 0);
        assert_eq!(v(&|o| sierpinski(DVec3::ZERO, 1.0, 2, o)), 0);
        assert_eq!(v(&|o| rectangle(DVec3::ZERO, DVec3::X, DVec3::Y, o)), 4);
        assert_eq!(v(&|o| disk(DVec3::ZERO, DVec3::Y, 1.0, 12, o)), 12);
        assert_eq!(v(&|o| cylinder(-1.0, 1.0, 0.5, false, 24, o)), 48);
    }

    /// Each triangle's normal by its winding, `(v1 - v0) x (v2 - v0)`, unit.
    fn winding_normal(t: &TriangleData) -> DVec3 {
        (t.0[1] - t.0[0]).cross(t.0[2] - t.0[0]).normalize()
    }

    /// Whether every triangle's winding normal points away from `inside`, a point inside the
    /// closed shape they make.
    fn wound_outward(tris: &[TriangleData], inside: DVec3) -> bool {
        tris.iter().all(|t| winding_normal(t).dot((t.0[0] + t.0[1] + t.0[2]) / 3.0 - inside) > 0.0)
    }

    /// A box's twelve triangles all wind outward, so a transparent box has an inside and an
    /// outside. Control: one face turned over (its two edges swapped) is found.
    #[test]
    fn a_box_winds_every_face_outward() {
        let (lo, hi) = (DVec3::new(-1.0, 0.0, 2.0), DVec3::new(3.0, 1.0, 4.0));
        let mut tris = Vec::new();
        aabox(lo, hi, &mut tris);
        assert_eq!(tris.len(), 12);
        assert!(wound_outward(&tris, (lo + hi) / 2.0));
        for i in 0..12 {
            let mut flipped = tris.clone();
            flipped[i].0.swap(1, 2);
            assert!(!wound_outward(&flipped, (lo + hi) / 2.0), "control: triangle {i} turned over passes");
        }
    }

    /// A solid cylinder's caps wind outward, and its sides' vertex normals, which the shading
    /// (and so refraction's inside and outside) uses, point outward too, although the side
    /// quads wind inward: `hit.ns` is what transparency reads.
    #[test]
    fn a_solid_cylinder_faces_outward_where_its_shading_looks() {
        let mut tris = Vec::new();
        cylinder(0.0, 2.0, 1.0, true, 12, &mut tris);
        let (sides, caps) = tris.split_at(24);
        assert!(wound_outward(caps, DVec3::Y));
        for t in sides {
            let n = t.1.expect("the sides carry vertex normals");
            for (v, n) in t.0.iter().zip(n) {
                assert!(n.dot(DVec3::new(v.x, 0.0, v.z)) > 0.0, "a side normal points in at {v}");
            }
        }
        assert!(
            !wound_outward(sides, DVec3::Y),
            "the sides' winding is inward (so the shading normal must come from the vertex normals)"
        );
    }
}

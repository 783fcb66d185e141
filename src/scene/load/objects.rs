//! The TOML loader's `[[objects]]`: each object's keys checked against its type, then the shape
//! built (tessellated where it is not a sphere or plane), placed by its transform, and added.

use std::collections::HashMap;
use std::ops::Range;
use std::path::Path;

use glam::DVec3;
use toml::Spanned;

use super::validator::{R, Validator, field_span};
use crate::scene::keys::{OBJECT_KEYS, ObjectKind};
use crate::scene::mesh;
use crate::scene::raw::*;
use crate::scene::shapes::{self, Transform};
use crate::scene::types::*;

pub const MAX_SIERPINSKI_LEVEL: i64 = 7;

/// Why an exact disk or open cylinder is not closed (`warn_if_open`).
const OPEN_RIM: &str = "a disk or an open cylinder has an open rim";

impl Validator<'_> {
    /// `objects[index]`.
    pub(super) fn object(
        &self,
        raw: &Spanned<RawObject>,
        index: usize,
        materials: &HashMap<String, u32>,
        scene: &mut Scene,
    ) -> R<()> {
        let field = &format!("objects[{index}]");
        let o = raw.get_ref();
        let span = raw.span();
        let f = |k: &str| format!("{field}.{k}");
        let kind = self.table_type(&OBJECT_KEYS, &o.kind, span.clone(), field)?;
        self.check_keys(&OBJECT_KEYS, kind, self.written.objects.get(index), field)?;
        let Some(mat_s) = &o.material else {
            return Err(self.err(span, &f("material"), "missing `material`"));
        };
        let Some(&material) = materials.get(mat_s.get_ref()) else {
            let mut known: Vec<_> = materials.keys().map(String::as_str).collect();
            known.sort();
            return Err(self.err(
                mat_s.span(),
                &f("material"),
                format!(
                    "unknown material \"{}\" (defined: {})",
                    mat_s.get_ref(),
                    if known.is_empty() { "none".to_string() } else { known.join(", ") }
                ),
            ));
        };
        let casts_shadows = o.shadows.as_ref().is_none_or(|s| *s.get_ref());
        let transform = self.transform(&o.transform, &f("transform"))?;
        let given = self.int(&o.segments, &f("segments"), 3, 4096)?.map(|n| n as u32);
        // A disk or cylinder is traced exactly unless it (or the load, `LoadOptions::segments`)
        // asks for a tessellation; `segments` without one is the old default, for boxes of
        // triangles that stand in for curves elsewhere.
        let tessellate = self.options.segments.or(given);
        let segments = tessellate.unwrap_or(96);
        if matches!(kind, ObjectKind::Disk | ObjectKind::Cylinder) {
            scene.curved_shapes += 1;
        }
        let quadric =
            |kind, base, axis, height, radius| Quadric { kind, base, axis, height, radius, material, casts_shadows };
        let tri = |v: [DVec3; 3], normals| Triangle { v, normals, material, casts_shadows };
        let mut tris = Vec::new();
        match kind {
            ObjectKind::Sphere => {
                let center = self.req_vec3(&o.center, &f("center"), span.clone())?;
                let radius = self.req_positive(&o.radius, &f("radius"), span)?;
                scene.spheres.push(Sphere { center, radius, material, casts_shadows });
            }
            ObjectKind::Plane => {
                let point = self.req_vec3(&o.point, &f("point"), span.clone())?;
                let normal = self.req_unit(&o.normal, &f("normal"), span)?;
                scene.planes.push(Plane { point, normal, material, casts_shadows });
            }
            ObjectKind::Triangle => {
                let v = [
                    self.req_vec3(&o.v0, &f("v0"), span.clone())?,
                    self.req_vec3(&o.v1, &f("v1"), span.clone())?,
                    self.req_vec3(&o.v2, &f("v2"), span.clone())?,
                ];
                let normals = match (&o.n0, &o.n1, &o.n2) {
                    (None, None, None) => None,
                    (Some(_), Some(_), Some(_)) => Some([
                        self.req_unit(&o.n0, &f("n0"), span.clone())?,
                        self.req_unit(&o.n1, &f("n1"), span.clone())?,
                        self.req_unit(&o.n2, &f("n2"), span.clone())?,
                    ]),
                    _ => return Err(self.err(span, &f("n0"), "give all three vertex normals n0, n1, n2 or none")),
                };
                tris.push((v, normals));
            }
            ObjectKind::Rectangle => {
                let p0 = self.req_vec3(&o.p0, &f("p0"), span.clone())?;
                let a = self.req_vec3(&o.a, &f("a"), span.clone())?;
                let b = self.req_vec3(&o.b, &f("b"), span.clone())?;
                if a.cross(b).length() == 0.0 {
                    return Err(self.err(
                        field_span(&o.b, &span),
                        &f("b"),
                        "the edges a and b are parallel or zero: the rectangle has no area",
                    ));
                }
                shapes::rectangle(p0, a, b, &mut tris);
            }
            ObjectKind::Disk => {
                let center = self.req_vec3(&o.center, &f("center"), span.clone())?;
                let normal = self.req_unit(&o.normal, &f("normal"), span.clone())?;
                let radius = self.req_positive(&o.radius, &f("radius"), span.clone())?;
                if tessellate.is_none() {
                    let rot = transform.rotation();
                    let (c, n) = (transform.point(&rot, center), (rot * normal).normalize());
                    scene.quadrics.push(quadric(QuadricKind::Disk, c, n, 0.0, radius * transform.scale));
                    self.warn_if_open(span, field, (material, mat_s.get_ref()), Some(OPEN_RIM.into()), scene);
                    return Ok(());
                }
                shapes::disk(center, normal, radius, segments, &mut tris);
            }
            ObjectKind::Box => {
                let lo = self.req_vec3(&o.min, &f("min"), span.clone())?;
                let hi = self.req_vec3(&o.max, &f("max"), span.clone())?;
                if !(lo.cmplt(hi).all()) {
                    return Err(self.err(
                        field_span(&o.max, &span),
                        &f("max"),
                        "every component of max must exceed min",
                    ));
                }
                shapes::aabox(lo, hi, &mut tris);
            }
            ObjectKind::Cylinder => {
                let y0 = self.req_num(&o.y0, &f("y0"), span.clone())?;
                let y1 = self.req_num(&o.y1, &f("y1"), span.clone())?;
                if y1 <= y0 {
                    return Err(self.err(field_span(&o.y1, &span), &f("y1"), "y1 must exceed y0"));
                }
                let radius = self.req_positive(&o.radius, &f("radius"), span.clone())?;
                let solid = o.solid.as_ref().is_some_and(|s| *s.get_ref());
                if tessellate.is_none() {
                    // The book's cylinder about y, placed by the transform (uniform scale,
                    // rotation, translation keep it a circular cylinder); a solid one adds its
                    // caps, facing out.
                    let rot = transform.rotation();
                    let (b, e) = (transform.point(&rot, DVec3::Y * y0), transform.point(&rot, DVec3::Y * y1));
                    let (axis, r) = ((rot * DVec3::Y).normalize(), radius * transform.scale);
                    let height = (y1 - y0) * transform.scale;
                    scene.quadrics.push(quadric(QuadricKind::Cylinder, b, axis, height, r));
                    if solid {
                        scene.quadrics.push(quadric(QuadricKind::Disk, b, -axis, 0.0, r));
                        scene.quadrics.push(quadric(QuadricKind::Disk, e, axis, 0.0, r));
                    } else {
                        self.warn_if_open(span, field, (material, mat_s.get_ref()), Some(OPEN_RIM.into()), scene);
                    }
                    return Ok(());
                }
                shapes::cylinder(y0, y1, radius, solid, segments, &mut tris);
            }
            ObjectKind::Sierpinski => {
                let center = self.vec3(&o.center, &f("center"))?.unwrap_or(DVec3::ZERO);
                let size = self.positive(&o.size, &f("size"))?.unwrap_or(1.0);
                let level = self.int(&o.level, &f("level"), 0, MAX_SIERPINSKI_LEVEL)?.unwrap_or(3) as u32;
                shapes::sierpinski(center, size, level, &mut tris);
            }
            // A mesh's triangles share vertices: they are placed per vertex, not per triangle.
            ObjectKind::Mesh => return self.mesh(raw, field, &transform, material, casts_shadows, scene),
        }
        let made = tris.len();
        if scene.materials[material as usize].transmits() {
            let placed: Vec<[DVec3; 3]> = tris.iter().map(|&(v, n)| transform.apply(v, n).0).collect();
            self.warn_if_open(raw.span(), field, (material, mat_s.get_ref()), Self::open_edges(&placed), scene);
        }
        let mut dropped = 0;
        for (v, n) in tris {
            let (v, n) = transform.apply(v, n);
            if shapes::is_degenerate(&v) {
                dropped += 1;
            } else {
                scene.triangles.push(tri(v, n));
            }
        }
        if dropped > 0 {
            scene.warnings.push(self.dropped_warning(raw.span(), field, dropped, made));
        }
        Ok(())
    }

    /// A transparent object (of material `material`, named `name`) that is not closed, for the
    /// reason `open` (`None`: it is closed): a ray that enters it through one face may leave
    /// through none, and inside and outside mean nothing. A warning, since such a surface still
    /// renders.
    fn warn_if_open(
        &self,
        span: Range<usize>,
        field: &str,
        (material, name): (u32, &str),
        open: Option<String>,
        scene: &mut Scene,
    ) {
        if let Some(why) = open.filter(|_| scene.materials[material as usize].transmits()) {
            let (line, col) = self.src.line_col(span.start);
            scene.warnings.push(format!(
                "{}:{line}:{col}: {field}: its material {name} is transparent, but the object is not closed ({why}): a ray that enters it need not leave",
                self.src.path.display()
            ));
        }
    }

    /// `warn_if_open`'s reason for triangles with `open` edges that only one of them has.
    fn open_edges(tris: &[[DVec3; 3]]) -> Option<String> {
        let open = shapes::open_edges(tris);
        (open > 0).then(|| format!("{open} edge(s) belong to one triangle only"))
    }

    /// The warning for an object `field` at `span` whose tessellation or mesh had `dropped` of
    /// its `made` triangles of zero area.
    fn dropped_warning(&self, span: Range<usize>, field: &str, dropped: usize, made: usize) -> String {
        let (line, col) = self.src.line_col(span.start);
        format!(
            "{}:{line}:{col}: {field}: dropped {dropped} of its {made} triangle(s): zero area (collinear or repeated vertices)",
            self.src.path.display()
        )
    }

    /// `type = "mesh"`: reads the file that `file` names, relative to the scene file's directory
    /// (errors inside it name that file), and adds its triangles.
    fn mesh(
        &self,
        raw: &Spanned<RawObject>,
        field: &str,
        transform: &Transform,
        material: u32,
        casts_shadows: bool,
        scene: &mut Scene,
    ) -> R<()> {
        let o = raw.get_ref();
        let f = |k: &str| format!("{field}.{k}");
        let Some(file) = &o.file else { return Err(self.missing(raw.span(), &f("file"))) };
        let toml::Value::String(name) = file.get_ref() else {
            let msg = "must be a string: the mesh file's path, relative to the scene file";
            return Err(self.err(file.span(), &f("file"), msg));
        };
        let smooth = match &o.smooth {
            None => false,
            Some(s) => match s.get_ref() {
                toml::Value::Boolean(b) => *b,
                _ => return Err(self.err(s.span(), &f("smooth"), "must be true or false")),
            },
        };
        let path = self.src.path.parent().unwrap_or(Path::new("")).join(name);
        let file_err = |msg: String| self.err(file.span(), &f("file"), msg);
        let format = mesh::Format::of(&path).map_err(file_err)?;
        let bytes = std::fs::read(&path).map_err(|e| file_err(format!("cannot read mesh {}: {e}", path.display())))?;
        let data = mesh::parse(&bytes, &path, format)?;
        drop(bytes);
        let first = scene.triangles.len();
        let built = data.build(transform, smooth, material, casts_shadows, &mut scene.triangles);
        if scene.materials[material as usize].transmits() {
            let placed: Vec<[DVec3; 3]> = scene.triangles[first..].iter().map(|t| t.v).collect();
            let name = o.material.as_ref().map_or(String::new(), |m| m.get_ref().clone());
            self.warn_if_open(raw.span(), field, (material, &name), Self::open_edges(&placed), scene);
        }
        if let Some(first) = built.first_dropped_in(&path) {
            let warning = self.dropped_warning(raw.span(), field, built.dropped, built.made);
            scene.warnings.push(format!("{warning}; the first is the face at {first}"));
        }
        Ok(())
    }

    fn transform(&self, raw: &S<RawTransform>, field: &str) -> R<Transform> {
        let Some(t) = raw else { return Ok(Transform::default()) };
        let t = t.get_ref();
        let f = |k: &str| format!("{field}.{k}");
        Ok(Transform {
            scale: self.positive(&t.scale, &f("scale"))?.unwrap_or(1.0),
            rotate_deg: DVec3::new(
                self.num(&t.rotate_x, &f("rotate_x"))?.unwrap_or(0.0),
                self.num(&t.rotate_y, &f("rotate_y"))?.unwrap_or(0.0),
                self.num(&t.rotate_z, &f("rotate_z"))?.unwrap_or(0.0),
            ),
            translate: self.vec3(&t.translate, &f("translate"))?.unwrap_or(DVec3::ZERO),
        })
    }
}

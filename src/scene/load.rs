//! TOML scene loading: parse (`scene::raw`), then validate every value and resolve every default
//! into a `Scene`. Errors name the file, line, column and field.

use std::collections::{BTreeMap, HashMap};
use std::ops::Range;
use std::path::Path;

use glam::DVec3;
use serde::Deserialize;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use super::build::{CameraError, camera_basis};
use super::error::{SceneError, SourceMap};
use super::keys::{KeyTable, MATERIAL_KEYS, OBJECT_KEYS, ObjectKind, TableType};
use super::mesh;
use super::raw::*;
use super::shapes::{self, Transform};
use super::types::*;
use super::{AUTO_BAILOUT, LoadOptions, MAX_DEPTH, MAX_IMAGE_SIDE, MAX_SAMPLES};
use crate::sampling::check_samples;

pub const MAX_SIERPINSKI_LEVEL: i64 = 7;

/// Reads, parses and validates the scene file at `path` with the default `LoadOptions`: TOML, or
/// Eric Haines' NFF where the name ends in `.nff` (any case; see `load_str_with`).
/// `SceneError::Io` when it cannot be read; `SceneError::Invalid`, naming the line, column and
/// field, when its content is wrong (a mesh file's content: `Invalid` naming its line, or
/// `AtByte` naming its byte for binary PLY). Loader warnings (dropped degenerate triangles)
/// land in `Scene::warnings`.
pub fn load_file(path: &Path) -> Result<Scene, SceneError> {
    load_file_with(path, &LoadOptions::default())
}

/// `load_file` with `options` that change what the loader builds.
pub fn load_file_with(path: &Path, options: &LoadOptions) -> Result<Scene, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io { path: path.to_path_buf(), source })?;
    load_str_with(&text, path, options)
}

/// Parses scene text; `path` names the source in errors, says by its extension which format
/// the text is in (`.nff`: NFF, anything else: TOML), and its directory is where a mesh's `file`
/// is found (`Path::new("x.toml")`: the current directory).
pub fn load_str(text: &str, path: &Path) -> Result<Scene, SceneError> {
    load_str_with(text, path, &LoadOptions::default())
}

/// `load_str` with `options` that change what the loader builds.
///
/// The format follows `path`'s extension here rather than in `load_file_with`, so that callers
/// that read the text themselves (`whitted accuracy` keys its cache on it) read NFF too.
pub fn load_str_with(text: &str, path: &Path, options: &LoadOptions) -> Result<Scene, SceneError> {
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("nff")) {
        return super::nff::load(text, path, options);
    }
    let src = SourceMap { path, text };
    let toml_error = |e: toml::de::Error| {
        let span = e.span().unwrap_or(0..0);
        let field = super::toml_words::key_path_at(text, span.start);
        src.error(span, &field, super::toml_words::plain_message(e.message().trim_end()))
    };
    let doc = DeTable::parse(text).map_err(toml_error)?;
    let written = WrittenKeys::of(doc.get_ref());
    let raw = RawScene::deserialize(toml::de::Deserializer::from(doc)).map_err(toml_error)?;
    Validator { src, written, options: *options, warnings: Default::default() }.scene(raw)
}

/// A key as written in the file, with its span.
type Key = (String, Range<usize>);

/// The keys written in each object and material table, in the order they appear. The typed
/// tables (`RawObject`, `RawMaterial`) cannot report keys they do not know, and which keys are
/// valid depends on the table's `type`, so the loader checks these against `scene::keys`.
#[derive(Default)]
struct WrittenKeys {
    objects: Vec<Vec<Key>>,
    materials: BTreeMap<String, Vec<Key>>,
}

impl WrittenKeys {
    fn of(doc: &DeTable) -> WrittenKeys {
        fn keys(v: &DeValue) -> Vec<Key> {
            let DeValue::Table(t) = v else { return Vec::new() };
            let mut out: Vec<Key> = t.iter().map(|(k, _)| (k.get_ref().to_string(), k.span())).collect();
            out.sort_by_key(|(_, span)| span.start);
            out
        }
        let mut w = WrittenKeys::default();
        if let Some(DeValue::Array(a)) = doc.get("objects").map(|v| v.get_ref()) {
            w.objects = a.iter().map(|o| keys(o.get_ref())).collect();
        }
        if let Some(DeValue::Table(t)) = doc.get("materials").map(|v| v.get_ref()) {
            w.materials = t.iter().map(|(name, m)| (name.get_ref().to_string(), keys(m.get_ref()))).collect();
        }
        w
    }
}

struct Validator<'a> {
    src: SourceMap<'a>,
    written: WrittenKeys,
    options: LoadOptions,
    /// Warnings about values that load but are probably not what was meant (`kr` above 1),
    /// for `Scene::warnings`.
    warnings: std::cell::RefCell<Vec<String>>,
}

type R<T> = Result<T, SceneError>;

impl Validator<'_> {
    fn err(&self, span: Range<usize>, field: &str, msg: impl Into<String>) -> SceneError {
        self.src.error(span, field, msg)
    }

    /// Rejects the first key in `written` that `table` does not list for `kind`, at the key.
    fn check_keys<T: TableType>(&self, table: &KeyTable<T>, kind: T, written: Option<&Vec<Key>>, field: &str) -> R<()> {
        for (key, span) in written.into_iter().flatten() {
            table.check(kind, key).map_err(|msg| self.err(span.clone(), field, msg))?;
        }
        Ok(())
    }

    /// The `type` of a table of `table` (`field`, `{field}.type` in messages): missing, or
    /// unknown, is an error listing its types.
    fn table_type<T: TableType>(&self, table: &KeyTable<T>, kind: &S<String>, span: Range<usize>, field: &str) -> R<T> {
        let Some(kind) = kind else {
            let types = table.type_names().join(" | ");
            return Err(self.err(span, &format!("{field}.type"), format!("missing `type` ({types})")));
        };
        let name = kind.get_ref();
        name.parse().map_err(|_| self.one_of(kind.span(), &format!("{field}.type"), name, &table.type_names()))
    }

    fn scene(&self, raw: RawScene) -> R<Scene> {
        let render = self.render(raw.render)?;
        let Some(camera) = raw.camera else {
            return Err(self.err(0..0, "camera", "the scene has no [camera] table"));
        };
        let camera = self.camera(camera, render.height)?;
        // No [ambient] table: no ambient light. A table must say how bright its light is: with
        // `ls` defaulted, an empty table (or one whose `ls` was commented out to turn the light
        // off) would give the book's full white ambient light instead.
        let ambient = match raw.ambient {
            None => DVec3::ZERO,
            Some(a) => {
                let span = a.span();
                let a = a.into_inner();
                let Some(ls) = self.nonneg(&a.ls, "ambient.ls")? else {
                    return Err(self.err(
                        span,
                        "ambient.ls",
                        "missing `ls`: an [ambient] table must give its radiance scale (ls = 0 or no \
                         [ambient] table for no ambient light)",
                    ));
                };
                let c = self.color(&a.color, "ambient.color")?.unwrap_or(DVec3::ONE);
                ls * c
            }
        };
        let lights = raw
            .lights
            .iter()
            .enumerate()
            .map(|(i, l)| self.light(l, &format!("lights[{i}]")))
            .collect::<R<Vec<_>>>()?;

        let mut materials = Vec::new();
        let mut material_index = HashMap::new();
        for (name, m) in &raw.materials {
            let field = format!("materials.{}", name.get_ref());
            material_index.insert(name.get_ref().clone(), materials.len() as u32);
            materials.push(self.material(m, name.get_ref(), &field)?);
        }

        let mut scene = Scene {
            render,
            camera,
            ambient,
            lights,
            materials,
            spheres: Vec::new(),
            planes: Vec::new(),
            triangles: Vec::new(),
            curved_shapes: 0,
            warnings: Vec::new(),
        };
        for (i, o) in raw.objects.iter().enumerate() {
            self.object(o, i, &material_index, &mut scene)?;
        }
        shapes::drop_degenerate(&mut scene);
        scene.warnings.splice(0..0, self.warnings.take());
        if scene.object_count() == 0 {
            scene.warnings.push(format!(
                "{}: the scene has no objects: the image is the background alone",
                self.src.path.display()
            ));
        }
        Ok(scene)
    }

    fn render(&self, raw: Option<Spanned<RawRender>>) -> R<RenderSettings> {
        let mut s = RenderSettings::default();
        let Some(raw) = raw else { return Ok(s) };
        let r = raw.get_ref();
        if let Some(w) = self.int(&r.width, "render.width", 1, MAX_IMAGE_SIDE)? {
            s.width = w as u32;
        }
        if let Some(h) = self.int(&r.height, "render.height", 1, MAX_IMAGE_SIDE)? {
            s.height = h as u32;
        }
        if let Some(n) = self.int(&r.samples, "render.samples", 1, MAX_SAMPLES)? {
            let span = field_span(&r.samples, &raw.span());
            check_samples(n as u32).map_err(|msg| self.err(span, "render.samples", msg))?;
            s.samples = n as u32;
        }
        if let Some(d) = &r.max_depth {
            match d.get_ref() {
                toml::Value::Integer(x) if (0..=MAX_DEPTH).contains(x) => s.max_depth = *x as u32,
                toml::Value::String(x) if x == "auto" => {
                    s.max_depth = MAX_DEPTH as u32;
                    s.depth_auto = true;
                    s.bailout = AUTO_BAILOUT;
                }
                _ => {
                    let msg = format!("must be an integer in 0..={MAX_DEPTH} or \"auto\"");
                    return Err(self.err(d.span(), "render.max_depth", msg));
                }
            }
        }
        if let Some(b) = self.nonneg(&r.bailout, "render.bailout")? {
            if s.depth_auto && b == 0.0 {
                let span = field_span(&r.bailout, &raw.span());
                let msg =
                    "must be above 0 with max_depth = \"auto\", which would otherwise trace every path to depth 1000";
                return Err(self.err(span, "render.bailout", msg));
            }
            s.bailout = b;
        }
        if let Some(k) = &r.sampler {
            s.sampler = self.spelled(k, "render.sampler")?;
        }
        if let Some(b) = self.color(&r.background, "render.background")? {
            s.background = b;
        }
        if let Some(t) = &r.tonemap {
            s.tonemap = self.spelled(t, "render.tonemap")?;
        }
        if let Some(o) = &r.ray_offset {
            s.ray_offset = self.spelled(o, "render.ray_offset")?;
        }
        if let Some(p) = &r.precision {
            s.precision = self.spelled(p, "render.precision")?;
        }
        if let Some(g) = &r.gamma {
            s.gamma = match g.get_ref() {
                toml::Value::String(x) if x == "srgb" => Gamma::Srgb,
                toml::Value::Float(x) if x.is_finite() && *x > 0.0 => Gamma::Power(*x),
                toml::Value::Integer(x) if *x > 0 => Gamma::Power(*x as f64),
                _ => {
                    return Err(self.err(g.span(), "render.gamma", "must be a positive number or \"srgb\""));
                }
            };
        }
        Ok(s)
    }

    fn camera(&self, raw: Spanned<RawCamera>, height: u32) -> R<Camera> {
        let span = raw.span();
        let c = raw.into_inner();
        let kind = match &c.kind {
            Some(k) => self.spelled(k, "camera.type")?,
            None => ProjectionType::Pinhole,
        };
        let eye = self.req_vec3(&c.eye, "camera.eye", span.clone())?;
        let look_at = self.req_vec3(&c.look_at, "camera.look_at", span.clone())?;
        let up = self.vec3(&c.up, "camera.up")?.unwrap_or(DVec3::Y);
        let zoom = self.positive(&c.zoom, "camera.zoom")?.unwrap_or(1.0);
        let pixel_size = self.positive(&c.pixel_size, "camera.pixel_size")?.unwrap_or(1.0) / zoom;

        let (u, v, w) = camera_basis(eye, look_at, up).map_err(|e| match e {
            CameraError::NoViewDirection | CameraError::NotFinite => {
                self.err(field_span(&c.look_at, &span), "camera.look_at", e.to_string())
            }
            CameraError::ZeroUp | CameraError::UpParallelToView => {
                self.err(field_span(&c.up, &span), "camera.up", e.to_string())
            }
        })?;

        let projection = match kind {
            ProjectionType::Pinhole => {
                match (&c.view_distance, &c.fov) {
                    (Some(_), Some(f)) => {
                        return Err(self.err(f.span(), "camera.fov", "give either view_distance or fov, not both"));
                    }
                    (None, None) => {
                        return Err(self.err(
                            span,
                            "camera",
                            "a pinhole camera needs view_distance (the book's d) or fov (vertical, degrees)",
                        ));
                    }
                    (Some(_), None) => Projection::Pinhole {
                        view_distance: self.positive(&c.view_distance, "camera.view_distance")?.unwrap(),
                    },
                    (None, Some(f)) => {
                        let fov = *f.get_ref();
                        if !(fov > 0.0 && fov < 180.0) {
                            return Err(self.err(
                                f.span(),
                                "camera.fov",
                                format!("fov must lie strictly between 0 and 180 degrees, got {fov}"),
                            ));
                        }
                        // The view plane's height (height * pixel_size) subtends fov.
                        let half = 0.5 * height as f64 * pixel_size;
                        Projection::Pinhole { view_distance: half / (0.5 * fov.to_radians()).tan() }
                    }
                }
            }
            ProjectionType::Orthographic => {
                for (k, n) in [(&c.view_distance, "view_distance"), (&c.fov, "fov")] {
                    if let Some(x) = k {
                        return Err(self.err(
                            x.span(),
                            &format!("camera.{n}"),
                            "an orthographic camera takes no view_distance or fov (use pixel_size and zoom)",
                        ));
                    }
                }
                Projection::Orthographic
            }
        };
        Ok(Camera { projection, eye, u, v, w, pixel_size })
    }

    fn light(&self, raw: &Spanned<RawLight>, field: &str) -> R<Light> {
        let l = raw.get_ref();
        let Some(kind) = &l.kind else {
            let types = <LightType as strum::VariantNames>::VARIANTS.join(" | ");
            return Err(self.err(raw.span(), &format!("{field}.type"), format!("missing `type` ({types})")));
        };
        let f = |k: &str| format!("{field}.{k}");
        let kind = match self.spelled(kind, &f("type"))? {
            LightType::Point => {
                if let Some(d) = &l.direction {
                    return Err(self.err(d.span(), &f("direction"), "a point light takes `position`, not `direction`"));
                }
                LightKind::Point { position: self.req_vec3(&l.position, &f("position"), raw.span())? }
            }
            LightType::Directional => {
                if let Some(p) = &l.position {
                    return Err(self.err(
                        p.span(),
                        &f("position"),
                        "a directional light takes `direction`, not `position`",
                    ));
                }
                LightKind::Directional { direction: self.req_unit(&l.direction, &f("direction"), raw.span())? }
            }
        };
        let ls = self.nonneg(&l.ls, &f("ls"))?.unwrap_or(1.0);
        let color = self.color(&l.color, &f("color"))?.unwrap_or(DVec3::ONE);
        // The book's lights cast no shadows unless set_shadows(true) is called.
        let shadows = l.shadows.as_ref().is_some_and(|s| *s.get_ref());
        Ok(Light { kind, radiance: ls * color, shadows })
    }

    /// `[materials.NAME]` (`name`), whose path in messages is `field` (`materials.NAME`).
    fn material(&self, raw: &Spanned<RawMaterial>, name: &str, field: &str) -> R<Material> {
        let m = raw.get_ref();
        let f = |k: &str| format!("{field}.{k}");
        let kind = self.table_type(&MATERIAL_KEYS, &m.kind, raw.span(), field)?;
        self.check_keys(&MATERIAL_KEYS, kind, self.written.materials.get(name), field)?;
        let mut out = Material::unlit(kind);
        if kind == MaterialKind::Emissive {
            let ls = self.nonneg(&m.ls, &f("ls"))?.unwrap_or(1.0);
            let ce = self.color(&m.ce, &f("ce"))?.unwrap_or(DVec3::ONE);
            out.emission = ls * ce;
            return Ok(out);
        }
        out.ka = self.nonneg(&m.ka, &f("ka"))?.unwrap_or(0.25);
        out.kd = self.nonneg(&m.kd, &f("kd"))?.unwrap_or(0.75);
        out.cd = self.color(&m.cd, &f("cd"))?.unwrap_or(DVec3::ONE);
        if kind != MaterialKind::Matte {
            out.ks = self.nonneg(&m.ks, &f("ks"))?.unwrap_or(0.25);
            out.cs = self.color(&m.cs, &f("cs"))?.unwrap_or(DVec3::ONE);
            out.exp = self.positive(&m.exp, &f("exp"))?.unwrap_or(20.0);
        }
        if kind == MaterialKind::Reflective {
            out.kr = self.nonneg(&m.kr, &f("kr"))?.unwrap_or(0.75);
            if let Some(kr) = m.kr.as_ref().filter(|_| out.kr > 1.0) {
                let (line, col) = self.src.line_col(kr.span().start);
                self.warnings.borrow_mut().push(format!(
                    "{}:{line}:{col}: {}: kr = {} is above 1, so the mirror reflects more light than reaches it",
                    self.src.path.display(),
                    f("kr"),
                    out.kr
                ));
            }
            out.cr = self.color(&m.cr, &f("cr"))?.unwrap_or(DVec3::ONE);
        }
        Ok(out)
    }

    /// `objects[index]`.
    fn object(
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
        let segments = self.int(&o.segments, &f("segments"), 3, 4096)?.unwrap_or(96) as u32;
        let segments = self.options.segments.unwrap_or(segments);
        if matches!(kind, ObjectKind::Disk | ObjectKind::Cylinder) {
            scene.curved_shapes += 1;
        }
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
                let radius = self.req_positive(&o.radius, &f("radius"), span)?;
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
                let radius = self.req_positive(&o.radius, &f("radius"), span)?;
                let solid = o.solid.as_ref().is_some_and(|s| *s.get_ref());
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
        let built = data.build(transform, smooth, material, casts_shadows, &mut scene.triangles);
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

    // ---- value helpers: each checks one kind of value and names the field on failure ----

    fn one_of(&self, span: Range<usize>, field: &str, got: &str, options: &[&str]) -> SceneError {
        self.err(span, field, format!("unknown value \"{got}\" (expected one of: {})", options.join(", ")))
    }

    /// A value of one of the scene's enums, by its one spelling; an unknown one is an error at
    /// the value listing the spellings.
    fn spelled<T: std::str::FromStr + strum::VariantNames>(&self, v: &Spanned<String>, field: &str) -> R<T> {
        v.get_ref().parse().map_err(|_| self.one_of(v.span(), field, v.get_ref(), T::VARIANTS))
    }

    fn int(&self, v: &S<i64>, field: &str, lo: i64, hi: i64) -> R<Option<i64>> {
        let Some(s) = v else { return Ok(None) };
        let x = *s.get_ref();
        if x < lo || x > hi {
            let what = if lo == 1 && x <= 0 {
                format!("must be at least 1, got {x}")
            } else {
                format!("must lie in {lo}..={hi}, got {x}")
            };
            return Err(self.err(s.span(), field, what));
        }
        Ok(Some(x))
    }

    fn num(&self, v: &S<f64>, field: &str) -> R<Option<f64>> {
        let Some(s) = v else { return Ok(None) };
        let x = *s.get_ref();
        if !x.is_finite() {
            return Err(self.err(s.span(), field, format!("must be a finite number, got {x}")));
        }
        Ok(Some(x))
    }

    fn nonneg(&self, v: &S<f64>, field: &str) -> R<Option<f64>> {
        let x = self.num(v, field)?;
        if let (Some(x), Some(s)) = (x, v)
            && x < 0.0
        {
            return Err(self.err(s.span(), field, format!("must not be negative, got {x}")));
        }
        Ok(x)
    }

    fn positive(&self, v: &S<f64>, field: &str) -> R<Option<f64>> {
        let x = self.num(v, field)?;
        if let (Some(x), Some(s)) = (x, v)
            && x <= 0.0
        {
            return Err(self.err(s.span(), field, format!("must be positive, got {x}")));
        }
        Ok(x)
    }

    fn vec3(&self, v: &S<Vec<f64>>, field: &str) -> R<Option<DVec3>> {
        let Some(s) = v else { return Ok(None) };
        let a = s.get_ref();
        if a.len() != 3 {
            return Err(self.err(s.span(), field, format!("must be a list of 3 numbers, got {}", a.len())));
        }
        if a.iter().any(|x| !x.is_finite()) {
            return Err(self.err(s.span(), field, "components must be finite numbers"));
        }
        Ok(Some(DVec3::new(a[0], a[1], a[2])))
    }

    fn color(&self, v: &S<Vec<f64>>, field: &str) -> R<Option<DVec3>> {
        let c = self.vec3(v, field)?;
        if let (Some(c), Some(s)) = (c, v)
            && c.min_element() < 0.0
        {
            return Err(self.err(s.span(), field, "colour components must not be negative"));
        }
        Ok(c)
    }

    fn req_vec3(&self, v: &S<Vec<f64>>, field: &str, table: Range<usize>) -> R<DVec3> {
        self.vec3(v, field)?.ok_or_else(|| self.missing(table, field))
    }

    fn req_unit(&self, v: &S<Vec<f64>>, field: &str, table: Range<usize>) -> R<DVec3> {
        let x = self.req_vec3(v, field, table)?;
        if x.length() == 0.0 {
            return Err(self.err(v.as_ref().unwrap().span(), field, "is the zero vector: it has no direction"));
        }
        Ok(x.normalize())
    }

    fn req_num(&self, v: &S<f64>, field: &str, table: Range<usize>) -> R<f64> {
        self.num(v, field)?.ok_or_else(|| self.missing(table, field))
    }

    fn req_positive(&self, v: &S<f64>, field: &str, table: Range<usize>) -> R<f64> {
        self.positive(v, field)?.ok_or_else(|| self.missing(table, field))
    }

    fn missing(&self, table: Range<usize>, field: &str) -> SceneError {
        let key = field.rsplit('.').next().unwrap_or(field);
        self.err(table, field, format!("missing `{key}`"))
    }
}

fn field_span<T>(v: &S<T>, table: &Range<usize>) -> Range<usize> {
    v.as_ref().map_or(table.clone(), |s| s.span())
}

//! TOML scene loading: parse (`scene::raw`), then validate every value and resolve every default
//! into a `Scene`. Errors name the file, line, column and field. The entry points (which hand
//! `.nff` files to `scene::nff`) and the `[render]`, `[camera]`, light and material tables are
//! here; the objects are in `objects`, the loader's state and its checks of single values in
//! `validator`.

mod objects;
mod validator;

use std::collections::HashMap;
use std::path::Path;

use glam::DVec3;
use serde::Deserialize;
use toml::Spanned;
use toml::de::DeTable;

use super::build::{CameraError, camera_basis};
use super::error::{SceneError, SourceMap};
use super::keys::MATERIAL_KEYS;
use super::raw::*;
use super::shapes;
use super::types::*;
use super::{LoadOptions, MAX_DEPTH, MAX_IMAGE_SIDE, MAX_SAMPLES, auto_bailout};
use crate::sampling::check_samples;
use validator::{R, Validator, WrittenKeys, field_span};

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

impl Validator<'_> {
    fn scene(&self, raw: RawScene) -> R<Scene> {
        let depth_span = raw.render.as_ref().and_then(|r| r.get_ref().max_depth.as_ref()).map_or(0..0, |d| d.span());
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
            quadrics: Vec::new(),
            triangles: Vec::new(),
            curved_shapes: 0,
            warnings: Vec::new(),
        };
        for (i, o) in raw.objects.iter().enumerate() {
            self.object(o, i, &material_index, &mut scene)?;
        }
        shapes::drop_degenerate(&mut scene);
        // `auto` traces to depth 1000 and leaves the stop to the bail-out; a path that splits
        // pushes one branch per bounce on a stack of at most STACK_SIZE, and the bound that
        // stops a branch grows by the branch weight at every transmitting bounce.
        if scene.render.depth_auto && scene.has_transmission() {
            return Err(self.err(
                depth_span,
                "render.max_depth",
                "\"auto\" traces to depth 1000, and a scene with a transparent or dielectric material splits its paths there: deeper than the kernel's stack of pending rays, with a bail-out bound that grows at each split; give max_depth a number",
            ));
        }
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
        // "auto" without a bail-out of its own: the display-space threshold for this gamma.
        if s.depth_auto && r.bailout.is_none() {
            s.bailout = auto_bailout(s.gamma);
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
        // Transparent's defaults are the book's glass (ch. 27: no ambient or diffuse part, a
        // sharp highlight, kr 0.1, kt 0.9, ior 1.5), Dielectric's its ch. 28 glass (the same
        // with ks 0.2, eta_in 1.5, eta_out 1, white filters); the others' are Phong's.
        let glass = kind == MaterialKind::Transparent;
        let dielectric = kind == MaterialKind::Dielectric;
        let clear = glass || dielectric;
        out.ka = self.nonneg(&m.ka, &f("ka"))?.unwrap_or(if clear { 0.0 } else { 0.25 });
        out.kd = self.nonneg(&m.kd, &f("kd"))?.unwrap_or(if clear { 0.0 } else { 0.75 });
        out.cd = self.color(&m.cd, &f("cd"))?.unwrap_or(DVec3::ONE);
        if kind != MaterialKind::Matte {
            let ks = if glass {
                0.5
            } else if dielectric {
                0.2
            } else {
                0.25
            };
            out.ks = self.nonneg(&m.ks, &f("ks"))?.unwrap_or(ks);
            out.cs = self.color(&m.cs, &f("cs"))?.unwrap_or(DVec3::ONE);
            out.exp = self.positive(&m.exp, &f("exp"))?.unwrap_or(if clear { 2000.0 } else { 20.0 });
        }
        if dielectric {
            let eta_in = self.positive(&m.eta_in, &f("eta_in"))?.unwrap_or(1.5);
            let eta_out = self.positive(&m.eta_out, &f("eta_out"))?.unwrap_or(1.0);
            out.ior = eta_in / eta_out;
            out.cf_in = self.filter(&m.cf_in, &f("cf_in"))?.unwrap_or(DVec3::ONE);
            out.cf_out = self.filter(&m.cf_out, &f("cf_out"))?.unwrap_or(DVec3::ONE);
        }
        if glass {
            out.kt = self.nonneg(&m.kt, &f("kt"))?.unwrap_or(0.9);
            out.ior = self.positive(&m.ior, &f("ior"))?.unwrap_or(1.5);
        }
        if kind == MaterialKind::Reflective || glass {
            out.kr = self.nonneg(&m.kr, &f("kr"))?.unwrap_or(if glass { 0.1 } else { 0.75 });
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
}

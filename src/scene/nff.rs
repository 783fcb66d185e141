//! Eric Haines' Neutral File Format (NFF), the format of his Standard Procedural Databases
//! (SPD): a reader that resolves a `.nff` file into the same `Scene` the TOML loader makes.
//!
//! The file is read as whitespace-separated words, as the SPD's own reader (`readnff.c`, which
//! uses `fscanf`) reads it, so an entity's numbers may run on over lines; `#` starts a comment
//! that runs to the end of the line. Every entity must start a line, which is how an entity
//! given too many numbers is caught. How each entity and field maps onto the book's model, and
//! why, is in docs/scene-format.md ("NFF"); in short:
//!
//! - `v` gives the pinhole camera (`angle` is the vertical field of view over the whole image
//!   height, as SPD's POV-Ray output reads it) and the image size (`resolution`);
//! - `l` is a point light that casts shadows, of radiance `pi * I` so that the book's Lambertian
//!   `kd cd / pi` reflects NFF's `Kd * colour * I`, with `I = 1/sqrt(lights)` where the light has
//!   no colour (the SPD's convention);
//! - `f` is a book material: `kd = Kd`, `cd` the colour, `ks = Ks / pi` (the same scaling), a
//!   white highlight of exponent `Shine`, a white mirror `kr = Ks`, no ambient; with `T > 0`
//!   the book's Transparent, `kt = T` and NFF's index of refraction (`nff_material`);
//! - `s` spheres, `p` polygons (triangulated; concave ones ear-clipped), `pp` polygons with
//!   vertex normals (smooth), `c` open cylinders (equal radii) as the book's exact open cylinder,
//!   and open cones tessellated with a segment count that keeps their outline within half a
//!   pixel (`cone_segments`; cylinders too where the load gives `LoadOptions::segments`).
//!
//! The scene renders to depth 4 (`MAX_DEPTH`) with one sample per pixel and no ambient light.
//!
//! Here: the entities, read into the `Reader`, and the scene made from them; the reader's state
//! and its reads of single words are in `reader`, the cones' segment counts in `cone`.

mod cone;
mod reader;

use std::f64::consts::PI;
use std::path::Path;

use glam::DVec3;

pub use cone::{MAX_CONE_SEGMENTS, MIN_CONE_SEGMENTS, cone_segments};
use reader::{NffLight, R, Reader, View, Word, is_number, words};

use super::build::CameraError;
use super::error::SourceMap;
use super::shapes;
use super::types::*;
use super::{LoadOptions, MAX_IMAGE_SIDE};

/// The reflection depth an NFF scene renders to: the SPD counts the eye ray as depth 1 of its
/// "maximum tree depth 5", and whitted's eye ray is depth 0, so rays of depth 0..=4 are traced.
pub const MAX_DEPTH: u32 = 4;
/// Most vertices one `p` or `pp` may declare; a larger count is an error before anything is
/// allocated for it. Ear clipping a concave polygon is quadratic or worse in its vertex count,
/// and the SPD's largest polygon has 144.
pub const MAX_POLYGON_VERTICES: usize = 4096;
/// The image side where `v` gives no `resolution` (the SPD's own size).
pub const DEFAULT_RESOLUTION: u32 = 512;

/// Reads NFF `text`; `path` names it in errors.
pub(crate) fn load(text: &str, path: &Path, options: &LoadOptions) -> R<Scene> {
    let mut r = Reader {
        src: SourceMap { path, text },
        words: words(text),
        pos: 0,
        options: *options,
        background: DVec3::ZERO,
        view: None,
        lights: Vec::new(),
        materials: Vec::new(),
        fill: None,
        spheres: Vec::new(),
        quadrics: Vec::new(),
        triangles: Vec::new(),
        cones: 0,
        empty: (0, None),
        not_simple: (0, None),
    };
    r.entities()?;
    r.scene()
}

/// What each entity takes, for messages about too many or too few numbers.
fn takes(entity: &str) -> &'static str {
    match entity {
        "b" => "`b` takes 3 numbers: red green blue",
        "l" => "`l` takes 3 numbers (x y z), or 6 with a colour (x y z r g b)",
        "f" => "`f` takes 8 numbers: red green blue Kd Ks Shine T index_of_refraction",
        "s" => "`s` takes 4 numbers: center x y z, radius",
        "c" => "`c` takes 8 numbers: base x y z base_radius apex x y z apex_radius",
        "p" => "`p n` takes n vertices of 3 numbers (x y z)",
        "pp" => "`pp n` takes n vertices of 6 numbers (x y z, normal x y z)",
        "v.from" => "`from` takes 3 numbers",
        "v.at" => "`at` takes 3 numbers",
        "v.up" => "`up` takes 3 numbers",
        "v.angle" => "`angle` takes 1 number",
        "v.hither" => "`hither` takes 1 number",
        "v.yon" => "`yon` takes 1 number",
        "v.resolution" => "`resolution` takes 2 integers",
        _ => "",
    }
}

const ENTITIES: &str = "v, b, l, f, s, p, pp, c, and # comments";
const VIEW_KEYS: [&str; 7] = ["from", "at", "up", "angle", "hither", "yon", "resolution"];

impl<'a> Reader<'a> {
    fn entities(&mut self) -> R<()> {
        // The entity (or view key) read last and where, for messages about what follows it.
        let mut last: Option<(String, Word)> = None;
        while let Some(w) = self.peek() {
            if !w.first {
                let (name, at) = last.as_ref().expect("the first word of a file starts its line");
                let takes = takes(name);
                return Err(self.error(
                    &w,
                    name,
                    format!(
                        "unexpected `{}` after the `{name}` that starts at line {}: {takes}, and each entity starts a new line",
                        w.text, at.line
                    ),
                ));
            }
            self.pos += 1;
            let name = match w.text {
                "v" => self.view(&w)?,
                "b" => {
                    self.background = self.color("b", "the background's")?;
                    "b".to_string()
                }
                "l" => {
                    self.light()?;
                    "l".to_string()
                }
                "f" => {
                    self.fill()?;
                    "f".to_string()
                }
                "s" | "p" | "pp" | "c" => {
                    self.object(&w)?;
                    w.text.to_string()
                }
                // Most likely one number or vertex more than the entity before it takes.
                other if is_number(&w) => {
                    let (field, after) = match &last {
                        Some((name, at)) => (
                            name.as_str(),
                            format!("; the `{name}` at line {} takes no more ({})", at.line, takes(name)),
                        ),
                        None => ("", String::new()),
                    };
                    return Err(self.error(
                        &w,
                        field,
                        format!("found the number `{other}` where an entity ({ENTITIES}) should start{after}"),
                    ));
                }
                other => {
                    return Err(self.error(&w, "", format!("unknown entity `{other}` (NFF has {ENTITIES})")));
                }
            };
            // A view key's messages name the key's own line: the view runs over several.
            let at = if name.starts_with("v.") { self.words[self.pos - 1] } else { w };
            last = Some((name, at));
        }
        Ok(())
    }

    /// `v` and its keys, in any order, each at most once; returns the last key's field name.
    fn view(&mut self, v: &Word<'a>) -> R<String> {
        if let Some((_, first)) = &self.view {
            let line = first.line;
            return Err(self.error(v, "v", format!("a second view: the first is at line {line}, and NFF has one")));
        }
        let mut seen: [Option<usize>; 7] = [None; 7];
        let (mut from, mut at, mut up, mut angle) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, 0.0);
        let (mut width, mut height) = (DEFAULT_RESOLUTION, DEFAULT_RESOLUTION);
        let mut last = "v".to_string();
        while let Some(k) = self.peek() {
            let Some(key) = VIEW_KEYS.iter().position(|&name| name == k.text) else { break };
            let field = format!("v.{}", k.text);
            if let Some(line) = seen[key] {
                return Err(self.error(
                    &k,
                    &field,
                    format!("`{}` given twice in one view (first at line {line})", k.text),
                ));
            }
            seen[key] = Some(k.line);
            self.pos += 1;
            match k.text {
                "from" => from = self.point(&field, "from")?,
                "at" => at = self.point(&field, "at")?,
                "up" => up = self.point(&field, "up")?,
                "angle" => {
                    angle = self.number(&field, &|| "the view angle (degrees)".to_string())?;
                    if !(angle > 0.0 && angle < 180.0) {
                        let w = self.words[self.pos - 1];
                        return Err(self.error(
                            &w,
                            &field,
                            format!("the view angle must lie strictly between 0 and 180 degrees, got {}", w.text),
                        ));
                    }
                }
                // Neither clips anything: whitted's rays start at the eye and have no end.
                "hither" | "yon" => {
                    let what = k.text.to_string();
                    self.number(&field, &|| format!("the {what} distance"))?;
                }
                _ => {
                    let side = MAX_IMAGE_SIDE;
                    width = self.integer(&field, "the x resolution", 1, side)? as u32;
                    height = self.integer(&field, "the y resolution", 1, side)? as u32;
                }
            }
            // Every key starts a line, as the entities do.
            if let Some(next) = self.peek()
                && !next.first
            {
                return Err(self.error(
                    &next,
                    &field,
                    format!("unexpected `{}` after `{}`: {}", next.text, k.text, takes(&field)),
                ));
            }
            last = field;
        }
        for (key, name) in VIEW_KEYS.iter().enumerate().take(4) {
            if seen[key].is_none() {
                let found = self.peek().map_or("the end of the file".to_string(), |w| format!("`{}`", w.text));
                return Err(self.error(
                    v,
                    &format!("v.{name}"),
                    format!(
                        "the view has no `{name}`: `v` takes from, at, up and angle, and optionally hither and \
                         resolution, each on its own line (the view ends at {found})"
                    ),
                ));
            }
        }
        self.view = Some((View { from, at, up, angle, width, height }, *v));
        Ok(last)
    }

    fn light(&mut self) -> R<()> {
        let position = self.point("l", "the light's")?;
        // The colour is optional, so it must go on in the line that ends the position.
        let color = match self.peek() {
            Some(w) if !w.first => Some(self.color("l.color", "the light's colour")?),
            _ => None,
        };
        self.lights.push(NffLight { position, color });
        Ok(())
    }

    fn fill(&mut self) -> R<()> {
        let color = self.color("f", "the colour's")?;
        let kd = self.nonneg("f.Kd", "Kd")?;
        let ks = self.nonneg("f.Ks", "Ks")?;
        let shine = self.nonneg("f.Shine", "Shine")?;
        if ks > 0.0 && shine == 0.0 {
            let w = self.words[self.pos - 1];
            return Err(self.error(
                &w,
                "f.Shine",
                "Shine (the highlight's exponent) must be positive where Ks > 0, got 0",
            ));
        }
        let t = self.nonneg("f.T", "T (transmittance)")?;
        let ior = self.number("f.index_of_refraction", &|| "the index of refraction".to_string())?;
        // It matters only where the material transmits; the SPD writes 1 or more there.
        if t > 0.0 && ior <= 0.0 {
            let w = self.words[self.pos - 1];
            return Err(self.error(
                &w,
                "f.index_of_refraction",
                format!("the index of refraction must be positive where T > 0, got {}", w.text),
            ));
        }
        let index = self.materials.len() as u32;
        self.materials.push(nff_material(color, kd, ks, shine, t, ior, self.options.spd_rays));
        self.fill = Some(index);
        Ok(())
    }

    fn object(&mut self, o: &Word) -> R<()> {
        let entity = o.text;
        let Some((view, _)) = &self.view else {
            return Err(self.error(
                o,
                entity,
                format!("`{entity}` comes before the view: NFF gives `v` before any object"),
            ));
        };
        // The cones' segment counts need the eye and the size of a pixel.
        let (eye, pixel_angle) = (view.from, 2.0 * (0.5 * view.angle.to_radians()).tan() / view.height as f64);
        let Some(material) = self.fill else {
            return Err(self.error(
                o,
                entity,
                format!("`{entity}` has no material: NFF objects take the last `f` before them, and none comes before this one"),
            ));
        };
        let mut tris: Vec<shapes::TriangleData> = Vec::new();
        match entity {
            "s" => {
                let center = self.point("s", "the sphere's center")?;
                let radius = self.sphere_radius()?;
                self.spheres.push(Sphere { center, radius, material, casts_shadows: true });
                return Ok(());
            }
            "p" | "pp" => self.polygon(o, &mut tris)?,
            _ => {
                let base = self.point("c", "the base's")?;
                let base_radius = self.cone_radius("c.base_radius", "base_radius")?;
                let apex = self.point("c", "the apex's")?;
                let apex_radius = self.cone_radius("c.apex_radius", "apex_radius")?;
                if base == apex {
                    return Err(self.error(o, "c", "base and apex coincide: the cone has no axis"));
                }
                self.cones += 1;
                // A cylinder (equal radii) is the book's open cylinder, traced exactly, unless
                // the load asks for tessellations (`LoadOptions::segments`, as `whitted accuracy`
                // does to compare the two); a true cone has no exact form here and is cut.
                if base_radius == apex_radius && base_radius > 0.0 && self.options.segments.is_none() {
                    let axis = apex - base;
                    self.quadrics.push(Quadric {
                        kind: QuadricKind::Cylinder,
                        base,
                        axis: axis.normalize(),
                        height: axis.length(),
                        radius: base_radius,
                        material,
                        casts_shadows: true,
                    });
                    return Ok(());
                }
                let segments = match self.options.segments {
                    Some(n) => n.max(3),
                    None => cone_segments(eye, pixel_angle, base, base_radius, apex, apex_radius),
                };
                shapes::cone(base, base_radius, apex, apex_radius, segments, &mut tris);
            }
        }
        // Zero-area triangles (a straight run in a polygon, a point-like cone) cover nothing and
        // go quietly; an object that is nothing but is counted for a warning.
        let before = self.triangles.len();
        for (v, normals) in tris {
            if !shapes::is_degenerate(&v) {
                self.triangles.push(Triangle { v, normals, material, casts_shadows: true });
            }
        }
        if self.triangles.len() == before {
            self.empty.0 += 1;
            self.empty.1.get_or_insert(o.line);
        }
        Ok(())
    }

    fn sphere_radius(&mut self) -> R<f64> {
        let r = self.number("s.radius", &|| "the sphere's radius".to_string())?;
        if r < 0.0 {
            let w = self.words[self.pos - 1];
            return Err(self.error(
                &w,
                "s.radius",
                format!(
                    "a negative radius ({}) is not supported: NFF's negative radius shows only the inside, and \
                     whitted's surfaces are two-sided; write it positive",
                    w.text
                ),
            ));
        }
        Ok(r)
    }

    fn cone_radius(&mut self, field: &str, name: &str) -> R<f64> {
        let r = self.number(field, &|| format!("the cone's {name}"))?;
        if r < 0.0 {
            let w = self.words[self.pos - 1];
            return Err(self.error(
                &w,
                field,
                format!(
                    "a negative {name} ({}) is not supported: NFF's negative radii show only the inside, and \
                     whitted's surfaces are two-sided; write them positive",
                    w.text
                ),
            ));
        }
        Ok(r)
    }

    /// `p n` or `pp n` and its vertices, triangulated into `out`.
    fn polygon(&mut self, o: &Word, out: &mut Vec<shapes::TriangleData>) -> R<()> {
        let entity = o.text;
        let patch = entity == "pp";
        let Some(cw) = self.peek() else {
            return Err(self.error_at_end(entity, format!("the file ends where `{entity}`'s vertex count should be")));
        };
        let Ok(n) = cw.text.parse::<i64>() else {
            return Err(self.error(
                &cw,
                entity,
                format!("expected the vertex count after `{entity}`, found `{}`", cw.text),
            ));
        };
        if n < 3 {
            return Err(self.error(&cw, entity, format!("a polygon needs at least 3 vertices, got {n}")));
        }
        if n > MAX_POLYGON_VERTICES as i64 {
            return Err(self.error(
                &cw,
                entity,
                format!("a polygon of {n} vertices is more than this reader takes ({MAX_POLYGON_VERTICES})"),
            ));
        }
        self.pos += 1;
        let n = n as usize;
        let mut points = Vec::with_capacity(n);
        let mut normals = Vec::with_capacity(if patch { n } else { 0 });
        for k in 1..=n {
            match self.peek() {
                None => {
                    return Err(self.error_at_end(
                        entity,
                        format!(
                            "the file ends after {} of the {n} vertices the `{entity}` at line {} declares",
                            k - 1,
                            o.line
                        ),
                    ));
                }
                Some(w) if !is_number(&w) => {
                    return Err(self.error(
                        &w,
                        entity,
                        format!(
                            "the `{entity}` at line {} declares {n} vertices, but only {} follow (found `{}`)",
                            o.line,
                            k - 1,
                            w.text
                        ),
                    ));
                }
                Some(_) => {}
            }
            points.push(self.point(entity, &format!("vertex {k}'s"))?);
            if patch {
                // `point` reports a file that ends before the normal; found by tests/suite/fuzz.rs,
                // which indexed past the last word here.
                let start = self.peek();
                let normal = self.point(entity, &format!("vertex {k}'s normal"))?;
                if let Some(start) = start
                    && normal == DVec3::ZERO
                {
                    return Err(self.error(&start, entity, format!("vertex {k}'s normal is the zero vector")));
                }
                normals.push(normal.normalize());
            }
        }
        let mut tris = Vec::with_capacity(n - 2);
        if !shapes::triangulate_polygon(&points, &mut tris) {
            self.not_simple.0 += 1;
            self.not_simple.1.get_or_insert(o.line);
        }
        for [a, b, c] in tris {
            let ns = patch.then(|| [normals[a], normals[b], normals[c]]);
            out.push(([points[a], points[b], points[c]], ns));
        }
        Ok(())
    }

    /// The scene from what was read.
    fn scene(self) -> R<Scene> {
        let Some((view, view_word)) = self.view else {
            return Err(self.src.error(
                0..0,
                "v",
                "the file has no view: NFF needs a `v` entity (from, at, up, angle, resolution)",
            ));
        };
        let half = 0.5 * view.height as f64;
        let projection = Projection::Pinhole { view_distance: half / (0.5 * view.angle.to_radians()).tan() };
        let camera = Camera::new(projection, view.from, view.at, view.up, 1.0).map_err(|e| {
            let field = match e {
                CameraError::ZeroUp | CameraError::UpParallelToView => "v.up",
                CameraError::NoViewDirection | CameraError::NotFinite => "v.at",
            };
            let message = match e {
                CameraError::NoViewDirection => "at equals from: the view has no direction".to_string(),
                CameraError::UpParallelToView => "up is parallel to the view direction (at - from)".to_string(),
                other => other.to_string(),
            };
            self.error(&view_word, field, message)
        })?;
        let render = RenderSettings {
            width: view.width,
            height: view.height,
            max_depth: MAX_DEPTH,
            background: self.background,
            ..RenderSettings::default()
        };
        let mut scene = Scene::new(render, camera);
        // The SPD's lights have no colour and share one intensity, 1/sqrt(lights), so that the
        // image's brightness barely depends on how many there are.
        let share = DVec3::splat(1.0 / (self.lights.len() as f64).sqrt());
        for l in &self.lights {
            scene.lights.push(Light {
                kind: LightKind::Point { position: l.position },
                radiance: PI * l.color.unwrap_or(share),
                shadows: true,
            });
        }
        for m in self.materials {
            scene.add_material(m);
        }
        scene.spheres = self.spheres;
        scene.quadrics = self.quadrics;
        scene.triangles = self.triangles;
        scene.curved_shapes = self.cones;
        let path = self.src.path.display();
        if let (n, Some(line)) = self.empty {
            scene.warnings.push(format!(
                "{path}:{line}: dropped {n} object(s) with no area (a polygon with every vertex on one line, or a \
                 cone whose radii are both 0), this one the first"
            ));
        }
        if let (n, Some(line)) = self.not_simple {
            scene.warnings.push(format!(
                "{path}:{line}: {n} polygon(s) cross themselves (two of their edges cross), which no triangulation \
                 gets right: their triangles may cover the wrong area; this one is the first"
            ));
        }
        shapes::drop_degenerate(&mut scene);
        Ok(scene)
    }
}

/// NFF's `f` on the book's model (docs/scene-format.md, "NFF"): lights have radiance `pi * I`, so
/// `kd = Kd` makes the book's `kd cd / pi * ls` NFF's `Kd * colour * I`, and `ks = Ks / pi` makes
/// its highlight `Ks * I * (R.V)^Shine`, times the book's `n . wi`. `Ks` is also the mirror's
/// weight, uncoloured, as in Haines' model; without it the material is matte. No ambient.
/// `T > 0` makes it the book's Transparent with `kt = T` and `ior` NFF's index: the book scales
/// the transmitted ray by `kt / eta^2` at each crossing, so through a closed object (in at
/// `1 / ior^2`, out at `ior^2`) light keeps `T^2`, as Haines' `T` times `T` does.
/// The mirror weight of a `Ks = 0` transmitter under `LoadOptions::spd_rays`: 2^-40, about
/// 1e-12, so the reflected ray is spawned (and counted) while what it returns stays some nine
/// orders of magnitude below one display step.
const SPD_RAY_WEIGHT: f64 = 9.094947017729282e-13;

/// With `spd_rays` a transmitter with `Ks = 0` gets the mirror weight `SPD_RAY_WEIGHT` (see
/// `LoadOptions::spd_rays`).
fn nff_material(color: DVec3, kd: f64, ks: f64, shine: f64, t: f64, ior: f64, spd_rays: bool) -> Material {
    if t > 0.0 {
        let mut m = Material::unlit(MaterialKind::Transparent);
        m.kd = kd;
        m.cd = color;
        m.ks = ks / PI;
        m.cs = DVec3::ONE;
        m.exp = if ks > 0.0 { shine } else { 1.0 };
        m.kr = if ks == 0.0 && spd_rays { SPD_RAY_WEIGHT } else { ks };
        m.cr = DVec3::ONE;
        m.kt = t;
        m.ior = ior;
        return m;
    }
    if ks == 0.0 {
        let mut m = Material::unlit(MaterialKind::Matte);
        m.kd = kd;
        m.cd = color;
        return m;
    }
    let mut m = Material::unlit(MaterialKind::Reflective);
    m.kd = kd;
    m.cd = color;
    m.ks = ks / PI;
    m.cs = DVec3::ONE;
    m.exp = shine;
    m.kr = ks;
    m.cr = DVec3::ONE;
    m
}

//! The TOML scene file as written: every key optional and spanned, so that validation
//! (`scene::load`) can point at the exact line and column of a bad value.
//!
//! Tables are flat structs rather than serde-tagged enums: a tagged enum buffers its content and
//! loses the spans, and a flat struct lets the loader say "a sphere takes no `normal`" instead of
//! a generic "unknown field". `deny_unknown_fields` catches keys no object type knows.

use std::collections::BTreeMap;

use serde::Deserialize;
use toml::Spanned;

pub type S<T> = Option<Spanned<T>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScene {
    pub render: Option<Spanned<RawRender>>,
    pub camera: Option<Spanned<RawCamera>>,
    pub ambient: Option<Spanned<RawAmbient>>,
    #[serde(default)]
    pub lights: Vec<Spanned<RawLight>>,
    #[serde(default)]
    pub materials: BTreeMap<Spanned<String>, Spanned<RawMaterial>>,
    #[serde(default)]
    pub objects: Vec<Spanned<RawObject>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRender {
    pub width: S<i64>,
    pub height: S<i64>,
    pub samples: S<i64>,
    pub sampler: S<String>,
    pub max_depth: S<i64>,
    pub background: S<Vec<f64>>,
    pub tonemap: S<String>,
    /// A number (power law) or the string "srgb".
    pub gamma: S<toml::Value>,
    pub ray_offset: S<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCamera {
    #[serde(rename = "type")]
    pub kind: S<String>,
    pub eye: S<Vec<f64>>,
    pub look_at: S<Vec<f64>>,
    pub up: S<Vec<f64>>,
    pub view_distance: S<f64>,
    pub fov: S<f64>,
    pub zoom: S<f64>,
    pub pixel_size: S<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAmbient {
    pub ls: S<f64>,
    pub color: S<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLight {
    #[serde(rename = "type")]
    pub kind: S<String>,
    pub position: S<Vec<f64>>,
    pub direction: S<Vec<f64>>,
    pub ls: S<f64>,
    pub color: S<Vec<f64>>,
    pub shadows: S<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMaterial {
    #[serde(rename = "type")]
    pub kind: S<String>,
    pub ka: S<f64>,
    pub kd: S<f64>,
    pub cd: S<Vec<f64>>,
    pub ks: S<f64>,
    pub cs: S<Vec<f64>>,
    pub exp: S<f64>,
    pub kr: S<f64>,
    pub cr: S<Vec<f64>>,
    pub ls: S<f64>,
    pub ce: S<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTransform {
    pub translate: S<Vec<f64>>,
    pub rotate_x: S<f64>,
    pub rotate_y: S<f64>,
    pub rotate_z: S<f64>,
    pub scale: S<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawObject {
    #[serde(rename = "type")]
    pub kind: S<String>,
    pub material: S<String>,
    pub shadows: S<bool>,
    pub transform: S<RawTransform>,
    // sphere, disk, sierpinski
    pub center: S<Vec<f64>>,
    // sphere, disk, cylinder
    pub radius: S<f64>,
    // plane
    pub point: S<Vec<f64>>,
    // plane, disk
    pub normal: S<Vec<f64>>,
    // triangle
    pub v0: S<Vec<f64>>,
    pub v1: S<Vec<f64>>,
    pub v2: S<Vec<f64>>,
    pub n0: S<Vec<f64>>,
    pub n1: S<Vec<f64>>,
    pub n2: S<Vec<f64>>,
    // rectangle: corner p0 and edge vectors a, b (the book's Rectangle)
    pub p0: S<Vec<f64>>,
    pub a: S<Vec<f64>>,
    pub b: S<Vec<f64>>,
    // box
    pub min: S<Vec<f64>>,
    pub max: S<Vec<f64>>,
    // cylinder
    pub y0: S<f64>,
    pub y1: S<f64>,
    pub solid: S<bool>,
    // disk, cylinder: tessellation
    pub segments: S<i64>,
    // sierpinski
    pub level: S<i64>,
    pub size: S<f64>,
}

impl RawObject {
    /// Every key that was written, with its name and span, for the "type X takes no Y" check.
    pub fn present_keys(&self) -> Vec<(&'static str, std::ops::Range<usize>)> {
        fn k<T>(out: &mut Vec<(&'static str, std::ops::Range<usize>)>, n: &'static str, v: &S<T>) {
            if let Some(s) = v {
                out.push((n, s.span()));
            }
        }
        let mut out = Vec::new();
        k(&mut out, "shadows", &self.shadows);
        k(&mut out, "transform", &self.transform);
        k(&mut out, "center", &self.center);
        k(&mut out, "radius", &self.radius);
        k(&mut out, "point", &self.point);
        k(&mut out, "normal", &self.normal);
        k(&mut out, "v0", &self.v0);
        k(&mut out, "v1", &self.v1);
        k(&mut out, "v2", &self.v2);
        k(&mut out, "n0", &self.n0);
        k(&mut out, "n1", &self.n1);
        k(&mut out, "n2", &self.n2);
        k(&mut out, "p0", &self.p0);
        k(&mut out, "a", &self.a);
        k(&mut out, "b", &self.b);
        k(&mut out, "min", &self.min);
        k(&mut out, "max", &self.max);
        k(&mut out, "y0", &self.y0);
        k(&mut out, "y1", &self.y1);
        k(&mut out, "solid", &self.solid);
        k(&mut out, "segments", &self.segments);
        k(&mut out, "level", &self.level);
        k(&mut out, "size", &self.size);
        out
    }
}

impl RawMaterial {
    pub fn present_keys(&self) -> Vec<(&'static str, std::ops::Range<usize>)> {
        let mut out = Vec::new();
        let f = [
            ("ka", &self.ka),
            ("kd", &self.kd),
            ("ks", &self.ks),
            ("exp", &self.exp),
            ("kr", &self.kr),
            ("ls", &self.ls),
        ];
        for (n, v) in f {
            if let Some(s) = v {
                out.push((n, s.span()));
            }
        }
        let c = [("cd", &self.cd), ("cs", &self.cs), ("cr", &self.cr), ("ce", &self.ce)];
        for (n, v) in c {
            if let Some(s) = v {
                out.push((n, s.span()));
            }
        }
        out
    }
}

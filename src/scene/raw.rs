//! The TOML scene file as written: every key optional and spanned, so that validation
//! (`scene::load`) can point at the exact line and column of a bad value.
//!
//! Tables are flat structs rather than serde-tagged enums: a tagged enum buffers its content and
//! loses the spans. Which keys an object or material takes depends on its `type`, so those two
//! structs accept any key and the loader checks the keys as written against the one table of
//! valid keys per type (`scene::keys`), which its errors quote. Every other table has one fixed
//! set of keys, and `deny_unknown_fields` rejects the rest.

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
    /// An integer, or the string "auto".
    pub max_depth: S<toml::Value>,
    pub bailout: S<f64>,
    pub background: S<Vec<f64>>,
    pub tonemap: S<String>,
    /// A number (power law) or the string "srgb".
    pub gamma: S<toml::Value>,
    pub ray_offset: S<String>,
    pub precision: S<String>,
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

/// Any key parses; the loader rejects those `scene::keys::MATERIAL_KEYS` does not list for the
/// material's type.
#[derive(Deserialize)]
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
    pub kt: S<f64>,
    pub ior: S<f64>,
    pub eta_in: S<f64>,
    pub eta_out: S<f64>,
    pub cf_in: S<Vec<f64>>,
    pub cf_out: S<Vec<f64>>,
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

/// Any key parses; the loader rejects those `scene::keys::OBJECT_KEYS` does not list for the
/// object's type. One field per key of any type (which type takes which: `scene::keys`).
#[derive(Deserialize)]
pub struct RawObject {
    #[serde(rename = "type")]
    pub kind: S<String>,
    pub material: S<String>,
    pub shadows: S<bool>,
    pub transform: S<RawTransform>,
    pub center: S<Vec<f64>>,
    pub radius: S<f64>,
    pub point: S<Vec<f64>>,
    pub normal: S<Vec<f64>>,
    pub v0: S<Vec<f64>>,
    pub v1: S<Vec<f64>>,
    pub v2: S<Vec<f64>>,
    pub n0: S<Vec<f64>>,
    pub n1: S<Vec<f64>>,
    pub n2: S<Vec<f64>>,
    pub p0: S<Vec<f64>>,
    pub a: S<Vec<f64>>,
    pub b: S<Vec<f64>>,
    pub min: S<Vec<f64>>,
    pub max: S<Vec<f64>>,
    pub y0: S<f64>,
    pub y1: S<f64>,
    pub solid: S<bool>,
    pub segments: S<i64>,
    pub level: S<i64>,
    pub size: S<f64>,
    // Values of any type, so that a wrong one is the validator's error at the field rather than
    // serde's, which names no field.
    pub file: S<toml::Value>,
    pub smooth: S<toml::Value>,
}

//! Ray counts, the way the Standard Procedural Databases count them: a shadow ray is one ray
//! toward one shadow-casting light from a surface facing it, in a scene where some object casts
//! shadows (where none does, nothing could block the ray, so none is cast or counted; every SPD
//! scene has casters, so this agrees with the published tables); a reflected ray is one spawned
//! at a reflective hit below max_depth. Both back ends count the same events, by the same rule
//! (`Scene::has_shadow_casters`; the GPU packs each light's `shadows` flag with it), and
//! tests/parity.rs holds all four counts equal on every scene. The GPU's counters are 64-bit
//! sums (two u32 words with a carry, shaders/render.wgsl), since a tile of 2^20 samples at depth
//! 1000 with several lights passes 2^32 shadow rays.

use serde::Serialize;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RayCounts {
    pub eye: u64,
    pub eye_hits: u64,
    pub reflected: u64,
    pub shadow: u64,
    /// Samples whose radiance came out non-finite (replaced by black before they reach the film).
    pub nonfinite: u64,
}

impl RayCounts {
    pub fn add(&mut self, o: &RayCounts) {
        self.eye += o.eye;
        self.eye_hits += o.eye_hits;
        self.reflected += o.reflected;
        self.shadow += o.shadow;
        self.nonfinite += o.nonfinite;
    }

    /// Every ray cast: eye, reflected and shadow.
    pub fn total(&self) -> u64 {
        self.eye + self.reflected + self.shadow
    }
}

//! Ray counts, the way the Standard Procedural Databases count them: a shadow ray is one ray
//! toward one shadow-casting light from a surface facing it; a reflected ray is one spawned at a
//! reflective hit below max_depth. Both back ends count the same events (the GPU with atomic
//! counters), so their totals can be compared with each other and with the published SPD tables.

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

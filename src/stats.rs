//! Ray counts, the way the Standard Procedural Databases count them: a shadow ray is one ray
//! toward one shadow-casting light from a surface facing it, in a scene where some object casts
//! shadows (where none does, nothing could block the ray, so none is cast or counted; every SPD
//! scene has casters, so this agrees with the published tables); a reflected ray is one spawned
//! at a reflective hit below max_depth. Both back ends count the same events, by the same rule
//! (`Scene::has_shadow_casters`; the GPU packs each light's `shadows` flag with it), and
//! tests/suite/parity.rs holds all four counts equal on every scene. The GPU's counters are 64-bit
//! sums (two u32 words with a carry, shaders/render.wgsl), since a tile of 2^20 samples at depth
//! 1000 with several lights passes 2^32 shadow rays.

use serde::{Deserialize, Serialize};

/// Ray counts of one render (or one pixel, or one tile), by kind, with the bail-out's tallies. Both
/// back ends count by the rules in the module docs; tests/suite/parity.rs holds their four ray counts equal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RayCounts {
    /// Eye (primary) rays: one per sample, `width * height * samples` for a whole render.
    pub eye: u64,
    /// Eye rays that hit an object.
    pub eye_hits: u64,
    /// Reflected rays, each spawned at a reflective hit below `max_depth`.
    pub reflected: u64,
    /// Shadow rays: one per hit and shadow-casting light the surface faces (none in a scene where no
    /// object casts shadows).
    pub shadow: u64,
    /// Samples whose radiance came out non-finite (replaced by black before they reach the film).
    pub nonfinite: u64,
    /// Paths the certified bail-out stopped (`crate::bailout`), each instead of a reflected ray.
    pub bailouts: u64,
    /// For each path the bail-out stopped, the reflections its depth limit still allowed
    /// (`max_depth - depth`): what the rule saved against paths that would have reflected to the
    /// limit, so an upper bound on the reflected rays it saved (`whitted bench --bailout`
    /// measures those against the exact render).
    pub bounces_saved: u64,
    /// The most reflections any one path took (the deepest reflected ray's depth).
    pub deepest: u64,
    /// Paths cut by `max_depth` while they could still add light: at a mirror at the depth
    /// limit, the reflection it would have spawned carries a throughput `T kr cr` that, times
    /// the most one more hit can return (`Bailout::remaining[0]`, R(0)), reaches
    /// `crate::bailout::MIN_LIGHT` in some channel. 0 means no path of the render was stopped by
    /// the depth limit: the image is converged in depth (within `render.bailout` of it where the
    /// bail-out is on), not only exact at that depth.
    pub cut: u64,
    /// Transmitted (refracted) rays, each spawned at a transparent hit below `max_depth` that
    /// does not totally reflect; its reflected sibling, where the material has a mirror part,
    /// counts in `reflected`. The SPD's "refracted rays".
    #[serde(default)]
    pub refracted: u64,
    /// Branches the GPU kernel's stack of pending rays had no room for, so did not trace
    /// (shaders/shade.wgsl `trace_branching`); always 0 on the CPU reference, which recurses.
    #[serde(default)]
    pub dropped: u64,
}

impl RayCounts {
    /// Adds `o`'s counts to these; `deepest` takes the larger of the two.
    pub fn add(&mut self, o: &RayCounts) {
        self.eye += o.eye;
        self.eye_hits += o.eye_hits;
        self.reflected += o.reflected;
        self.shadow += o.shadow;
        self.nonfinite += o.nonfinite;
        self.bailouts += o.bailouts;
        self.bounces_saved += o.bounces_saved;
        self.deepest = self.deepest.max(o.deepest);
        self.cut += o.cut;
        self.refracted += o.refracted;
        self.dropped += o.dropped;
    }

    /// Every ray cast: eye, reflected, refracted and shadow.
    pub fn total(&self) -> u64 {
        self.eye + self.reflected + self.refracted + self.shadow
    }
}

/// Bits of each field of a pixel census: eye hits, reflected rays, shadow rays.
pub const CENSUS_BITS: [u32; 3] = [6, 8, 10];

/// One pixel's ray counts as the kernel packs them into its film texel's alpha (twin:
/// `pixel_census` in shaders/render.wgsl): eye hits, reflected and shadow rays, each modulo
/// 2^`CENSUS_BITS`, below 2^24 so that an f32 holds it exactly.
pub fn pixel_census(c: &RayCounts) -> u32 {
    let [a, b, c_bits] = CENSUS_BITS;
    let field = |v: u64, bits: u32| (v & ((1 << bits) - 1)) as u32;
    field(c.eye_hits, a) | field(c.reflected, b) << a | field(c.shadow, c_bits) << (a + b)
}

/// The counts a census holds (each modulo its field's size; eye and non-finite are not kept).
pub fn census_counts(census: u32) -> RayCounts {
    let [a, b, c] = CENSUS_BITS;
    let field = |shift: u32, bits: u32| ((census >> shift) & ((1 << bits) - 1)) as u64;
    RayCounts { eye_hits: field(0, a), reflected: field(a, b), shadow: field(a + b, c), ..Default::default() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_census_holds_each_count_modulo_its_field() {
        let c = RayCounts { eye: 9, eye_hits: 4, reflected: 200, shadow: 1000, ..Default::default() };
        let packed = pixel_census(&c);
        assert!(packed < 1 << 24, "f32 holds it exactly");
        assert_eq!(census_counts(packed), RayCounts { eye: 0, ..c });
        // One past each field wraps to zero.
        let over = RayCounts { eye_hits: 64, reflected: 256, shadow: 1024, ..c };
        assert_eq!(census_counts(pixel_census(&over)), RayCounts::default());
    }
}

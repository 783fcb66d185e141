//! Which effects a scene calls for. The GPU back end specialises its kernel to exactly this
//! set; `whitted info` prints it.

use super::types::*;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Features {
    pub spheres: bool,
    pub planes: bool,
    pub triangles: bool,
    /// Some triangle carries vertex normals.
    pub smooth_triangles: bool,
    /// Some light casts shadows and some object casts them.
    pub shadows: bool,
    /// Some material in use has a specular highlight (`ks > 0`).
    pub specular: bool,
    /// Some material in use reflects (`kr > 0`, non-black `cr`) and `max_depth > 0`.
    pub reflection: bool,
    pub emission: bool,
    pub directional_lights: bool,
    pub point_lights: bool,
    /// The reflection depth that can change the image: 0 without reflective materials.
    pub effective_depth: u32,
    pub samples: u32,
}

impl Scene {
    /// Whether some object casts shadows. Without one, no shadow ray can be blocked, so neither
    /// back end casts (or counts) any: the rule in `crate::stats`.
    pub fn has_shadow_casters(&self) -> bool {
        self.spheres.iter().any(|s| s.casts_shadows)
            || self.planes.iter().any(|p| p.casts_shadows)
            || self.triangles.iter().any(|t| t.casts_shadows)
    }
}

impl Features {
    pub fn of(scene: &Scene) -> Features {
        let mut used = vec![false; scene.materials.len()];
        let mut mark = |m: u32| used[m as usize] = true;
        scene.spheres.iter().for_each(|s| mark(s.material));
        scene.planes.iter().for_each(|p| mark(p.material));
        scene.triangles.iter().for_each(|t| mark(t.material));
        let in_use = || scene.materials.iter().zip(&used).filter(|(_, u)| **u).map(|(m, _)| m);

        let casters = scene.has_shadow_casters();
        let reflection = scene.render.max_depth > 0 && in_use().any(|m| m.is_reflective());
        Features {
            spheres: !scene.spheres.is_empty(),
            planes: !scene.planes.is_empty(),
            triangles: !scene.triangles.is_empty(),
            smooth_triangles: scene.triangles.iter().any(|t| t.normals.is_some()),
            shadows: casters && scene.lights.iter().any(|l| l.shadows),
            specular: in_use().any(|m| m.kind != MaterialKind::Emissive && m.ks > 0.0),
            reflection,
            emission: in_use().any(|m| m.kind == MaterialKind::Emissive),
            directional_lights: scene.lights.iter().any(|l| matches!(l.kind, LightKind::Directional { .. })),
            point_lights: scene.lights.iter().any(|l| matches!(l.kind, LightKind::Point { .. })),
            effective_depth: if reflection { scene.render.max_depth } else { 0 },
            samples: scene.render.samples,
        }
    }

    /// The names of the effects in use, for `whitted info`.
    pub fn effect_names(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        for (on, name) in [
            (self.spheres, "spheres"),
            (self.planes, "planes"),
            (self.triangles, "triangles"),
            (self.smooth_triangles, "smooth-normals"),
            (self.point_lights, "point-lights"),
            (self.directional_lights, "directional-lights"),
            (self.shadows, "shadows"),
            (self.specular, "specular"),
            (self.reflection, "reflection"),
            (self.emission, "emission"),
            (self.samples > 1, "antialiasing"),
        ] {
            if on {
                v.push(name);
            }
        }
        v
    }
}

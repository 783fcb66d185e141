//! Which effects a scene calls for. The GPU back end specialises its kernel to exactly this
//! set; `whitted info` prints it.

use super::types::*;

/// The most pending rays the GPU kernel's stack holds for a path that splits at transmitting
/// hits (GPU twin: `STACK_SIZE` in shaders/shade.wgsl, the general kernel's size). The kernel
/// follows the brighter branch and pushes the other, so a path of depth D needs at most D
/// entries: a kernel specialised to a scene gets `Features::stack_depth`, `max_depth` entries up
/// to this cap, and only a scene deeper than the cap can overflow it. A branch that finds the
/// stack full is dropped and counted (`RayCounts::dropped`).
pub const STACK_SIZE: u32 = 32;

/// The effects a scene calls for, each on only where it can change the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Features {
    /// The scene has spheres.
    pub spheres: bool,
    /// The scene has planes.
    pub planes: bool,
    /// The scene has triangles.
    pub triangles: bool,
    /// The scene has exact cylinders or disks.
    pub quadrics: bool,
    /// Some triangle carries vertex normals.
    pub smooth_triangles: bool,
    /// Some light casts shadows and some object casts them.
    pub shadows: bool,
    /// Shadows are on and some light casts none: the kernel casts the shadow rays in a loop
    /// over the casting lights alone (`SHADOW_LOOP` in shaders/shade.wgsl).
    pub shadowless_lights: bool,
    /// Some material in use has a specular highlight (`ks > 0`).
    pub specular: bool,
    /// Some material in use reflects (`kr > 0`, non-black `cr`) and `max_depth > 0`.
    pub reflection: bool,
    /// Some material in use reflects, whatever `max_depth`: at depth 0 no reflection is
    /// traced, but the paths the limit cuts at such a mirror are still counted (`rays.cut`).
    pub mirrors: bool,
    /// Some material in use is emissive.
    pub emission: bool,
    /// Some material in use transmits (Transparent, Dielectric): paths split, the kernel keeps a stack of
    /// pending rays (`Scene::has_transmission`), and the bail-out's budget is shared among a
    /// sample's branches.
    pub transmission: bool,
    /// Some Dielectric in use filters by distance (`Material::filters`): each ray it spawns is
    /// scaled by `cf^t` once its hit distance is known.
    pub filters: bool,
    /// The certified bail-out can stop a path: `render.bailout > 0`, reflection is on, and some
    /// path's throughput can fall (`bailout::may_stop_a_path`).
    pub bailout: bool,
    /// The scene has directional lights.
    pub directional_lights: bool,
    /// The scene has point lights.
    pub point_lights: bool,
    /// The reflection depth that can change the image: 0 without reflective materials.
    pub effective_depth: u32,
    /// Samples per pixel.
    pub samples: u32,
}

impl Features {
    /// What `scene` calls for.
    pub fn of(scene: &Scene) -> Features {
        let used = scene.materials_in_use();
        let in_use = || scene.materials.iter().zip(&used).filter(|(_, u)| **u).map(|(m, _)| m);

        let casters = scene.has_shadow_casters();
        let mirrors = in_use().any(|m| m.is_reflective());
        let reflection = scene.render.max_depth > 0 && mirrors;
        Features {
            spheres: !scene.spheres.is_empty(),
            planes: !scene.planes.is_empty(),
            triangles: !scene.triangles.is_empty(),
            quadrics: !scene.quadrics.is_empty(),
            smooth_triangles: scene.triangles.iter().any(|t| t.normals.is_some()),
            shadows: casters && scene.lights.iter().any(|l| l.shadows),
            shadowless_lights: casters
                && scene.lights.iter().any(|l| l.shadows)
                && scene.lights.iter().any(|l| !l.shadows),
            specular: in_use().any(|m| m.kind != MaterialKind::Emissive && m.ks > 0.0),
            reflection,
            mirrors,
            emission: in_use().any(|m| m.kind == MaterialKind::Emissive),
            transmission: scene.has_transmission(),
            filters: in_use().any(|m| m.filters()),
            bailout: (reflection || scene.has_transmission() && scene.render.max_depth > 0)
                && crate::bailout::may_stop_a_path(scene),
            directional_lights: scene.lights.iter().any(|l| matches!(l.kind, LightKind::Directional { .. })),
            point_lights: scene.lights.iter().any(|l| matches!(l.kind, LightKind::Point { .. })),
            effective_depth: if reflection || scene.has_transmission() { scene.render.max_depth } else { 0 },
            samples: scene.render.samples,
        }
    }

    /// The entries of the stack of pending rays a kernel specialised to the scene keeps: 0
    /// without transmission, else `max_depth` (a path of depth D pushes at most D branches) up
    /// to `STACK_SIZE`, and at least 1.
    pub fn stack_depth(&self) -> u32 {
        if self.transmission { self.effective_depth.clamp(1, STACK_SIZE) } else { 0 }
    }

    /// The names of the effects in use, for `whitted info`.
    pub fn effect_names(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        for (on, name) in [
            (self.spheres, "spheres"),
            (self.planes, "planes"),
            (self.triangles, "triangles"),
            (self.quadrics, "quadrics"),
            (self.smooth_triangles, "smooth-normals"),
            (self.point_lights, "point-lights"),
            (self.directional_lights, "directional-lights"),
            (self.shadows, "shadows"),
            (self.specular, "specular"),
            (self.reflection, "reflection"),
            (self.emission, "emission"),
            (self.transmission, "refraction"),
            (self.filters, "filters"),
            (self.bailout, "bail-out"),
            (self.samples > 1, "antialiasing"),
        ] {
            if on {
                v.push(name);
            }
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;

    /// One matte plane seen by a 1-sample camera at depth 0, with no lights: only `planes` is on.
    fn base() -> Scene {
        let text = "[render]\nmax_depth = 0\n[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n\
                    [materials.m]\ntype = \"matte\"\n\
                    [[objects]]\ntype = \"plane\"\npoint = [0, -1, 0]\nnormal = [0, 1, 0]\nmaterial = \"m\"\n";
        crate::scene::load_str(text, std::path::Path::new("base.toml")).unwrap()
    }

    fn names(s: &Scene) -> Vec<&'static str> {
        Features::of(s).effect_names()
    }

    /// The effects `changed` has that `from` lacks, and those it lacks that `from` has.
    fn difference(from: &Scene, changed: &Scene) -> (Vec<&'static str>, Vec<&'static str>) {
        let (a, b) = (names(from), names(changed));
        (b.iter().filter(|n| !a.contains(n)).copied().collect(), a.iter().filter(|n| !b.contains(n)).copied().collect())
    }

    fn point_light(shadows: bool) -> Light {
        Light { kind: LightKind::Point { position: DVec3::new(0.0, 5.0, 0.0) }, radiance: DVec3::ONE, shadows }
    }

    fn triangle(normals: Option<[DVec3; 3]>) -> Triangle {
        Triangle { v: [DVec3::ZERO, DVec3::X, DVec3::Y], normals, material: 0, casts_shadows: true }
    }

    #[test]
    fn the_base_scene_has_planes_only() {
        assert_eq!(names(&base()), ["planes"]);
    }

    /// Each effect, from a scene that lacks it, turned on by one change that turns on nothing
    /// else; and for the effects with a subtle "off", the scene that looks as if it had them.
    #[test]
    fn each_effect_turns_on_alone() {
        type Change = fn(&mut Scene);
        let with_flat_triangle: Change = |s| s.triangles.push(triangle(None));
        let with_light: Change = |s| s.lights.push(point_light(false));
        let cases: [(&str, Change, Change); 11] = [
            (
                "spheres",
                |_| {},
                |s| s.spheres.push(Sphere { center: DVec3::ZERO, radius: 1.0, material: 0, casts_shadows: true }),
            ),
            ("triangles", |_| {}, with_flat_triangle),
            ("smooth-normals", with_flat_triangle, |s| s.triangles[0].normals = Some([DVec3::Z; 3])),
            ("point-lights", |_| {}, with_light),
            (
                "directional-lights",
                |_| {},
                |s| {
                    s.lights.push(Light {
                        kind: LightKind::Directional { direction: DVec3::Y },
                        radiance: DVec3::ONE,
                        shadows: false,
                    })
                },
            ),
            ("shadows", with_light, |s| s.lights[0].shadows = true),
            (
                "specular",
                |_| {},
                |s| s.materials[0] = Material { kind: MaterialKind::Phong, ks: 0.5, exp: 10.0, ..s.materials[0] },
            ),
            (
                "reflection",
                |s| s.render.max_depth = 3,
                |s| {
                    s.materials[0] =
                        Material { kind: MaterialKind::Reflective, kr: 0.5, cr: DVec3::ONE, ..s.materials[0] }
                },
            ),
            (
                "emission",
                |_| {},
                |s| s.materials[0] = Material { emission: DVec3::ONE, ..Material::unlit(MaterialKind::Emissive) },
            ),
            ("antialiasing", |_| {}, |s| s.render.samples = 4),
            (
                "bail-out",
                |s| {
                    s.render.max_depth = 3;
                    s.materials[0] =
                        Material { kind: MaterialKind::Reflective, kr: 0.5, cr: DVec3::ONE, ..s.materials[0] };
                },
                |s| s.render.bailout = 0.01,
            ),
        ];
        for (effect, prepare, turn_on) in cases {
            let mut off = base();
            prepare(&mut off);
            assert!(!names(&off).contains(&effect), "{effect} is on before the change");
            let mut on = off.clone();
            turn_on(&mut on);
            assert_eq!(difference(&off, &on), (vec![effect], vec![]), "{effect}");
        }
    }

    #[test]
    fn shadows_need_a_light_that_casts_them_and_an_object_that_does() {
        let mut s = base();
        s.lights.push(point_light(true));
        assert!(Features::of(&s).shadows);
        s.planes[0].casts_shadows = false;
        assert!(!Features::of(&s).shadows, "a shadow-casting light but no object that casts");
        assert!(!s.has_shadow_casters());
    }

    /// The separate shadow-ray loop (`SHADOW_LOOP`) is for lights that cast shadows beside
    /// lights that cast none, and only where shadows are on at all.
    #[test]
    fn shadowless_lights_need_a_casting_light_beside_them() {
        let mut s = base();
        s.lights.push(point_light(true));
        s.lights.push(point_light(true));
        assert!(Features::of(&s).shadows && !Features::of(&s).shadowless_lights, "every light casts");
        s.lights[1].shadows = false;
        assert!(Features::of(&s).shadowless_lights);
        s.planes[0].casts_shadows = false;
        assert!(!Features::of(&s).shadowless_lights, "no object casts: shadows are off");
        s.planes[0].casts_shadows = true;
        s.lights[0].shadows = false;
        assert!(!Features::of(&s).shadowless_lights, "no light casts");
    }

    #[test]
    fn reflection_needs_depth_and_a_material_in_use() {
        let mut s = base();
        s.render.max_depth = 4;
        s.materials.push(Material { kr: 0.8, cr: DVec3::ONE, ..Material::unlit(MaterialKind::Reflective) });
        let f = Features::of(&s);
        assert!(!f.reflection && f.effective_depth == 0, "a reflective material that no object uses");
        s.planes[0].material = 1;
        assert!(Features::of(&s).reflection);
        assert_eq!(Features::of(&s).effective_depth, 4);
        s.render.max_depth = 0;
        assert!(!Features::of(&s).reflection, "max_depth = 0 with mirrors");
        // A black mirror reflects nothing.
        s.render.max_depth = 4;
        s.materials[1].cr = DVec3::ZERO;
        assert!(!Features::of(&s).reflection, "cr = 0");
    }

    #[test]
    fn bail_out_needs_a_threshold_and_a_path_that_reflects() {
        let mut s = base();
        s.render.bailout = 0.01;
        assert!(!Features::of(&s).bailout, "nothing reflects, so no path can be stopped");
        s.materials[0] = Material { kind: MaterialKind::Reflective, kr: 0.5, cr: DVec3::ONE, ..s.materials[0] };
        assert!(!Features::of(&s).bailout, "max_depth = 0");
        s.render.max_depth = 2;
        assert!(Features::of(&s).bailout);
        s.render.bailout = 0.0;
        assert!(!Features::of(&s).bailout, "a threshold of 0 is the exact render");
        s.render.bailout = 0.01;
        s.materials[0].kr = 1.0;
        s.lights.push(point_light(false));
        assert!(!Features::of(&s).bailout, "a lossless mirror never loses throughput");
    }

    #[test]
    fn an_emissive_only_scene_needs_no_lighting() {
        let mut s = base();
        s.materials[0] = Material { emission: DVec3::ONE, ..Material::unlit(MaterialKind::Emissive) };
        assert_eq!(names(&s), ["planes", "emission"]);
        // An emissive material has no highlight even if its ks were set.
        s.materials[0].ks = 1.0;
        assert!(!Features::of(&s).specular);
    }
}

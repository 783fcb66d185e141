//! Why each effect the kernel knows is on or off for a scene: the words behind `Features`, for
//! `whitted render --explain` and `whitted info`. Each reason is taken from the scene itself
//! (which lights, objects and materials), so a user can see what to change to turn an effect off.

use serde::Serialize;

use super::features::Features;
use super::types::*;

/// One effect, on or off, and why.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Effect {
    /// The effect, as `Features` names it.
    pub name: &'static str,
    /// Whether the kernel simulates it for this scene.
    pub on: bool,
    /// Why, in a sentence that names the scene's keys.
    pub reason: String,
    /// The kernel's override constant for it (shaders/scene.wgsl, shade.wgsl, render.wgsl),
    /// or `None` for what the kernel handles either way (the kinds of light).
    pub constant: Option<&'static str>,
}

/// The override constant that turns each effect off in a specialised kernel.
fn constant_of(name: &str) -> Option<&'static str> {
    Some(match name {
        "spheres" => "HAS_SPHERES",
        "planes" => "HAS_PLANES",
        "triangles" => "HAS_TRIANGLES",
        "quadrics" => "HAS_QUADRICS",
        "smooth-normals" => "HAS_SMOOTH",
        "shadows" => "HAS_SHADOWS",
        "specular" => "HAS_SPECULAR",
        "reflection" => "HAS_REFLECTION",
        "emission" => "HAS_EMISSION",
        "refraction" => "HAS_TRANSMISSION",
        "filters" => "HAS_FILTERS",
        "bail-out" => "HAS_BAILOUT",
        // Off means one sample: ONE_SAMPLE on.
        "antialiasing" => "ONE_SAMPLE",
        _ => return None,
    })
}

/// "0", "0 and 3", "0, 2 and 5", or the count when there are more than `MAX_LISTED`.
fn list(indices: &[usize]) -> String {
    const MAX_LISTED: usize = 6;
    match indices {
        [] => String::new(),
        [a] => a.to_string(),
        _ if indices.len() > MAX_LISTED => format!("{} of them", indices.len()),
        [rest @ .., last] => {
            format!("{} and {last}", rest.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(", "))
        }
    }
}

/// "material 0" or "materials 0 and 3".
fn named(noun: &str, indices: &[usize]) -> String {
    format!("{noun}{} {}", if indices.len() == 1 { "" } else { "s" }, list(indices))
}

/// `one` for a single index, `many` for several.
fn agree(indices: &[usize], one: &'static str, many: &'static str) -> &'static str {
    if indices.len() == 1 { one } else { many }
}

/// "casts" for one subject, "cast" for several.
fn verb(n: usize) -> &'static str {
    if n == 1 { "casts" } else { "cast" }
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// Every effect `Features` decides, in the order `whitted info` prints them, with its reason.
pub fn explain(scene: &Scene) -> Vec<Effect> {
    let f = Features::of(scene);
    let used = scene.materials_in_use();
    let in_use = |pred: &dyn Fn(&Material) -> bool| -> Vec<usize> {
        scene.materials.iter().enumerate().filter(|(i, m)| used[*i] && pred(m)).map(|(i, _)| i).collect()
    };
    let unused = |pred: &dyn Fn(&Material) -> bool| -> Vec<usize> {
        scene.materials.iter().enumerate().filter(|(i, m)| !used[*i] && pred(m)).map(|(i, _)| i).collect()
    };
    let count =
        |n: usize, what: &str| if n == 0 { format!("no {what}") } else { plural(n, &what[..what.len() - 1], what) };
    let mut v = Vec::new();
    let mut push = |name, on, reason: String| v.push(Effect { name, on, reason, constant: constant_of(name) });

    push("spheres", f.spheres, count(scene.spheres.len(), "spheres"));
    push("planes", f.planes, count(scene.planes.len(), "planes"));
    push("triangles", f.triangles, count(scene.triangles.len(), "triangles"));
    push("quadrics", f.quadrics, count(scene.quadrics.len(), "quadrics"));
    let smooth = scene.triangles.iter().filter(|t| t.normals.is_some()).count();
    push(
        "smooth-normals",
        f.smooth_triangles,
        if smooth == 0 {
            "no triangle has vertex normals".into()
        } else {
            format!("{smooth} triangles have vertex normals")
        },
    );
    let point: Vec<usize> =
        (0..scene.lights.len()).filter(|&i| matches!(scene.lights[i].kind, LightKind::Point { .. })).collect();
    let directional: Vec<usize> =
        (0..scene.lights.len()).filter(|&i| matches!(scene.lights[i].kind, LightKind::Directional { .. })).collect();
    push(
        "point-lights",
        f.point_lights,
        if point.is_empty() { "no point light".into() } else { named("light", &point) },
    );
    push(
        "directional-lights",
        f.directional_lights,
        if directional.is_empty() { "no directional light".into() } else { named("light", &directional) },
    );

    let shadowing: Vec<usize> = (0..scene.lights.len()).filter(|&i| scene.lights[i].shadows).collect();
    let casters = scene.spheres.iter().filter(|s| s.casts_shadows).count()
        + scene.planes.iter().filter(|p| p.casts_shadows).count()
        + scene.quadrics.iter().filter(|q| q.casts_shadows).count()
        + scene.triangles.iter().filter(|t| t.casts_shadows).count();
    let lights_word = |l: &[usize]| named("light", l);
    push(
        "shadows",
        f.shadows,
        match (shadowing.is_empty(), casters) {
            (true, _) => "no light casts shadows (a light's `shadows` defaults to false)".into(),
            (false, 0) => format!("{} {} shadows, but no object does", lights_word(&shadowing), verb(shadowing.len())),
            (false, n) => format!(
                "{} {} shadows and {} {} them",
                lights_word(&shadowing),
                verb(shadowing.len()),
                plural(n, "object", "objects"),
                verb(n)
            ),
        },
    );

    let specular = in_use(&|m| m.kind != MaterialKind::Emissive && m.ks > 0.0);
    push(
        "specular",
        f.specular,
        if specular.is_empty() {
            "no material in use has ks > 0".into()
        } else {
            format!("{} in use {} ks > 0", named("material", &specular), agree(&specular, "has", "have"))
        },
    );

    let reflective = in_use(&|m| m.is_reflective());
    let idle = unused(&|m| m.is_reflective());
    let idle_note = if idle.is_empty() {
        String::new()
    } else {
        format!(
            " ({} {} but no object uses {})",
            named("material", &idle),
            agree(&idle, "reflects", "reflect"),
            agree(&idle, "it", "them")
        )
    };
    push(
        "reflection",
        f.reflection,
        if f.reflection {
            let what = named("material", &reflective);
            let auto = if scene.render.depth_auto { " (auto, with the bail-out)" } else { "" };
            format!(
                "to depth {}{auto}: {what} {}{idle_note}",
                scene.render.max_depth,
                agree(&reflective, "reflects", "reflect")
            )
        } else if !reflective.is_empty() {
            format!(
                "max_depth = 0, although {} {}",
                named("material", &reflective),
                agree(&reflective, "reflects", "reflect")
            )
        } else {
            let glass = if f.transmission {
                "; transparent and dielectric ones reflect by their own rule (refraction, below)"
            } else {
                ""
            };
            format!("no mirror material in use reflects (kr > 0 and cr not black){idle_note}{glass}")
        },
    );

    let emissive = in_use(&|m| m.kind == MaterialKind::Emissive);
    push(
        "emission",
        f.emission,
        if emissive.is_empty() {
            "no material in use is emissive".into()
        } else {
            format!("{} {} emissive", named("material", &emissive), agree(&emissive, "is", "are"))
        },
    );
    let transparent = in_use(&|m| m.transmits());
    push(
        "refraction",
        f.transmission,
        if transparent.is_empty() {
            "no material in use is transparent or dielectric".into()
        } else {
            format!(
                "{} {} transparent or dielectric, to depth {}: the kernel follows the brighter branch at each such hit and keeps the other on a stack of {} pending rays, max_depth up to {}: a path pushes at most one per bounce{}",
                named("material", &transparent),
                agree(&transparent, "is", "are"),
                scene.render.max_depth,
                f.stack_depth(),
                super::features::STACK_SIZE,
                if scene.render.max_depth > super::features::STACK_SIZE {
                    " (deeper than the stack: a branch that finds it full is dropped and counted as rays.dropped)"
                } else {
                    ", so none is dropped"
                }
            )
        },
    );
    let filtering = in_use(&|m| m.filters());
    push(
        "filters",
        f.filters,
        if filtering.is_empty() {
            "no dielectric in use has a filter colour below white (cf_in, cf_out)".into()
        } else {
            format!(
                "{} {} a dielectric with a filter colour below white: each ray it spawns is scaled by cf^t over the distance t to its next hit",
                named("material", &filtering),
                agree(&filtering, "is", "are")
            )
        },
    );
    let r = &scene.render;
    let auto = if r.depth_auto { " (max_depth = \"auto\")" } else { "" };
    push(
        "bail-out",
        f.bailout,
        if f.transmission && f.bailout {
            format!(
                "paths split at transparent or dielectric hits, and the branches of one sample share a budget of {}: a branch is not traced where the most it could add fits in what the sample's skipped branches left of it, so a sample's whole tree skips less than {} radiance",
                r.bailout, r.bailout
            )
        } else if f.bailout {
            let b = crate::bailout::Bailout::of(scene);
            let stop = match b.latest_stop(scene) {
                Some(d) => format!("every path stops by bounce {d} at the latest"),
                None => format!(
                    "a path can still reach depth {}: some material in use reflects too much (kr cr near 1) for the rule to stop it",
                    r.max_depth
                ),
            };
            format!("a path stops where its remaining bounces could add less than {} radiance{auto}; {stop}", r.bailout)
        } else if r.bailout > 0.0 && f.reflection {
            format!(
                "render.bailout = {}, but every mirror in use reflects fully (kr cr = 1), so no path's throughput falls",
                r.bailout
            )
        } else if r.bailout > 0.0 {
            format!("render.bailout = {}, but no path reflects", r.bailout)
        } else {
            "render.bailout = 0: every path reflects until max_depth (the exact render)".into()
        },
    );
    push(
        "antialiasing",
        r.samples > 1,
        if r.samples > 1 {
            format!("{} samples per pixel, {} sampler", r.samples, r.sampler)
        } else {
            "1 sample per pixel, at its centre".into()
        },
    );
    v
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;

    fn base() -> Scene {
        let text = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n\
                    [materials.m]\ntype = \"matte\"\n\
                    [[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n";
        crate::scene::load_str(text, std::path::Path::new("t.toml")).unwrap()
    }

    fn effect<'a>(e: &'a [Effect], name: &str) -> &'a Effect {
        e.iter().find(|x| x.name == name).unwrap()
    }

    #[test]
    fn every_feature_is_explained_and_agrees_with_features() {
        let s = base();
        let e = explain(&s);
        let f = Features::of(&s);
        let names: Vec<&str> = e.iter().filter(|x| x.on).map(|x| x.name).collect();
        assert_eq!(names, f.effect_names());
        assert!(e.iter().all(|x| !x.reason.is_empty()));
        // Every constant named is one the host sets on a specialised kernel.
        let set = crate::gpu::shader::constants(
            Some(&f),
            s.render.ray_offset,
            [1; 6],
            true,
            crate::gpu::shader::InBvh::default(),
            &crate::gpu::Tuning::for_adapter(wgpu::DeviceType::Cpu),
        );
        for c in e.iter().filter_map(|x| x.constant) {
            assert!(set.iter().any(|(n, _)| *n == c), "{c} is not a kernel constant");
        }
    }

    #[test]
    fn shadows_name_the_lights_and_the_casters() {
        let mut s = base();
        s.lights.push(Light {
            kind: LightKind::Point { position: DVec3::Y * 5.0 },
            radiance: DVec3::ONE,
            shadows: true,
        });
        let e = explain(&s);
        assert!(effect(&e, "shadows").on);
        assert_eq!(effect(&e, "shadows").reason, "light 0 casts shadows and 1 object casts them");
        s.spheres[0].casts_shadows = false;
        let e = explain(&s);
        assert!(!effect(&e, "shadows").on);
        assert_eq!(effect(&e, "shadows").reason, "light 0 casts shadows, but no object does");
    }

    #[test]
    fn an_unused_reflective_material_is_named_and_leaves_reflection_off() {
        let mut s = base();
        s.render.max_depth = 4;
        s.materials.push(Material { kr: 0.5, cr: DVec3::ONE, ..Material::unlit(MaterialKind::Reflective) });
        let e = explain(&s);
        let r = effect(&e, "reflection");
        assert!(!r.on);
        assert!(r.reason.contains("material 1 reflects but no object uses it"), "{}", r.reason);
        s.spheres[0].material = 1;
        let e = explain(&s);
        assert!(effect(&e, "reflection").on);
        assert_eq!(effect(&e, "reflection").reason, "to depth 4: material 1 reflects");
        s.render.max_depth = 0;
        assert!(effect(&explain(&s), "reflection").reason.starts_with("max_depth = 0"));
    }

    #[test]
    fn the_bail_out_says_where_paths_stop_or_that_they_may_not() {
        let mut s = base();
        s.render.max_depth = 100;
        s.render.bailout = 0.01;
        s.materials.push(Material { kr: 0.5, cr: DVec3::ONE, ..Material::unlit(MaterialKind::Reflective) });
        assert_eq!(effect(&explain(&s), "bail-out").reason, "render.bailout = 0.01, but no path reflects");
        s.spheres[0].material = 1;
        s.ambient = DVec3::ONE;
        s.materials[1].ka = 1.0;
        s.materials[1].cd = DVec3::ONE;
        let e = explain(&s);
        let b = effect(&e, "bail-out");
        assert!(b.on);
        // One hit returns at most 1 (ambient), a ray at most 2, so at the hit at depth d the
        // reflected ray adds at most 0.5^(d + 1) * 2, below 0.01 from d = 7: no ray is deeper.
        assert!(b.reason.ends_with("every path stops by bounce 7 at the latest"), "{}", b.reason);
        s.materials[1].kr = 0.999;
        assert!(effect(&explain(&s), "bail-out").reason.contains("can still reach depth 100"));
        s.materials[1].kr = 1.0;
        let b = effect(&explain(&s), "bail-out").clone();
        assert!(!b.on && b.reason.contains("reflects fully"), "{}", b.reason);
    }
}

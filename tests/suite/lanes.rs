//! The lane-counting kernel (src/gpu/lanes.rs, shaders/lanes.wgsl, `whitted bench --lanes`):
//! closed forms of what it counts, identities with the kernel's own ray counters, images the
//! uninstrumented kernel's bit for bit, and a hook switched off counting nothing.
//!
//! The closed forms assume what lavapipe does: a subgroup is 8 consecutive invocations of the
//! 8x8 workgroup, one row of 8 pixel columns, which renders its rows one after the other. A
//! subgroup of a multiple of 8 such invocations (up to the workgroup's 64) gives the same
//! fractions in these scenes, since each of its rows of 8 is alike; the turns scale with 8 / its
//! size.

use glam::DVec3;
use whitted::gpu::lanes::{LaneCounts, Loop, LoopCounts, Loops};
use whitted::gpu::{GpuContext, Renderer, Tuning};
use whitted::scene::{Projection, Scene};

use crate::common::{self, Reason, camera, matte, mirror, plane, point_light, rectangle, scene, skip};

static CONTEXT: std::sync::OnceLock<Option<std::sync::Arc<GpuContext>>> = std::sync::OnceLock::new();

/// A device opened with subgroup operations (its own: the shared one is opened without them, as
/// every render's is), or `None` and a skip where there is none.
fn context() -> Option<std::sync::Arc<GpuContext>> {
    common::gpu()?;
    let ctx = CONTEXT
        .get_or_init(|| {
            let ctx = GpuContext::with_subgroups().expect("the adapter the shared renderer opened");
            ctx.subgroups.then(|| std::sync::Arc::new(ctx))
        })
        .clone();
    if ctx.is_none() {
        skip(Reason::NoSubgroups, "the lane counts", "the adapter has no subgroup operations");
    }
    ctx
}

/// A renderer on the subgroup device with `tuning` changed by `tune`, counting `loops`.
fn counting(loops: Loops, tune: impl FnOnce(&mut Tuning)) -> Option<Renderer> {
    let ctx = context()?;
    let mut t = Tuning::for_adapter(ctx.device_type);
    tune(&mut t);
    Some(Renderer::with_tuning(ctx, t).with_lane_stats(loops))
}

/// `s` rendered by `r`, and what it counted.
fn lanes(r: &Renderer, s: &Scene) -> (whitted::Frame, LaneCounts) {
    let f = common::on(r, s).unwrap_or_else(|e| panic!("{e}"));
    let lanes = common::gpu_stats(&f).lanes.clone().expect("a counting renderer reports lanes");
    (f, lanes)
}

fn counts(turns: u64, active: u64, slots: u64) -> LoopCounts {
    LoopCounts { turns, active, slots }
}

/// An orthographic view of the plane z = 0, 16 x 16 pixels 0.1 apart, whose pixel columns have
/// their centres at x = (i - 7.5) / 10.
fn view() -> Scene {
    let cam = camera(Projection::Orthographic, DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, DVec3::Y, 0.1);
    let mut s = scene(16, 16, cam);
    s.render.max_depth = 4;
    s
}

/// Every pixel sees a matte plane lit by one point light with shadows and nothing to cast
/// them: each lane takes one turn of the bounce loop and one of the light loop, and casts one
/// shadow ray, so every loop is 100% active, with one turn per row of 8 pixels.
#[test]
fn every_lane_alike_is_every_lane_active() {
    let Some(r) = counting(Loops::ALL, |_| {}) else { return };
    let mut s = view();
    let m = s.add_material(matte(0.1, 0.8, DVec3::ONE));
    s.planes.push(plane(DVec3::ZERO, DVec3::Z, m));
    s.lights.push(point_light(DVec3::new(0.0, 0.0, 5.0), DVec3::ONE, true));
    let (f, l) = lanes(&r, &s);
    assert_eq!(f.stats.counts.shadow, 256, "precondition: every pixel casts a shadow ray");
    let lanes = l.subgroup as u64;
    assert!(lanes.is_multiple_of(8) && lanes <= 64, "a subgroup of {lanes} (lavapipe's is 8)");
    for lp in [Loop::Bounce, Loop::Lights, Loop::ShadowRays] {
        assert_eq!(l.get(lp), counts(256 / lanes, 256, 256), "{lp:?}");
    }
    // The plane is in registers: no walk, and no transmission.
    for lp in [Loop::Branching, Loop::Walk, Loop::WalkCalls, Loop::ShadowWalk, Loop::Leaf] {
        assert_eq!(l.get(lp), LoopCounts::default(), "{lp:?}");
    }
    // Every invocation of the dispatch flushed once, whole subgroups of 8 (those whose rows
    // lie below the image too: a workgroup covers 8 columns and 8 x rows-per-invocation rows).
    let (wx, wy) = r.tuning().workgroup;
    let (px, py) = r.tuning().workgroup_pixels();
    let workgroups = 16u32.div_ceil(px) * 16u32.div_ceil(py);
    assert_eq!(l.subgroups * lanes, (workgroups * wx * wy) as u64);
}

/// A mirror facing the camera where x < -0.4 (pixel columns 0-3 of each 16), sky elsewhere: a lane
/// of columns 0-3 turns twice in the bounce loop (the mirror, then the sky its reflection goes
/// to), any other once. Per image row, the subgroup of columns 0-7 takes 2 turns with 4 x 2 +
/// 4 x 1 = 12 of its 16 lane-slots active, that of columns 8-15 one turn with 8 of 8: 20 of 24,
/// 5/6 in all, 3 turns per row. Negative control: with the bounce hook switched off the bounce
/// loop counts nothing and the image is the same.
#[test]
fn a_mirror_on_half_of_each_subgroup_leaves_a_sixth_of_the_lanes_idle() {
    let Some(r) = counting(Loops::ALL, |_| {}) else { return };
    let mut s = view();
    let m = s.add_material(mirror(1.0, DVec3::ONE));
    s.triangles.extend(rectangle(DVec3::new(-2.0, -2.0, 0.0), DVec3::new(1.6, 0.0, 0.0), DVec3::new(0.0, 4.0, 0.0), m));
    let (f, l) = lanes(&r, &s);
    // Precondition: exactly columns 0-3 reflect, once (the census' reflected field).
    for (i, c) in f.census.iter().enumerate() {
        let reflected = (c >> 6) & 255;
        assert_eq!(reflected, u32::from(i % 16 < 4), "pixel {i}");
    }
    let bounce = l.get(Loop::Bounce);
    let rows_per_subgroup = l.subgroup as u64 / 8;
    assert_eq!(bounce, counts(16 * 3 / rows_per_subgroup, 16 * 20, 16 * 24));
    assert_eq!(bounce.activity(), Some(5.0 / 6.0));
    // No light: the light loop never turns.
    assert_eq!(l.get(Loop::Lights), LoopCounts::default());

    let Some(off) = counting(Loops::ALL.without(Loop::Bounce), |_| {}) else { return };
    let (g, m) = lanes(&off, &s);
    assert_eq!(m.get(Loop::Bounce), LoopCounts::default(), "the switched-off hook counted");
    assert_eq!(m.subgroups, l.subgroups);
    assert!(g.film.pixels == f.film.pixels);
}

/// A scene through the BVH (register copies off): an icosphere over a floor of two triangles, a
/// point light with shadows, mirrors. Each lane-turn of the bounce loop traces one ray and calls
/// the walk once, and each lane in the shadow-ray block casts one ray through the any-hit walk
/// (only triangles occlude), so the counts match the kernel's own ray counters exactly. The
/// instrumented kernel's image and counters are the plain kernel's, for both kernels.
#[test]
fn lane_counts_agree_with_the_ray_counters_and_leave_the_image_alone() {
    let no_registers = |t: &mut Tuning| t.register_copies = false;
    let Some(r) = counting(Loops::ALL, no_registers) else { return };
    let mut rng = common::Rng(26);
    let cam =
        camera(Projection::Pinhole { view_distance: 2.0 }, DVec3::new(0.0, 1.0, 4.0), DVec3::ZERO, DVec3::Y, 0.05);
    let mut s = scene(32, 24, cam);
    s.render.max_depth = 3;
    s.render.background = DVec3::new(0.2, 0.3, 0.5);
    let shiny = s.add_material(common::reflective(matte(0.1, 0.6, DVec3::ONE), 0.5, DVec3::ONE));
    let floor = s.add_material(common::reflective(matte(0.1, 0.8, DVec3::splat(0.5)), 0.3, DVec3::ONE));
    let (verts, faces) = common::jittered_icosphere(1, &mut rng);
    s.triangles.extend(common::mesh_triangles(&verts, &faces, shiny));
    s.triangles.extend(rectangle(
        DVec3::new(-3.0, -1.0, 3.0),
        DVec3::new(6.0, 0.0, 0.0),
        DVec3::new(0.0, 0.0, -6.0),
        floor,
    ));
    s.lights.push(point_light(DVec3::new(2.0, 4.0, 3.0), DVec3::ONE, true));
    let plain = Renderer::with_tuning(context().unwrap(), *r.tuning());
    for kernel in [whitted::Kernel::Specialised, whitted::Kernel::General] {
        let f = common::on_with(&r, &s, kernel).unwrap();
        let g = common::on_with(&plain, &s, kernel).unwrap();
        let l = common::gpu_stats(&f).lanes.clone().unwrap();
        assert!(common::gpu_stats(&g).lanes.is_none());
        let c = f.stats.counts;
        assert!(f.film.pixels == g.film.pixels && f.census == g.census, "{kernel:?}: the image changed");
        assert_eq!(format!("{c:?}"), format!("{:?}", g.stats.counts), "{kernel:?}");
        assert!(matches!(common::gpu_stats(&f).variant.triangles, whitted::gpu::TrianglePath::Bvh { .. }));
        let bounce = l.get(Loop::Bounce);
        assert_eq!(bounce.active, c.eye + c.reflected, "{kernel:?}: a lane-turn per ray");
        assert!(c.reflected > 0 && bounce.active < bounce.slots, "{kernel:?}: precondition, paths of several lengths");
        assert_eq!(l.get(Loop::WalkCalls), bounce, "{kernel:?}: a walk per bounce");
        let rays = l.get(Loop::ShadowRays);
        assert_eq!(rays.active, c.shadow, "{kernel:?}");
        assert_eq!(l.get(Loop::ShadowCalls), rays, "{kernel:?}: a walk per shadow ray");
        // One light: a lane turns the light loop once per hit, so at most once per bounce turn
        // and at least once per eye hit.
        let lights = l.get(Loop::Lights).active;
        assert!(lights <= bounce.active && lights >= c.eye_hits, "{kernel:?}: {lights} light turns");
        // Every call walks the root at least: the walk turns at least as often as it is called,
        // and a turn with leaves runs the leaf loop.
        for (calls, walk, leaf) in
            [(Loop::WalkCalls, Loop::Walk, Loop::Leaf), (Loop::ShadowCalls, Loop::ShadowWalk, Loop::ShadowLeaf)]
        {
            let (calls, walk, leaf) = (l.get(calls), l.get(walk), l.get(leaf));
            assert!(walk.turns >= calls.turns && walk.active >= calls.active, "{kernel:?}");
            assert!(leaf.turns > 0 && leaf.active <= leaf.slots, "{kernel:?}");
        }
    }
}

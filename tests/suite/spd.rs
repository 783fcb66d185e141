//! Ray statistics of the Standard Procedural Databases (issue 12 item 4), at the size-1 files in
//! tests/data/spd/ and 64x64, 1 sample, depth 4 (SPD's tree depth 5): the counts of eye rays
//! that hit, reflected rays and shadow rays, on both back ends, against the numbers below.
//!
//! Where the numbers come from: the f64 CPU reference's counts at these settings (it tests
//! every primitive for every ray, so it shares no acceleration code with the kernel), checked
//! by reasoning where a count can be reasoned out: tetra-1 and tree-1 have no material with
//! Ks > 0, so no reflected rays; balls-1 and rings-1 fill the frame with their floor, so every
//! eye ray hits; gears-1 and mount-1 have transmitting materials, which whitted renders opaque,
//! so their counts are whitted's, not the SPD's. The full-size scenes at 513x513 against the
//! published table are in docs/spd.md (`python3 benches/spd.py`).

use crate::common;

use std::path::Path;

use whitted::scene::Scene;

/// (file, eye rays that hit, reflected rays, shadow rays) at 64x64, depth 4.
const EXPECTED: [(&str, u64, u64, u64, u64); 7] = [
    ("balls-1", 4096, 1152, 12932, 0),
    // gears and mount transmit (NFF's T > 0): their refracted rays, and the reflected and shadow
    // rays those spawn, are counted since refraction is rendered (the counts before were
    // gears 2183 reflected and 18365 shadow, mount 1428 and 2470).
    ("gears-1", 3724, 3619, 33059, 4762),
    ("mount-1", 2608, 5616, 6797, 5616),
    // rings' cones are cylinders, traced exactly since they are quadrics (the tessellated ones
    // gave 771 reflected and 12767 shadow rays).
    ("rings-1", 4096, 768, 12745, 0),
    ("teapot-1", 2417, 3432, 6250, 0),
    ("tetra-1", 1190, 0, 1190, 0),
    ("tree-1", 2432, 0, 16616, 0),
];

/// How far the f32 kernel's counts may lie from the f64 reference's: a ray that grazes an edge
/// or a silhouette can go either way in f32 (and take its reflected and shadow rays with it).
const GPU_REL_TOL: f64 = 0.01;

fn scene(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/spd").join(format!("{name}.nff"));
    let mut s = whitted::load_file(&path).unwrap();
    s.resize(64, 64);
    s.render.samples = 1;
    s.render.max_depth = 4;
    s
}

fn counts(c: &whitted::stats::RayCounts) -> [u64; 4] {
    [c.eye_hits, c.reflected, c.shadow, c.refracted]
}

fn within(got: [u64; 4], expected: [u64; 4], rel: f64) -> bool {
    got.iter().zip(expected).all(|(&g, e)| (g as f64 - e as f64).abs() <= rel * e as f64)
}

/// The CPU reference counts exactly the stated numbers; the GPU kernel within `GPU_REL_TOL` of
/// them. Negative control: the same check tells depth 0 from depth 4 wherever a scene reflects.
#[test]
fn spd_ray_counts_match_the_stated_numbers_on_both_back_ends() {
    let gpu = common::gpu();
    for (name, hits, reflected, shadow, refracted) in EXPECTED {
        let expected = [hits, reflected, shadow, refracted];
        let s = scene(name);
        let (_, cpu) = crate::common::cpu(&s);
        assert_eq!(counts(&cpu), expected, "{name}: the CPU reference's (eye hits, reflected, shadow, refracted)");
        if let Some(gpu) = gpu {
            let g = common::on(gpu, &s).unwrap();
            assert!(
                within(counts(&g.stats.counts), expected, GPU_REL_TOL),
                "{name}: GPU counts {:?} are not within {GPU_REL_TOL} of {expected:?}",
                counts(&g.stats.counts)
            );
        }
        if reflected > 0 {
            let mut shallow = s.clone();
            shallow.render.max_depth = 0;
            let (_, c) = crate::common::cpu(&shallow);
            assert!(!within(counts(&c), expected, GPU_REL_TOL), "{name}: the check cannot tell depth 0 from 4");
        }
    }
}

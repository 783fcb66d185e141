//! Test inputs shared by the unit tests in src/, the integration tests in tests/ and the
//! benchmarks: a small deterministic random source, the zero-area triangles both back ends must
//! never hit, the slivers they must survive, and a generated grid of spheres. Part of the
//! library so that none of them keeps a copy.

use glam::DVec3;

use crate::scene::{
    Camera, Light, LightKind, Material, MaterialKind, Plane, Projection, RenderSettings, Scene, Sphere,
};

/// SplitMix64 (Steele, Lea, Flood 2014): tiny, deterministic, good enough for test inputs.
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
    /// 10^U(lo, hi).
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        10f64.powf(self.range(lo, hi))
    }
    /// A uniformly random point of the unit ball, not too near its centre.
    pub fn in_ball(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            if v.length_squared() <= 1.0 && v.length_squared() > 1e-6 {
                return v;
            }
        }
    }
    /// A uniformly random unit vector.
    pub fn unit_vector(&mut self) -> DVec3 {
        self.in_ball().normalize()
    }
    /// A uniformly random unit vector with a positive component along `n`.
    pub fn hemisphere(&mut self, n: DVec3) -> DVec3 {
        loop {
            let w = self.unit_vector();
            let c = w.dot(n);
            if c != 0.0 {
                return if c > 0.0 { w } else { -w };
            }
        }
    }
    /// A random unit vector perpendicular to the unit vector `n`.
    pub fn perpendicular(&mut self, n: DVec3) -> DVec3 {
        loop {
            let t = self.unit_vector().reject_from_normalized(n);
            if t.length_squared() > 1e-4 {
                return t.normalize();
            }
        }
    }
    /// A random scale in 1e-4..1e4 and a translation of length 0 or up to 1e5.
    pub fn scale_and_offset(&mut self) -> (f64, DVec3) {
        let scale = self.log_uniform(-4.0, 4.0);
        let offset = if self.f64() < 0.1 { DVec3::ZERO } else { self.unit_vector() * self.log_uniform(-2.0, 5.0) };
        (scale, offset)
    }
}

/// Triangles of zero area: repeated vertices, and exactly collinear ones (the cross product of
/// the edges is exactly zero), near the origin and the same 1e5 away.
pub fn zero_area_triangles() -> Vec<[DVec3; 3]> {
    let a = DVec3::new(1.0, -2.0, 0.5);
    let b = DVec3::new(3.0, 2.0, 4.5);
    let far = DVec3::new(1e5, -3e4, 2e4);
    let mut v = vec![
        [a, a, a],
        [a, a, b],
        [a, b, a],
        [b, a, a],
        [a, b, a + 2.0 * (b - a)],
        [a, 0.5 * (a + b), b],
        [DVec3::ZERO, DVec3::new(1.0, 2.0, 3.0), DVec3::new(2.0, 4.0, 6.0)],
        [DVec3::new(0.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0), DVec3::new(0.25, 0.0, 0.0)],
    ];
    v.extend(v.clone().iter().map(|t| t.map(|p| p + far)));
    v
}

/// Slivers of the given height: long and thin; a needle (one very short edge); nearly collinear
/// in 3D, off every axis.
pub fn sliver_triangles(height: f64) -> [[DVec3; 3]; 3] {
    [
        [DVec3::ZERO, DVec3::X, DVec3::new(0.5, height, 0.0)],
        [DVec3::ZERO, DVec3::new(height, 0.0, 0.0), DVec3::new(0.3, 1.0, 0.2)],
        [DVec3::new(1.0, 2.0, 3.0), DVec3::new(2.0, 3.0, 5.0), DVec3::new(1.5, 2.5, 4.0 + height)],
    ]
}

/// `n` unit-spaced spheres of radius 0.4 in a square grid on a matte floor, every third one a
/// mirror, under one shadow-casting point light, seen from above at an angle so that the far
/// rows reflect the near ones: a scene whose cost is the sphere tests.
pub fn grid_scene(n: usize, size: u32) -> Scene {
    let side = (n as f64).sqrt().ceil() as usize;
    let half = side as f64 / 2.0;
    let eye = DVec3::new(0.0, 0.8 * side as f64 + 2.0, 1.1 * side as f64 + 3.0);
    let render = RenderSettings { width: size, height: size, max_depth: 3, ..RenderSettings::default() };
    let view_distance = 0.5 * size as f64 / (0.5 * 50f64.to_radians()).tan();
    let camera = Camera::new(Projection::Pinhole { view_distance }, eye, DVec3::ZERO, DVec3::Y, 1.0)
        .expect("the eye is above the grid");
    let mut s = Scene::new(render, camera);
    s.ambient = DVec3::splat(0.3);
    s.lights.push(Light {
        kind: LightKind::Point { position: DVec3::new(side as f64, 3.0 * side as f64, side as f64) },
        radiance: DVec3::splat(3.0),
        shadows: true,
    });
    let matte = s.add_material(Material {
        ka: 0.25,
        kd: 0.75,
        cd: DVec3::new(0.8, 0.7, 0.5),
        ..Material::unlit(MaterialKind::Matte)
    });
    let phong = s.add_material(Material {
        ka: 0.25,
        kd: 0.6,
        cd: DVec3::new(0.2, 0.4, 0.9),
        ks: 0.3,
        exp: 20.0,
        ..Material::unlit(MaterialKind::Phong)
    });
    let mirror = s.add_material(Material {
        ka: 0.1,
        kd: 0.2,
        cd: DVec3::ONE,
        ks: 0.2,
        exp: 50.0,
        kr: 0.7,
        ..Material::unlit(MaterialKind::Reflective)
    });
    s.planes.push(Plane { point: DVec3::ZERO, normal: DVec3::Y, material: matte, casts_shadows: true });
    for i in 0..n {
        let (x, z) = ((i % side) as f64 - half + 0.5, (i / side) as f64 - half + 0.5);
        let material = if i % 3 == 2 { mirror } else { phong };
        s.spheres.push(Sphere { center: DVec3::new(x, 0.4, z), radius: 0.4, material, casts_shadows: true });
    }
    s
}

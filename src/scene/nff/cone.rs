//! How finely an NFF cone or cylinder is cut: the segment count that keeps its outline within
//! half a pixel of the true circle.

use std::f64::consts::PI;

use glam::DVec3;

/// Fewest segments a cone or cylinder gets, however far or thin it is.
pub const MIN_CONE_SEGMENTS: u32 = 8;
/// Most segments a cone or cylinder gets: one the eye is inside of or touches would otherwise
/// ask for unbounded many.
pub const MAX_CONE_SEGMENTS: u32 = 512;

/// The number of segments that keeps an open cone's (or cylinder's) outline within half a pixel
/// of the true circle, seen from `eye` through pixels that span `pixel_angle` on a view plane at
/// distance 1 (`2 tan(fov/2) / height`, the file's view angle and resolution).
///
/// A rim of radius `r` cut into `n` chords strays from the circle by at most the sagitta
/// `r (1 - cos(pi/n))`, at the chords' middles. At distance `D` from the eye one pixel spans
/// `D * pixel_angle`, so the outline stays within half a pixel when
/// `r (1 - cos(pi/n)) <= D * pixel_angle / 2`, that is for
/// `n >= pi / acos(1 - D * pixel_angle / (2 r))`. `D` is taken as the distance from the eye to
/// the nearest point of the cone's bounding capsule (its axis segment widened by the larger
/// radius), which no point of its outline is nearer than, so the rule errs toward more
/// segments. The count is clamped to `MIN_CONE_SEGMENTS..=MAX_CONE_SEGMENTS`: an eye inside the
/// capsule gets the most. Smooth vertex normals already shade the facets as round; the rule is
/// for the outline, which is all that shows the facets. Reflections seen in the SPD's flat and
/// convex mirrors are farther or smaller, so they need no more.
pub fn cone_segments(
    eye: DVec3,
    pixel_angle: f64,
    base: DVec3,
    base_radius: f64,
    apex: DVec3,
    apex_radius: f64,
) -> u32 {
    let axis = apex - base;
    let s = ((eye - base).dot(axis) / axis.length_squared()).clamp(0.0, 1.0);
    let radius = base_radius.max(apex_radius);
    let distance = (eye - (base + s * axis)).length() - radius;
    if distance.is_nan() || distance <= 0.0 {
        return MAX_CONE_SEGMENTS;
    }
    let tolerance = 0.5 * distance * pixel_angle / radius;
    if tolerance.is_nan() || tolerance >= 1.0 {
        return MIN_CONE_SEGMENTS;
    }
    let n = (PI / (1.0 - tolerance).acos()).ceil();
    if n.is_finite() { (n as u32).clamp(MIN_CONE_SEGMENTS, MAX_CONE_SEGMENTS) } else { MAX_CONE_SEGMENTS }
}

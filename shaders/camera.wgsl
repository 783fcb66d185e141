// Primary rays from the book's cameras. CPU twin: `Ray`, `primary_ray` in src/camera.rs.
// Needs: pack.wgsl, precision.wgsl.

struct Ray {
    o: vec3<real>,
    d: vec3<real>,  // unit length
}

// The ray through view-plane point (px + sx, py + sy), rows counted from the top. Positions are
// eye-relative (pack.wgsl), so a pinhole's rays start at the origin.
fn primary_ray(cam: Settings, px: u32, py: u32, sx: f32, sy: f32) -> Ray {
    let s = real(cam.pixel_size);
    // 2 px - W and H - 2 py are exact integers in f32; the halves are exact too.
    let xv = s * (0.5 * real(i32(2u * px) - i32(cam.width)) + real(sx));
    let yv = s * (0.5 * real(i32(cam.height) - i32(2u * py)) - real(sy));
    let on_plane = xv * vec3<real>(cam.cam_u) + yv * vec3<real>(cam.cam_v);
    if cam.projection == 0u {
        return Ray(vec3<real>(0.0), normalize(on_plane - real(cam.view_distance) * vec3<real>(cam.cam_w)));
    }
    return Ray(on_plane, -vec3<real>(cam.cam_w));
}

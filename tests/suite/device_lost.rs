//! A device lost during a session (forced with `Device::destroy`, which wgpu reports through the
//! device-lost callback as a real loss would be): the next render is an error that says so,
//! promptly, never a hang and never an image of zeros. It destroys the device of a renderer
//! of its own, not the one the other tests share (`common::gpu()`).

use crate::common;

#[test]
fn a_lost_device_is_an_error_not_a_hang() {
    if common::gpu().is_none() {
        return;
    }
    let renderer = whitted::Renderer::new().unwrap();
    let mut s =
        whitted::load_file(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/four_orbs.toml")).unwrap();
    s.resize(16, 16);
    // Negative control: the same render on the live device succeeds.
    common::on(&renderer, &s).unwrap();
    renderer.context().device.destroy();
    let started = std::time::Instant::now();
    let e = common::on(&renderer, &s).expect_err("a render on a destroyed device succeeded");
    assert!(started.elapsed().as_secs() < 30, "took {:?}", started.elapsed());
    let msg = e.to_string();
    assert!(matches!(e, whitted::Error::Gpu(whitted::GpuError::DeviceLost { .. })), "{msg}");
    assert!(msg.contains("was lost") && msg.contains("--backend cpu"), "{msg}");
}

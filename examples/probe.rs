use whitted::{cpu, gpu::GpuContext, scene};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut s = scene::load_file(std::path::Path::new(&args[1])).unwrap();
    let size: u32 = args[2].parse().unwrap();
    let (px, py): (u32, u32) = (args[3].parse().unwrap(), args[4].parse().unwrap());
    s.resize(size, size);
    s.render.samples = 1;
    let ctx = GpuContext::new().unwrap();
    let g = ctx.render(&s, &mut |_, _| {}).unwrap();
    println!("gpu {:?}", g.film.get(px, py));
    for d in [0.0, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3] {
        let (f, _) = cpu::render_offset(&s, (d, d));
        println!("cpu d={d:e} {:?}", f.get(px, py));
    }
}

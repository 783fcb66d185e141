//! Writes a test mesh: a displaced grid (a rippled square, two triangles per cell) of about the
//! triangle count asked for, as PLY (binary of either byte order, or ASCII) or, for a name
//! ending in .obj, as OBJ. For the mesh loader's tests and timings; such files are never
//! committed.
//!
//! ```sh
//! cargo run --release --example make_mesh -- --triangles 1000000 /tmp/grid_1m.ply
//! cargo run --release --example make_mesh -- --triangles 16000 --format ascii --normals /tmp/grid.ply
//! cargo run --release --example make_mesh -- --triangles 16000 /tmp/grid.obj
//! ```
//!
//! The grid spans [-1, 1] in x and z with heights `0.1 sin(3 pi x) cos(3 pi z)`, so it is
//! neither flat (smooth normals differ from flat ones) nor degenerate anywhere.

use std::f64::consts::PI;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

use clap::{Parser, ValueEnum};

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    /// binary_little_endian
    Binary,
    /// binary_big_endian
    BinaryBigEndian,
    /// ascii
    Ascii,
}

#[derive(Parser)]
#[command(about = "Write a displaced-grid mesh of about N triangles as PLY or OBJ")]
struct Args {
    /// About how many triangles (an n x n grid has 2 n^2).
    #[arg(long)]
    triangles: u64,
    /// The PLY encoding; ignored for .obj output.
    #[arg(long, value_enum, default_value = "binary")]
    format: Format,
    /// Write vertex normals (the surface's exact ones) too.
    #[arg(long)]
    normals: bool,
    /// The file to write; a name ending in .obj gets OBJ, any other PLY.
    out: PathBuf,
}

fn height(x: f64, z: f64) -> f64 {
    0.1 * (3.0 * PI * x).sin() * (3.0 * PI * z).cos()
}

/// The unit normal of y = height(x, z): (-dh/dx, 1, -dh/dz), normalised.
fn normal(x: f64, z: f64) -> [f64; 3] {
    let k = 0.3 * PI;
    let dx = k * (3.0 * PI * x).cos() * (3.0 * PI * z).cos();
    let dz = -k * (3.0 * PI * x).sin() * (3.0 * PI * z).sin();
    let len = (dx * dx + 1.0 + dz * dz).sqrt();
    [-dx / len, 1.0 / len, -dz / len]
}

fn main() -> std::io::Result<()> {
    let args = Args::parse();
    let n = ((args.triangles as f64 / 2.0).sqrt().round() as u64).max(1);
    let side = n + 1;
    let vertex = |i: u64, j: u64| {
        let (x, z) = (2.0 * i as f64 / n as f64 - 1.0, 2.0 * j as f64 / n as f64 - 1.0);
        ([x, height(x, z), z], normal(x, z))
    };
    // Two triangles per cell, counter-clockwise seen from +y.
    let faces = (0..n).flat_map(|j| (0..n).map(move |i| (i, j))).flat_map(|(i, j)| {
        let at = |i: u64, j: u64| j * side + i;
        [[at(i, j), at(i, j + 1), at(i + 1, j)], [at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)]]
    });
    let vertices = (0..side).flat_map(|j| (0..side).map(move |i| (i, j)));
    let mut w = BufWriter::new(File::create(&args.out)?);
    if args.out.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")) {
        writeln!(w, "# a {n}x{n} displaced grid, {} triangles", 2 * n * n)?;
        for (i, j) in vertices {
            let (p, nv) = vertex(i, j);
            writeln!(w, "v {} {} {}", p[0], p[1], p[2])?;
            if args.normals {
                writeln!(w, "vn {} {} {}", nv[0], nv[1], nv[2])?;
            }
        }
        for f in faces {
            let [a, b, c] = f.map(|i| i + 1);
            if args.normals {
                writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
            } else {
                writeln!(w, "f {a} {b} {c}")?;
            }
        }
    } else {
        let encoding = match args.format {
            Format::Binary => "binary_little_endian",
            Format::BinaryBigEndian => "binary_big_endian",
            Format::Ascii => "ascii",
        };
        writeln!(w, "ply\nformat {encoding} 1.0\ncomment a {n}x{n} displaced grid")?;
        writeln!(w, "element vertex {}\nproperty float x\nproperty float y\nproperty float z", side * side)?;
        if args.normals {
            writeln!(w, "property float nx\nproperty float ny\nproperty float nz")?;
        }
        writeln!(w, "element face {}\nproperty list uchar int vertex_indices\nend_header", 2 * n * n)?;
        let big = args.format == Format::BinaryBigEndian;
        let float = |w: &mut BufWriter<File>, x: f64| {
            let x = x as f32;
            w.write_all(&if big { x.to_be_bytes() } else { x.to_le_bytes() })
        };
        for (i, j) in vertices {
            let (p, nv) = vertex(i, j);
            let values = if args.normals { [p, nv].concat() } else { p.to_vec() };
            if args.format == Format::Ascii {
                let words: Vec<String> = values.iter().map(|x| (*x as f32).to_string()).collect();
                writeln!(w, "{}", words.join(" "))?;
            } else {
                for x in values {
                    float(&mut w, x)?;
                }
            }
        }
        for f in faces {
            if args.format == Format::Ascii {
                writeln!(w, "3 {} {} {}", f[0], f[1], f[2])?;
            } else {
                w.write_all(&[3])?;
                for i in f {
                    let i = i as i32;
                    w.write_all(&if big { i.to_be_bytes() } else { i.to_le_bytes() })?;
                }
            }
        }
    }
    w.flush()?;
    eprintln!("{}: {} triangles, {} vertices", args.out.display(), 2 * n * n, side * side);
    Ok(())
}

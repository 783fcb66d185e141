//! Peer renderers on the report's plots: POV-Ray 3.7 and Mitsuba 3, rendered by
//! `benches/accuracy_peers.sh` at the report's size and the scene's own depth, at 1, 4 and 16
//! samples per pixel, timed in interleaved rounds, their linear EXR images measured here against
//! the same reference as every whitted configuration, so a reader sees what a millisecond buys
//! in each renderer.
//!
//! The script needs both peers installed; where it has not run, `peers/peers.csv` is absent and
//! the report says so and draws whitted alone. A peer's error has a floor of its own that no
//! sample count crosses: its shading differs from the book's in small known ways (POV-Ray's
//! Phong lacks Suffern's `n.wi` and its highlight is white; the peers trace cylinders and disks
//! exactly where whitted tessellates them), so at 16 samples a peer's error is mostly that.

use std::path::{Path, PathBuf};

use super::metrics::{ImageError, MetricsError, image_error};
use whitted::film::Film;
use whitted::scene::RenderSettings;

/// The folder, inside a scene's report folder, that the script writes.
pub const FOLDER: &str = "peers";
/// The table it writes there.
pub const TABLE: &str = "peers.csv";

/// One row of `peers.csv`, as `benches/accuracy_peers.py` writes it.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
pub struct PeerRow {
    pub renderer: String,
    pub version: String,
    pub samples: u32,
    pub max_depth: u32,
    pub width: u32,
    pub height: u32,
    pub ms_min: f64,
    pub ms: f64,
    pub ms_max: f64,
    pub runs: u32,
    /// `pov-trace-time` (POV-Ray's own trace time) or `wall` (Mitsuba's warm render call).
    pub timer: String,
    /// The EXR, relative to the peers folder.
    pub image: String,
    pub note: String,
}

/// A peer's row with its error against the report's reference.
#[derive(Clone, Debug, PartialEq)]
pub struct PeerPoint {
    pub row: PeerRow,
    pub error: ImageError,
}

/// What the report knows of the peers for one scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Peers {
    /// No `peers.csv` at this path: the script has not run for this scene here.
    Absent(PathBuf),
    Measured {
        table: PathBuf,
        points: Vec<PeerPoint>,
    },
}

#[derive(Debug, thiserror::Error)]
pub enum PeersError {
    #[error("{}: {source}", path.display())]
    Csv {
        path: PathBuf,
        #[source]
        source: ::csv::Error,
    },
    #[error("{}: line {line}: no rows", path.display())]
    Empty { path: PathBuf, line: u64 },
    #[error(
        "{}: line {line}: {renderer} at {samples} spp is {got_w}x{got_h} pixels, this report {want_w}x{want_h}; rerun benches/accuracy_peers.sh with this report's --height",
        path.display()
    )]
    Size { path: PathBuf, line: u64, renderer: String, samples: u32, got_w: u32, got_h: u32, want_w: u32, want_h: u32 },
    #[error("{}: line {line}: {what}", path.display())]
    Field { path: PathBuf, line: u64, what: String },
    #[error("{}: {source}", path.display())]
    Image {
        path: PathBuf,
        #[source]
        source: whitted::diff::DiffError,
    },
    #[error("{}: {source}", path.display())]
    Metrics {
        path: PathBuf,
        #[source]
        source: MetricsError,
    },
}

/// Reads `dir/peers.csv` (`dir` is a scene's `peers` folder) and measures each image it lists
/// against `reference` under `settings`' tone mapping. Absent table: `Peers::Absent`. A table
/// that is there but wrong (a bad field, an image of another size, times that are not
/// 0 <= min <= median <= max) is an error naming the file and line, never a silent skip.
pub fn read(dir: &Path, reference: &Film, settings: &RenderSettings) -> Result<Peers, PeersError> {
    let table = dir.join(TABLE);
    if !table.is_file() {
        return Ok(Peers::Absent(table));
    }
    let csv_err = |source| PeersError::Csv { path: table.clone(), source };
    let mut reader = ::csv::Reader::from_path(&table).map_err(csv_err)?;
    let mut points = Vec::new();
    for record in reader.deserialize::<PeerRow>() {
        let row = record.map_err(csv_err)?;
        let line = points.len() as u64 + 2;
        let field = |what: String| PeersError::Field { path: table.clone(), line, what };
        // POV-Ray prints its trace time to the millisecond, so a tiny render can read 0: kept
        // (the report prints it, a logarithmic time axis cannot place it).
        if !(row.ms_min >= 0.0 && row.ms_min <= row.ms && row.ms <= row.ms_max && row.ms_max.is_finite()) {
            return Err(field(format!(
                "ms_min, ms, ms_max must be finite, at least 0 and in order, not {}, {}, {}",
                row.ms_min, row.ms, row.ms_max
            )));
        }
        if row.samples == 0 || row.runs == 0 {
            return Err(field("samples and runs must be at least 1".into()));
        }
        if (row.width, row.height) != (reference.width, reference.height) {
            return Err(PeersError::Size {
                path: table.clone(),
                line,
                renderer: row.renderer,
                samples: row.samples,
                got_w: row.width,
                got_h: row.height,
                want_w: reference.width,
                want_h: reference.height,
            });
        }
        let image = dir.join(&row.image);
        let (film, encoding) =
            whitted::diff::read_image(&image).map_err(|source| PeersError::Image { path: image.clone(), source })?;
        if encoding != whitted::diff::Encoding::Linear {
            return Err(field(format!(
                "{} is not a linear EXR: a peer's radiance is compared before tone mapping",
                row.image
            )));
        }
        if (film.width, film.height) != (row.width, row.height) {
            return Err(field(format!(
                "{} is {}x{} pixels, not the {}x{} the row says",
                row.image, film.width, film.height, row.width, row.height
            )));
        }
        let error =
            image_error(reference, &film, settings).map_err(|source| PeersError::Metrics { path: image, source })?;
        points.push(PeerPoint { row, error });
    }
    if points.is_empty() {
        return Err(PeersError::Empty { path: table, line: 1 });
    }
    Ok(Peers::Measured { table, points })
}

impl Peers {
    pub fn points(&self) -> &[PeerPoint] {
        match self {
            Peers::Absent(_) => &[],
            Peers::Measured { points, .. } => points,
        }
    }
}

/// A renderer's name as the plots and tables show it.
pub fn display_name(renderer: &str) -> &str {
    match renderer {
        "povray" => "POV-Ray",
        "mitsuba" => "Mitsuba",
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use whitted::scene::{Gamma, Tonemap};

    fn film(w: u32, h: u32, v: f32) -> Film {
        Film { width: w, height: h, pixels: vec![[v, v, v]; (w * h) as usize] }
    }

    fn settings() -> RenderSettings {
        RenderSettings { tonemap: Tonemap::MaxToOne, gamma: Gamma::Power(1.0), ..RenderSettings::default() }
    }

    /// A scratch peers folder holding `csv` and, for each `(name, film)`, that film as an EXR.
    fn folder(name: &str, csv: &str, images: &[(&str, Film)]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("whitted-peers-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(TABLE), csv).unwrap();
        for (file, f) in images {
            f.save(&dir.join(file), &settings()).unwrap();
        }
        dir
    }

    const HEADER: &str = "renderer,version,samples,max_depth,width,height,ms_min,ms,ms_max,runs,timer,image,note\n";

    /// Each row's image is measured against the reference: a peer image equal to the reference
    /// has no error, one a tenth brighter everywhere has an RMSE of a tenth (linear, no clamp
    /// below 1). Control: no table is `Absent`, not an empty measurement.
    #[test]
    fn each_peer_image_is_measured_against_the_reference() {
        let reference = film(4, 3, 0.5);
        let csv = format!(
            "{HEADER}povray,POV-Ray 3.7.0.10,1,5,4,3,10,11,12,9,pov-trace-time,povray-1spp.exr,2 threads\n\
             mitsuba,Mitsuba 3.6.4,4,5,4,3,20,21,30,9,wall,mitsuba-4spp.exr,\n"
        );
        let dir = folder("ok", &csv, &[("povray-1spp.exr", film(4, 3, 0.5)), ("mitsuba-4spp.exr", film(4, 3, 0.6))]);
        let peers = read(&dir, &reference, &settings()).unwrap();
        let pts = peers.points();
        assert_eq!(pts.len(), 2);
        assert_eq!((pts[0].row.renderer.as_str(), pts[0].row.samples, pts[0].row.ms), ("povray", 1, 11.0));
        assert_eq!(pts[0].error.rmse, 0.0);
        assert!((pts[1].error.rmse - 0.1).abs() < 1e-6, "{:?}", pts[1].error);
        assert!(pts[1].error.flip_mean > 0.0);

        std::fs::remove_file(dir.join(TABLE)).unwrap();
        assert!(matches!(read(&dir, &reference, &settings()).unwrap(), Peers::Absent(_)));
    }

    /// A table from another report size, times out of order, a missing image and a table with a
    /// header only are each one error naming the file and line.
    #[test]
    fn a_wrong_table_is_an_error_that_names_its_line() {
        let reference = film(4, 3, 0.5);
        let row = |size: &str, times: &str, image: &str| {
            format!("{HEADER}povray,POV,1,5,{size},{times},3,pov-trace-time,{image},\n")
        };
        let cases = [
            ("size", row("8,6", "1,2,3", "a.exr"), "line 2: povray at 1 spp is 8x6 pixels, this report 4x3"),
            (
                "order",
                row("4,3", "3,2,1", "a.exr"),
                "line 2: ms_min, ms, ms_max must be finite, at least 0 and in order",
            ),
            ("missing", row("4,3", "1,2,3", "none.exr"), "none.exr"),
            ("empty", HEADER.to_string(), "line 1: no rows"),
        ];
        for (name, csv, want) in cases {
            let dir = folder(name, &csv, &[("a.exr", film(4, 3, 0.5))]);
            let e = read(&dir, &reference, &settings()).unwrap_err().to_string();
            assert!(e.contains(want) && e.contains("peers"), "{name}: {e}");
        }
    }
}

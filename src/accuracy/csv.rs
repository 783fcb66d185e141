//! `accuracy.csv`: one row per configuration measured, the table behind the plots and the
//! recommendation, for a user to sort, filter or chart elsewhere. Written and read with the `csv`
//! crate through serde: RFC 4180 quoting (scene and adapter names may hold commas or quotes),
//! numbers in their shortest form that parses back to the same bits (ryu), and errors that name
//! the line and column of a bad field.

// Only the tests read the table back.
#![cfg_attr(not(test), allow(dead_code))]

use std::io::{Read, Write};
use std::path::Path;

use super::metrics::ImageError;
use whitted::scene::{RayOffset, SamplerKind};

/// The header line, in order.
pub const COLUMNS: [&str; 22] = [
    "scene",
    "knob",
    "samples",
    "max_depth",
    "bailout",
    "sampler",
    "ray_offset",
    "precision",
    "segments",
    "gpu_ms_min",
    "gpu_ms",
    "gpu_ms_max",
    "timer",
    "repeats",
    "cut",
    "mrays_per_s",
    "rmse",
    "max_abs",
    "flip_mean",
    "frac_over_1_255",
    "rel_mse",
    "adapter",
];

/// Which knob a row moves away from the scene's own settings, spelt as the scene file's key
/// that it moves (strum, as the library's enums are).
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    strum::EnumString,
    strum::Display,
    strum::VariantArray,
    serde::Serialize,
    serde::Deserialize,
)]
#[strum(serialize_all = "snake_case")]
#[serde(rename_all = "snake_case")]
pub enum Knob {
    /// The scene's own settings, unchanged.
    Base,
    Samples,
    MaxDepth,
    Sampler,
    RayOffset,
    Precision,
    Segments,
    /// The samples x depth grid: both move together.
    Grid,
    /// The certified bail-out's threshold at depth 1000 (`render.bailout`), `auto`'s
    /// display-space one among them.
    Bailout,
}

pub use whitted::scene::Precision;

/// One configuration and what it cost and missed: a line of the file, its fields in the order
/// of `COLUMNS` (`error`'s four among them).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Row {
    pub scene: String,
    pub knob: Knob,
    pub samples: u32,
    pub max_depth: u32,
    /// The bail-out's threshold in linear radiance; 0 is the exact render.
    pub bailout: f64,
    pub sampler: SamplerKind,
    pub ray_offset: RayOffset,
    pub precision: Precision,
    /// Tessellation segments of the scene's curved shapes; `None` (an empty field) for a scene
    /// with none.
    pub segments: Option<u32>,
    /// The fastest of the configuration's timed samples, in milliseconds per render.
    pub gpu_ms_min: f64,
    /// Their median: the render time the report quotes. Each sample is `repeats` renders back
    /// to back, divided by `repeats`, taken in rounds interleaved with every other
    /// configuration's (`sweep::time_rounds`).
    pub gpu_ms: f64,
    /// The slowest of them.
    pub gpu_ms_max: f64,
    /// What measured them: the GPU's timestamp queries, or the wall clock (the CPU reference,
    /// or an adapter without timestamps); never one silently standing in for the other.
    pub timer: whitted::Timer,
    /// Renders per timed sample, enough for the sample to last `sweep::MIN_SAMPLE_MS`.
    pub repeats: u32,
    /// Paths `max_depth` cut while they could still add light (`RayCounts::cut`): 0 where the
    /// configuration is converged in depth.
    pub cut: u64,
    /// Millions of rays (of every kind) traced per second of `gpu_ms`.
    pub mrays_per_s: f64,
    pub error: ImageError,
    pub adapter: String,
}

#[cfg(test)]
impl Row {
    /// A row for the tests of what reads rows: `knob` at `samples` per pixel and `max_depth`,
    /// regular sampling, the robust offset, f32, exact, timed at `gpu_ms` with no spread, with
    /// `error`.
    pub fn for_test(knob: Knob, samples: u32, max_depth: u32, gpu_ms: f64, error: ImageError) -> Row {
        Row {
            scene: "test".into(),
            knob,
            samples,
            max_depth,
            bailout: 0.0,
            sampler: SamplerKind::Regular,
            ray_offset: RayOffset::ErrorBound,
            precision: Precision::F32,
            segments: None,
            gpu_ms_min: gpu_ms,
            gpu_ms,
            gpu_ms_max: gpu_ms,
            timer: whitted::Timer::Timestamps,
            repeats: 1,
            cut: 0,
            mrays_per_s: 1.0,
            error,
            adapter: "test".into(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    #[error("{}: {source}", path.display())]
    Io {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A record the reader cannot split into fields (its message gives the record's line), or
    /// a read that failed.
    #[error(transparent)]
    Csv(#[from] csv::Error),
    #[error("the file is empty: expected the header `{}`", COLUMNS.join(","))]
    NoHeader,
    #[error("line 1: expected the header `{}`, found `{found}`", COLUMNS.join(","))]
    Header { found: String },
    #[error("line {line}, column {column}: {message}, found `{found}`")]
    Field { line: u64, column: &'static str, message: String, found: String },
    /// A value serde refused without naming its field (a name no variant has, which the message
    /// quotes).
    #[error("line {line}: {message}")]
    Record { line: u64, message: String },
}

/// Writes the header and `rows`, each row's fields in order (serde's, nested `error` included).
pub fn write(out: impl Write, rows: &[Row]) -> csv::Result<()> {
    let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(out);
    w.write_record(COLUMNS)?;
    for r in rows {
        w.serialize(r)?;
    }
    w.flush()?;
    Ok(())
}

/// Writes `path` whole: to a temporary file beside it, renamed into place, so an interrupted
/// sweep never leaves half a table for a later reader.
pub fn write_file(path: &Path, rows: &[Row]) -> Result<(), CsvError> {
    let io = |source| CsvError::Io { path: path.to_path_buf(), source };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut file = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        write(&mut file, rows)?;
        file.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

pub fn read_file(path: &Path) -> Result<Vec<Row>, CsvError> {
    let file = std::fs::File::open(path).map_err(|source| CsvError::Io { path: path.to_path_buf(), source })?;
    read(std::io::BufReader::new(file))
}

/// Reads what `write` wrote: the exact header, then rows of fifteen fields. Accepts LF or CRLF
/// line ends, and line breaks inside quoted fields.
pub fn read(input: impl Read) -> Result<Vec<Row>, CsvError> {
    let mut reader = csv::ReaderBuilder::new().has_headers(false).from_reader(input);
    let mut records = reader.records();
    let header = records.next().ok_or(CsvError::NoHeader)??;
    if header != COLUMNS[..] {
        return Err(CsvError::Header { found: header.iter().collect::<Vec<_>>().join(",") });
    }
    let mut rows = Vec::new();
    for record in records {
        let record = record?;
        rows.push(record.deserialize(None).map_err(|e| field_error(&record, e))?);
    }
    Ok(rows)
}

/// A record that does not deserialize: a field that does not parse as its column's type, a name
/// no variant has.
fn field_error(record: &csv::StringRecord, e: csv::Error) -> CsvError {
    let line = record.position().map_or(0, |p| p.line());
    let csv::ErrorKind::Deserialize { err, .. } = e.kind() else { return e.into() };
    let message = match err.kind() {
        csv::DeserializeErrorKind::ParseInt(_) => "expected a whole number".to_string(),
        csv::DeserializeErrorKind::ParseFloat(_) => "expected a number".to_string(),
        other => other.to_string(),
    };
    match err.field().map(|i| i as usize) {
        Some(i) => CsvError::Field {
            line,
            column: COLUMNS.get(i).copied().unwrap_or("?"),
            message,
            found: record.get(i).unwrap_or("").into(),
        },
        None => CsvError::Record { line, message },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(scene: &str, segments: Option<u32>, error: ImageError) -> Row {
        Row {
            scene: scene.into(),
            knob: Knob::Segments,
            samples: 16,
            max_depth: 10,
            bailout: 1e-3,
            sampler: SamplerKind::MultiJittered,
            ray_offset: RayOffset::BookEpsilon,
            precision: Precision::F64,
            segments,
            gpu_ms_min: 11.0,
            gpu_ms: 12.345_678_901_234_567,
            gpu_ms_max: 14.5,
            timer: whitted::Timer::Wall,
            repeats: 3,
            cut: 7,
            mrays_per_s: 0.1 + 0.2,
            error,
            adapter: "llvmpipe (LLVM 15.0.6, 256 bits), Mesa \"22.3.6\"".into(),
        }
    }

    fn same_bits(a: &Row, b: &Row) -> bool {
        let bits = |r: &Row| {
            [
                r.bailout,
                r.gpu_ms_min,
                r.gpu_ms,
                r.gpu_ms_max,
                r.mrays_per_s,
                r.error.rmse,
                r.error.max_abs,
                r.error.flip_mean,
                r.error.frac_over_1_255,
            ]
            .map(|x| if x.is_nan() { u64::MAX } else { x.to_bits() })
        };
        bits(a) == bits(b)
    }

    #[test]
    fn rows_round_trip_exactly_with_quotes_and_an_empty_segments_field() {
        let rows = vec![
            row(
                "concave, mirror",
                Some(384),
                ImageError { rmse: 1e-300, max_abs: 5e-324, flip_mean: 0.0, frac_over_1_255: 1.0 / 3.0, rel_mse: 0.0 },
            ),
            row(
                "plain",
                None,
                ImageError {
                    rmse: -0.0,
                    max_abs: f64::INFINITY,
                    flip_mean: f64::NAN,
                    frac_over_1_255: 1e16,
                    rel_mse: 0.0,
                },
            ),
            row(
                "two\nlines",
                Some(24),
                ImageError {
                    rmse: f64::MAX,
                    max_abs: f64::MIN_POSITIVE,
                    flip_mean: 0.009_999_999_999_999_998,
                    frac_over_1_255: 1e-4,
                    rel_mse: 0.0,
                },
            ),
        ];
        let mut text = Vec::new();
        write(&mut text, &rows).unwrap();
        let text = String::from_utf8(text).unwrap();
        assert!(text.starts_with(
            "scene,knob,samples,max_depth,bailout,sampler,ray_offset,precision,segments,gpu_ms_min,gpu_ms,gpu_ms_max,\
             timer,repeats,cut,mrays_per_s,rmse,max_abs,flip_mean,frac_over_1_255,rel_mse,adapter\n"
        ));
        assert!(
            text.contains("\"concave, mirror\",segments,16,10,0.001,multi_jittered,book_epsilon,f64,384,"),
            "{text}"
        );
        assert!(text.contains("\nplain,segments,16,10,0.001,multi_jittered,book_epsilon,f64,,"), "{text}");
        assert!(text.contains(",\"llvmpipe (LLVM 15.0.6, 256 bits), Mesa \"\"22.3.6\"\"\"\n"), "{text}");
        assert!(text.contains(",1e-300,"), "exponent form for tiny numbers: {text}");

        let back = read(text.as_bytes()).unwrap();
        assert_eq!(back.len(), rows.len());
        for (a, b) in rows.iter().zip(&back) {
            assert!(same_bits(a, b), "{a:?}\n{b:?}");
            assert_eq!((&a.scene, a.segments, &a.adapter, a.knob), (&b.scene, b.segments, &b.adapter, b.knob));
            assert_eq!(
                (a.samples, a.max_depth, a.sampler, a.ray_offset, a.precision, a.timer, a.repeats, a.cut),
                (b.samples, b.max_depth, b.sampler, b.ray_offset, b.precision, b.timer, b.repeats, b.cut)
            );
        }
        assert!(back[1].error.rmse.is_sign_negative());

        // CRLF line ends read the same.
        let crlf = text.replace('\n', "\r\n").replace("two\r\nlines", "two\nlines");
        let again = read(crlf.as_bytes()).unwrap();
        assert!(again.iter().zip(&rows).all(|(a, b)| same_bits(a, b) && a.scene == b.scene && a.adapter == b.adapter));
    }

    #[test]
    fn files_round_trip_through_write_file() {
        let dir = std::env::temp_dir().join(format!("whitted-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("accuracy.csv");
        let rows = vec![row(
            "a",
            None,
            ImageError { rmse: 0.5, max_abs: 1.5, flip_mean: 0.25, frac_over_1_255: 0.125, rel_mse: 0.0 },
        )];
        write_file(&path, &rows).unwrap();
        assert_eq!(read_file(&path).unwrap(), rows);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_input_names_its_line_and_column() {
        let header = COLUMNS.join(",");
        let good =
            "s,samples,4,3,0,jittered,error_bound,f32,,1.25,1.5,1.75,timestamps,2,0,2,0.1,0.2,0.003,0,0.05,lavapipe";
        assert_eq!(read(format!("{header}\n{good}\n").as_bytes()).unwrap().len(), 1);

        let err = |body: &str| read(format!("{header}\n{good}\n{body}\n").as_bytes()).unwrap_err().to_string();
        assert_eq!(
            err(&good.replace("jittered", "sobol")),
            "line 3: unknown variant `sobol`, expected one of `regular`, `jittered`, `multi_jittered`"
        );
        assert_eq!(err(&good.replace(",4,", ",-4,")), "line 3, column samples: expected a whole number, found `-4`");
        assert_eq!(err(&good.replace(",1.5,", ",fast,")), "line 3, column gpu_ms: expected a number, found `fast`");
        let short = err("a,b");
        assert!(short.contains("line: 3") && short.contains("2 fields"), "{short}");
        assert!(matches!(read("scene,knob\n".as_bytes()), Err(CsvError::Header { .. })));
        assert!(matches!(read("".as_bytes()), Err(CsvError::NoHeader)));
    }

    /// Each column holds the value its header names: the row's fields (serde's order, `error`'s
    /// four in place) line up with `COLUMNS`.
    #[test]
    fn the_header_names_each_field() {
        let error = ImageError { rmse: 0.125, max_abs: 0.25, flip_mean: 0.5, frac_over_1_255: 0.75, rel_mse: 0.0 };
        let r = Row { gpu_ms: 3.5, mrays_per_s: 4.5, ..row("s", Some(7), error) };
        let mut text = Vec::new();
        write(&mut text, &[r]).unwrap();
        let mut reader = csv::Reader::from_reader(&text[..]);
        let header = reader.headers().unwrap().clone();
        let record = reader.records().next().unwrap().unwrap();
        let field = |name: &str| record.get(header.iter().position(|h| h == name).unwrap()).unwrap().to_string();
        let expected = [
            ("scene", "s"),
            ("knob", "segments"),
            ("samples", "16"),
            ("max_depth", "10"),
            ("sampler", "multi_jittered"),
            ("ray_offset", "book_epsilon"),
            ("precision", "f64"),
            ("segments", "7"),
            ("gpu_ms", "3.5"),
            ("mrays_per_s", "4.5"),
            ("rmse", "0.125"),
            ("max_abs", "0.25"),
            ("flip_mean", "0.5"),
            ("frac_over_1_255", "0.75"),
        ];
        for (name, value) in expected {
            assert_eq!(field(name), value, "{name}");
        }
        assert!(field("adapter").starts_with("llvmpipe"));
    }

    /// Each knob's name reads back, and no two share one.
    #[test]
    fn every_knob_has_one_spelling() {
        use strum::VariantArray;
        for (i, k) in Knob::VARIANTS.iter().enumerate() {
            assert_eq!(k.to_string().parse::<Knob>().ok(), Some(*k));
            assert!(Knob::VARIANTS[..i].iter().all(|o| o.to_string() != k.to_string()), "{k}");
        }
        assert_eq!(Knob::MaxDepth.to_string(), "max_depth");
    }
}

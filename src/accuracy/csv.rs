//! `accuracy.csv`: one row per configuration measured, the table behind the plots and the
//! recommendation, for a user to sort, filter or chart elsewhere.
//!
//! Written and read by hand rather than with the `csv` crate: the table has one fixed schema of
//! fifteen columns, the only quoting it needs is RFC 4180's (scene and adapter names may hold
//! commas or quotes), and owning the 80 lines keeps the two things that matter here in plain
//! sight: numbers printed so they parse back to the same bits, and errors that name the line
//! and column of a bad field.

// Only the tests read the table back.
#![cfg_attr(not(test), allow(dead_code))]

use std::io::{BufRead, Write};
use std::path::Path;
use std::str::FromStr;

use strum::VariantNames;

use super::metrics::ImageError;
use whitted::scene::{RayOffset, SamplerKind};

/// The header line, in order.
pub const COLUMNS: [&str; 15] = [
    "scene",
    "knob",
    "samples",
    "max_depth",
    "sampler",
    "ray_offset",
    "precision",
    "segments",
    "gpu_ms",
    "mrays_per_s",
    "rmse",
    "max_abs",
    "flip_mean",
    "frac_over_1_255",
    "adapter",
];

/// Which knob a row moves away from the scene's own settings, spelt as the scene file's key
/// that it moves (strum, as the library's enums are).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, strum::EnumString, strum::Display, strum::VariantNames, strum::VariantArray,
)]
#[strum(serialize_all = "snake_case")]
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
}

pub use whitted::scene::Precision;

/// One configuration and what it cost and missed.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub scene: String,
    pub knob: Knob,
    pub samples: u32,
    pub max_depth: u32,
    pub sampler: SamplerKind,
    pub ray_offset: RayOffset,
    pub precision: Precision,
    /// Tessellation segments of the scene's curved shapes; `None` (an empty field) for a scene
    /// with none.
    pub segments: Option<u32>,
    /// Render time in milliseconds: GPU timestamp queries, or the wall clock where `adapter`
    /// names the CPU reference.
    pub gpu_ms: f64,
    /// Millions of rays (of every kind) traced per second of `gpu_ms`.
    pub mrays_per_s: f64,
    pub error: ImageError,
    pub adapter: String,
}

#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    #[error("{}: {source}", path.display())]
    Io {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("line {line}: {source}")]
    Read {
        line: usize,
        #[source]
        source: std::io::Error,
    },
    #[error("the file is empty: expected the header `{}`", COLUMNS.join(","))]
    NoHeader,
    #[error("line 1: expected the header `{}`, found `{found}`", COLUMNS.join(","))]
    Header { found: String },
    #[error("line {line}: expected {} fields, found {found}", COLUMNS.len())]
    FieldCount { line: usize, found: usize },
    #[error("line {line}: a quoted field is not closed")]
    UnclosedQuote { line: usize },
    #[error("line {line}: a quote inside an unquoted field, or text after a closing quote")]
    StrayQuote { line: usize },
    #[error("line {line}, column {column}: expected {expected}, found `{found}`")]
    Field { line: usize, column: &'static str, expected: String, found: String },
}

/// Writes the header and `rows`.
pub fn write(mut out: impl Write, rows: &[Row]) -> std::io::Result<()> {
    writeln!(out, "{}", COLUMNS.join(","))?;
    for r in rows {
        let fields = [
            quote(&r.scene),
            r.knob.to_string(),
            r.samples.to_string(),
            r.max_depth.to_string(),
            r.sampler.to_string(),
            r.ray_offset.to_string(),
            r.precision.to_string(),
            r.segments.map(|s| s.to_string()).unwrap_or_default(),
            number(r.gpu_ms),
            number(r.mrays_per_s),
            number(r.error.rmse),
            number(r.error.max_abs),
            number(r.error.flip_mean),
            number(r.error.frac_over_1_255),
            quote(&r.adapter),
        ];
        writeln!(out, "{}", fields.join(","))?;
    }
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
pub fn read(input: impl BufRead) -> Result<Vec<Row>, CsvError> {
    let mut records = Records { lines: input.lines().enumerate(), line: 0 };
    let header = records.next_record()?.ok_or(CsvError::NoHeader)?;
    if header != COLUMNS {
        return Err(CsvError::Header { found: header.join(",") });
    }
    let mut rows = Vec::new();
    while let Some(fields) = records.next_record()? {
        rows.push(parse_row(records.line, &fields)?);
    }
    Ok(rows)
}

/// RFC 4180: a field holding a comma, a quote or a line break is enclosed in quotes, with each
/// quote doubled; any other field is written as it is.
fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// f64 in Rust's `Debug` form: the shortest digits that parse back to the same value (as
/// `Display` is), but in exponent form outside 1e-4..1e16, so an RMSE of 1e-300 is seven
/// characters rather than three hundred. `-0.0`, `inf` and `NaN` parse back as themselves (a
/// NaN's payload is not kept; none of the metrics carries one).
fn number(x: f64) -> String {
    format!("{x:?}")
}

struct Records<I> {
    lines: I,
    /// The line the last record started on, 1-based.
    line: usize,
}

impl<I: Iterator<Item = (usize, std::io::Result<String>)>> Records<I> {
    /// The next record's fields, `None` at the end. Blank lines between records are skipped.
    fn next_record(&mut self) -> Result<Option<Vec<String>>, CsvError> {
        let mut fields = Vec::new();
        let mut field = String::new();
        // Inside quotes, and whether the current field was quoted (so `""` is an empty field).
        let (mut quoted, mut was_quoted) = (false, false);
        let mut started = false;
        for (index, line) in self.lines.by_ref() {
            let line = line.map_err(|source| CsvError::Read { line: index + 1, source })?;
            let line = line.strip_suffix('\r').unwrap_or(&line);
            if !started {
                if line.is_empty() {
                    continue;
                }
                started = true;
                self.line = index + 1;
            } else {
                // Still inside a quoted field that spans lines.
                field.push('\n');
            }
            let mut chars = line.chars().peekable();
            while let Some(c) = chars.next() {
                match (quoted, c) {
                    (true, '"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        field.push('"');
                    }
                    (true, '"') => {
                        quoted = false;
                        if chars.peek().is_some_and(|&c| c != ',') {
                            return Err(CsvError::StrayQuote { line: index + 1 });
                        }
                    }
                    (true, c) => field.push(c),
                    (false, '"') if field.is_empty() && !was_quoted => (quoted, was_quoted) = (true, true),
                    (false, '"') => return Err(CsvError::StrayQuote { line: index + 1 }),
                    (false, ',') => {
                        fields.push(std::mem::take(&mut field));
                        was_quoted = false;
                    }
                    (false, c) => field.push(c),
                }
            }
            if !quoted {
                fields.push(field);
                return Ok(Some(fields));
            }
        }
        if started { Err(CsvError::UnclosedQuote { line: self.line }) } else { Ok(None) }
    }
}

fn parse_row(line: usize, f: &[String]) -> Result<Row, CsvError> {
    if f.len() != COLUMNS.len() {
        return Err(CsvError::FieldCount { line, found: f.len() });
    }
    let bad = |i: usize, expected: String| CsvError::Field { line, column: COLUMNS[i], expected, found: f[i].clone() };
    let int = |i: usize| f[i].parse::<u32>().map_err(|_| bad(i, "a whole number".into()));
    let real = |i: usize| f[i].parse::<f64>().map_err(|_| bad(i, "a number".into()));
    fn name<T: FromStr + VariantNames>(
        f: &[String],
        i: usize,
        bad: impl Fn(usize, String) -> CsvError,
    ) -> Result<T, CsvError> {
        f[i].parse().map_err(|_| bad(i, format!("one of {}", T::VARIANTS.join(", "))))
    }
    Ok(Row {
        scene: f[0].clone(),
        knob: name(f, 1, bad)?,
        samples: int(2)?,
        max_depth: int(3)?,
        sampler: name(f, 4, bad)?,
        ray_offset: name(f, 5, bad)?,
        precision: name(f, 6, bad)?,
        segments: if f[7].is_empty() { None } else { Some(int(7)?) },
        gpu_ms: real(8)?,
        mrays_per_s: real(9)?,
        error: ImageError { rmse: real(10)?, max_abs: real(11)?, flip_mean: real(12)?, frac_over_1_255: real(13)? },
        adapter: f[14].clone(),
    })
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
            sampler: SamplerKind::MultiJittered,
            ray_offset: RayOffset::BookEpsilon,
            precision: Precision::F64,
            segments,
            gpu_ms: 12.345_678_901_234_567,
            mrays_per_s: 0.1 + 0.2,
            error,
            adapter: "llvmpipe (LLVM 15.0.6, 256 bits), Mesa \"22.3.6\"".into(),
        }
    }

    fn same_bits(a: &Row, b: &Row) -> bool {
        let bits = |r: &Row| {
            [r.gpu_ms, r.mrays_per_s, r.error.rmse, r.error.max_abs, r.error.flip_mean, r.error.frac_over_1_255]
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
                ImageError { rmse: 1e-300, max_abs: 5e-324, flip_mean: 0.0, frac_over_1_255: 1.0 / 3.0 },
            ),
            row(
                "plain",
                None,
                ImageError { rmse: -0.0, max_abs: f64::INFINITY, flip_mean: f64::NAN, frac_over_1_255: 1e16 },
            ),
            row(
                "two\nlines",
                Some(24),
                ImageError {
                    rmse: f64::MAX,
                    max_abs: f64::MIN_POSITIVE,
                    flip_mean: 0.009_999_999_999_999_998,
                    frac_over_1_255: 1e-4,
                },
            ),
        ];
        let mut text = Vec::new();
        write(&mut text, &rows).unwrap();
        let text = String::from_utf8(text).unwrap();
        assert!(text.starts_with("scene,knob,samples,max_depth,sampler,ray_offset,precision,segments,gpu_ms,"));
        assert!(text.contains("\"concave, mirror\",segments,16,10,multi_jittered,book_epsilon,f64,384,"), "{text}");
        assert!(text.contains("\nplain,segments,16,10,multi_jittered,book_epsilon,f64,,"), "{text}");
        assert!(text.contains(",\"llvmpipe (LLVM 15.0.6, 256 bits), Mesa \"\"22.3.6\"\"\"\n"), "{text}");
        assert!(text.contains(",1e-300,"), "exponent form for tiny numbers: {text}");

        let back = read(text.as_bytes()).unwrap();
        assert_eq!(back.len(), rows.len());
        for (a, b) in rows.iter().zip(&back) {
            assert!(same_bits(a, b), "{a:?}\n{b:?}");
            assert_eq!((&a.scene, a.segments, &a.adapter, a.knob), (&b.scene, b.segments, &b.adapter, b.knob));
            assert_eq!(
                (a.samples, a.max_depth, a.sampler, a.ray_offset, a.precision),
                (b.samples, b.max_depth, b.sampler, b.ray_offset, b.precision)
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
        let rows =
            vec![row("a", None, ImageError { rmse: 0.5, max_abs: 1.5, flip_mean: 0.25, frac_over_1_255: 0.125 })];
        write_file(&path, &rows).unwrap();
        assert_eq!(read_file(&path).unwrap(), rows);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_input_names_its_line_and_column() {
        let header = COLUMNS.join(",");
        let good = "s,samples,4,3,jittered,error_bound,f32,,1.5,2,0.1,0.2,0.003,0,lavapipe";
        assert_eq!(read(format!("{header}\n{good}\n").as_bytes()).unwrap().len(), 1);

        let err = |body: &str| read(format!("{header}\n{good}\n{body}\n").as_bytes()).unwrap_err().to_string();
        assert_eq!(
            err(&good.replace("jittered", "sobol")),
            "line 3, column sampler: expected one of regular, jittered, multi_jittered, found `sobol`"
        );
        assert_eq!(err(&good.replace(",4,", ",-4,")), "line 3, column samples: expected a whole number, found `-4`");
        assert_eq!(err(&good.replace("1.5", "fast")), "line 3, column gpu_ms: expected a number, found `fast`");
        assert_eq!(err("a,b"), "line 3: expected 15 fields, found 2");
        assert_eq!(err("\"open,b"), "line 3: a quoted field is not closed");
        assert_eq!(err("a\"b,c"), "line 3: a quote inside an unquoted field, or text after a closing quote");
        assert!(matches!(read("scene,knob\n".as_bytes()), Err(CsvError::Header { .. })));
        assert!(matches!(read("".as_bytes()), Err(CsvError::NoHeader)));
    }
}

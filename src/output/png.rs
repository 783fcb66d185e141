//! PNG parts: rows tone-mapped to 8-bit sRGB (or the scene's gamma) and streamed through the
//! `png` crate's stream writer, so the encoder holds only its deflate window; a part's window in
//! a `whitted window` text chunk; and reading a part back for `merge`.

use std::io::Write;
use std::path::Path;

use super::encoder::{Output, RowsIn, TempFile, io_or_encode, stopped};
use super::{FilmError, Window, display};
use crate::scene::{Gamma, Tonemap};

/// The text chunk keyword under which a part records its window (`Window::text`).
pub const WINDOW_KEYWORD: &str = "whitted window";

/// Rows per write: the stream writer filters and deflates what it is given.
const ROWS_PER_WRITE: u32 = 16;

fn png_err(path: &Path, e: png::EncodingError) -> FilmError {
    match e {
        png::EncodingError::IoError(io) => io_or_encode(path, Some(io), String::new()),
        other => io_or_encode(path, None, other.to_string()),
    }
}

/// An 8-bit RGB PNG of `window`'s size, its header written, with the window in a text chunk when
/// it is short of the whole frame.
fn header<'a>(
    out: &'a mut Output,
    window: &Window,
) -> Result<png::Writer<&'a mut std::io::BufWriter<std::fs::File>>, FilmError> {
    let err = |e| png_err(&out.path, e);
    let mut encoder = png::Encoder::new(&mut out.file, window.width, window.height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    // What the `image` crate's PNG encoder chose by default, so files are as small as before.
    encoder.set_compression(png::Compression::Balanced);
    encoder.set_filter(png::Filter::Adaptive);
    if !window.is_full() {
        encoder.add_text_chunk(WINDOW_KEYWORD.into(), window.text()).map_err(err)?;
    }
    encoder.write_header().map_err(err)
}

/// Encodes the window's rows from `rows` into `out`, then closes it.
pub(super) fn encode(
    mut out: Output,
    window: &Window,
    tonemap: Tonemap,
    gamma: Gamma,
    mut rows: RowsIn,
) -> Result<(), FilmError> {
    let path = out.path.clone();
    let err = |e| png_err(&path, e);
    let mut writer = header(&mut out, window)?;
    let mut stream = writer.stream_writer().map_err(err)?;
    let mut bytes = Vec::with_capacity(window.width as usize * 3 * ROWS_PER_WRITE as usize);
    let mut y = window.y0;
    while y < window.y1() {
        let n = ROWS_PER_WRITE.min(window.y1() - y);
        let Some(pixels) = rows.get(y, n) else { return Err(stopped(&path)) };
        bytes.clear();
        bytes.extend(pixels.iter().flat_map(|&c| display(c, tonemap, gamma)));
        stream.write_all(&bytes).map_err(|source| FilmError::Write { path: path.clone(), source })?;
        y += n;
    }
    stream.finish().map_err(err)?;
    writer.finish().map_err(err)?;
    out.close()
}

/// A PNG part's (or a whole image's) window, from its header and text chunks, for `merge`.
pub(super) fn read_window(path: &Path) -> Result<Window, String> {
    read_header(path).map(|(window, _)| window)
}

fn read_header(path: &Path) -> Result<(Window, png::Reader<std::io::BufReader<std::fs::File>>), String> {
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND);
    let reader = decoder.read_info().map_err(|e| format!("not a PNG this can read: {e}"))?;
    let info = reader.info();
    let (width, height) = (info.width, info.height);
    let window = match info.uncompressed_latin1_text.iter().find(|t| t.keyword == WINDOW_KEYWORD) {
        Some(t) => Window::parse(&t.text)?,
        None => Window::full(width, height),
    };
    if (window.width, window.height) != (width, height) {
        return Err(format!("its {width}x{height} pixels do not fill the window {} it records", window.text()));
    }
    let (color, depth) = reader.output_color_type();
    if (color, depth) != (png::ColorType::Rgb, png::BitDepth::Eight) {
        return Err(format!("{color:?} at {depth:?} bits; whitted writes 8-bit RGB"));
    }
    Ok((window, reader))
}

/// A PNG part's (or a whole image's) RGB8 rows, for `merge`.
pub(super) fn read(path: &Path) -> Result<Vec<u8>, String> {
    let (_, mut reader) = read_header(path)?;
    let mut pixels = vec![0; reader.output_buffer_size().ok_or("too large to decode")?];
    reader.next_frame(&mut pixels).map_err(|e| format!("cannot decode: {e}"))?;
    Ok(pixels)
}

/// Writes the whole `frame` to `path` row by row, `row(y, out)` filling each row's 8-bit RGB, as
/// `ImageWriter` writes: into a `TempFile` renamed into place once on disk.
pub(super) fn write_rgb8_rows<E: From<FilmError>>(
    path: &Path,
    frame: Window,
    mut row: impl FnMut(u32, &mut [u8]) -> Result<(), E>,
) -> Result<(), E> {
    let (mut tmp, mut out) = TempFile::create(path)?;
    let err = |e| png_err(path, e);
    let mut writer = header(&mut out, &frame)?;
    let mut stream = writer.stream_writer().map_err(err)?;
    let mut line = vec![0u8; frame.width as usize * 3];
    for y in 0..frame.height {
        row(y, &mut line)?;
        stream.write_all(&line).map_err(|source| FilmError::Write { path: path.to_path_buf(), source })?;
    }
    stream.finish().map_err(err)?;
    writer.finish().map_err(err)?;
    out.close()?;
    Ok(tmp.commit()?)
}

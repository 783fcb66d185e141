//! EXR parts: linear f32 RGB in ZIP-compressed blocks of 16 scanlines, written block by block
//! through the `exr` crate's chunk writer as rows arrive; a part is its window as the data window
//! inside the frame's display window, as OpenEXR defines them. And reading one back for `merge`.

use std::path::Path;

use exr::math::Vec2;
use exr::meta::BlockDescription;
use exr::meta::attribute::{ChannelDescription, IntegerBounds, SampleType};
use exr::meta::header::Header;
use exr::prelude::{Compression, LineOrder};

use super::encoder::{Output, RowsIn, io_or_encode};
use super::{FilmError, Window};

fn exr_err(path: &Path, e: exr::error::Error) -> FilmError {
    match e {
        exr::error::Error::Io(io) => io_or_encode(path, Some(io), String::new()),
        other => io_or_encode(path, None, other.to_string()),
    }
}

/// Encodes the window's rows from `rows` into `out`, then closes it.
pub(super) fn encode(mut out: Output, window: &Window, mut rows: RowsIn) -> Result<(), FilmError> {
    let path = out.path.clone();
    // Channels in the order OpenEXR stores them, by name.
    let channels = ["B", "G", "R"].map(|c| ChannelDescription::new(c, SampleType::F32, true));
    let size = (window.width as usize, window.height as usize);
    let mut header = Header::new("rgb".into(), size, channels.into_iter().collect()).with_encoding(
        Compression::ZIP16,
        BlockDescription::ScanLines,
        LineOrder::Increasing,
    );
    header.own_attributes.layer_name = None;
    header.own_attributes.layer_position = Vec2(window.x0 as i32, window.y0 as i32);
    header.shared_attributes.display_window =
        IntegerBounds::from_dimensions((window.frame_width as usize, window.frame_height as usize));

    let mut stopped = false;
    let written = exr::block::write(&mut out.file, std::iter::once(header).collect(), true, |meta, chunks| {
        use exr::block::writer::ChunksWriter;
        let blocks = meta.collect_ordered_block_data(|block| {
            let (w, h) = (block.pixel_size.x(), block.pixel_size.y());
            let (bx, by) = (block.pixel_position.x(), block.pixel_position.y());
            let mut data = Vec::with_capacity(w * h * 3 * 4);
            match rows.get(window.y0 + by as u32, h as u32) {
                Some(pixels) => {
                    for line in pixels.chunks_exact(window.width as usize) {
                        for channel in [2, 1, 0] {
                            data.extend(line[bx..bx + w].iter().flat_map(|p| p[channel].to_ne_bytes()));
                        }
                    }
                }
                // The render stopped: the block's bytes do not matter, the file is removed.
                None => {
                    stopped = true;
                    data.resize(w * h * 3 * 4, 0);
                }
            }
            data
        });
        chunks.on_progress(|_| {}).compress_all_blocks_parallel(&meta, blocks)
    });
    written.map_err(|e| exr_err(&path, e))?;
    if stopped {
        return Err(super::encoder::stopped(&path));
    }
    out.close()
}

/// An EXR part's (or a whole image's) window, from its header: the data window inside the
/// display window.
pub(super) fn read_window(path: &Path) -> Result<Window, String> {
    let meta =
        exr::meta::MetaData::read_from_file(path, false).map_err(|e| format!("not an EXR this can read: {e}"))?;
    let header = meta.headers.first().ok_or("an EXR without a part")?;
    let display = header.shared_attributes.display_window;
    let (position, size) = (header.own_attributes.layer_position, header.layer_size);
    window_of(display, position, (size.width(), size.height()))
}

fn window_of(display: IntegerBounds, position: Vec2<i32>, (w, h): (usize, usize)) -> Result<Window, String> {
    let corner = |v: i32| u32::try_from(v).map_err(|_| format!("its data window starts at {v}, before the frame"));
    let (x0, y0) = (corner(position.x() - display.position.x())?, corner(position.y() - display.position.y())?);
    let (fw, fh) = (display.size.width() as u32, display.size.height() as u32);
    Window::crop(x0, y0, x0 + w as u32, y0 + h as u32, fw, fh).map_err(|e| format!("its data window {e}"))
}

/// An EXR part's (or a whole image's) linear RGB pixels, in its window's row order, for `merge`.
pub(super) fn read(path: &Path) -> Result<Vec<[f32; 3]>, String> {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgb_channels(
            |size, _| (size.width(), vec![[0f32; 3]; size.area()]),
            |(width, pixels), pos, (r, g, b): (f32, f32, f32)| pixels[pos.y() * *width + pos.x()] = [r, g, b],
        )
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| format!("not an RGB EXR this can read: {e}"))?;
    Ok(image.layer_data.channel_data.pixels.1)
}

//! The report's contact sheet: each configuration's image beside its FLIP error map, labelled,
//! in a grid, so a reader sees what each number in the table looks like.

use std::path::Path;

use image::RgbImage;
use plotters::prelude::*;

use super::plot::{FAMILY, PlotError, draw_err, register_font};

/// Tiles per row of the sheet.
const COLUMNS: u32 = 4;
/// Pixels between tiles, and the label strip above each.
const GAP: u32 = 6;
const LABEL: u32 = 18;

/// One tile: its label, the tone-mapped image and its error map (the same size).
pub struct Tile {
    pub label: String,
    pub image: RgbImage,
    pub error_map: RgbImage,
}

/// Writes the tiles as one PNG at `path`: rows of `COLUMNS` tiles, each image with its error map
/// to the right and its label above, on white.
pub fn contact_sheet(tiles: &[Tile], path: &Path) -> Result<(), PlotError> {
    register_font()?;
    let Some(first) = tiles.first() else {
        return Err(PlotError::NoData { plot: "contact sheet", metric: "images" });
    };
    let (iw, ih) = first.image.dimensions();
    let tile_w = 2 * iw + GAP;
    let tile_h = ih + LABEL;
    let cols = COLUMNS.min(tiles.len() as u32);
    let rows = (tiles.len() as u32).div_ceil(cols);
    let (w, h) = (cols * (tile_w + GAP) + GAP, rows * (tile_h + GAP) + GAP);
    let mut sheet = RgbImage::from_pixel(w, h, image::Rgb([255, 255, 255]));
    for (i, t) in tiles.iter().enumerate() {
        let (x0, y0) = (GAP + (i as u32 % cols) * (tile_w + GAP), GAP + (i as u32 / cols) * (tile_h + GAP) + LABEL);
        for (img, dx) in [(&t.image, 0), (&t.error_map, iw + GAP)] {
            if img.dimensions() != (iw, ih) {
                return Err(PlotError::Draw(format!("{}: tiles of different sizes", t.label)));
            }
            image::imageops::replace(&mut sheet, img, (x0 + dx) as i64, y0 as i64);
        }
    }
    let mut buffer = sheet.into_raw();
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        let style = TextStyle::from((FAMILY, 13)).color(&BLACK);
        for (i, t) in tiles.iter().enumerate() {
            let (x0, y0) = (GAP + (i as u32 % cols) * (tile_w + GAP), GAP + (i as u32 / cols) * (tile_h + GAP));
            root.draw_text(&t.label, &style, (x0 as i32, y0 as i32 + 2)).map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    let img = RgbImage::from_raw(w, h, buffer).expect("the buffer is width * height RGB pixels");
    img.save_with_format(path, image::ImageFormat::Png)
        .map_err(|source| PlotError::Write { path: path.to_path_buf(), source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sheet_holds_every_tile_and_its_label() {
        let dir = std::env::temp_dir().join(format!("whitted-sheet-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let tile = |v: u8| Tile {
            label: format!("tile {v}"),
            image: RgbImage::from_pixel(20, 10, image::Rgb([v, 0, 0])),
            error_map: RgbImage::from_pixel(20, 10, image::Rgb([0, 0, v])),
        };
        let path = dir.join("sheet.png");
        contact_sheet(&[tile(200), tile(100), tile(50), tile(25), tile(12)], &path).unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        // Four tiles a row, two rows.
        assert_eq!(img.dimensions(), (GAP + 4 * (2 * 20 + GAP + GAP), GAP + 2 * (10 + LABEL + GAP)));
        // The fifth tile's image and map are where the layout puts them.
        let (x0, y0) = (GAP, GAP + (10 + LABEL + GAP) + LABEL);
        assert_eq!(img.get_pixel(x0 + 3, y0 + 3).0, [12, 0, 0]);
        assert_eq!(img.get_pixel(x0 + 20 + GAP + 3, y0 + 3).0, [0, 0, 12]);
        // Some label text was drawn in the first strip (dark pixels on the white).
        let dark = (0..40).flat_map(|x| (GAP..GAP + LABEL).map(move |y| (GAP + x, y)));
        assert!(dark.into_iter().any(|(x, y)| img.get_pixel(x, y).0[0] < 128), "no label drawn");
        assert!(contact_sheet(&[], &path).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}

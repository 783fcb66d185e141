//! The report's contact sheet: each configuration's image beside its FLIP error map, labelled,
//! in a grid, with the maps' colour scale below it, so a reader sees what each number in the
//! table looks like and can read an error off a map.

use std::path::Path;

use image::RgbImage;
use plotters::prelude::*;

use super::metrics::FlipMap;
use super::plot::{FAMILY, PlotError, draw_err, register_font};

/// Tiles per row of the sheet.
const COLUMNS: u32 = 4;
/// Pixels between tiles, and the label strip above each.
const GAP: u32 = 6;
const LABEL: u32 = 18;
/// The legend strip below the grid: the word `FLIP` in `SCALE_CAPTION` pixels, then the colour
/// bar, `SCALE_BAR` pixels high, from 0 at its left end to 1 at its right, with `0` and `1`
/// written under its ends and room for the `1` after it.
const SCALE: u32 = 30;
const SCALE_CAPTION: u32 = 34;
const SCALE_BAR: u32 = 10;
const SCALE_END: u32 = 12;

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
    let (w, grid_h) = (cols * (tile_w + GAP) + GAP, rows * (tile_h + GAP) + GAP);
    let h = grid_h + SCALE;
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
    let bar = scale_bar(w, grid_h);
    let colours = FlipMap::scale(bar.width);
    for y in bar.y..bar.y + SCALE_BAR {
        for x in 0..bar.width {
            sheet.put_pixel(bar.x + x, y, *colours.get_pixel(x, 0));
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
        let (bx, by, bw) = (bar.x as i32, bar.y as i32, bar.width as i32);
        root.draw_text("FLIP", &style, (GAP as i32, by - 2)).map_err(draw_err)?;
        let below = by + SCALE_BAR as i32 + 2;
        root.draw_text("0", &style, (bx, below)).map_err(draw_err)?;
        root.draw_text("1", &style, (bx + bw - 7, below)).map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    let img = RgbImage::from_raw(w, h, buffer).expect("the buffer is width * height RGB pixels");
    img.save_with_format(path, image::ImageFormat::Png)
        .map_err(|source| PlotError::Write { path: path.to_path_buf(), source })
}

/// Where the colour bar goes on a sheet `width` wide whose grid of tiles is `grid_h` high: after
/// the caption, to the right edge less a gap and the room for the `1`, a gap below the grid.
struct Bar {
    x: u32,
    y: u32,
    width: u32,
}

fn scale_bar(width: u32, grid_h: u32) -> Bar {
    let x = GAP + SCALE_CAPTION;
    Bar { x, y: grid_h + 2, width: width.saturating_sub(x + GAP + SCALE_END).max(2) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;

    /// The size of every test tile's image and error map.
    const IMAGE: (u32, u32) = (20, 10);

    /// Tile `i`, its image and error map flat colours of their own: no other tile, no label and
    /// not the background has them.
    fn tile(i: u8) -> Tile {
        let flat = |c: [u8; 3]| RgbImage::from_pixel(IMAGE.0, IMAGE.1, Rgb(c));
        Tile { label: format!("tile {i}"), image: flat([40 + 40 * i, 200, 0]), error_map: flat([0, 40 + 40 * i, 200]) }
    }

    /// Writes the sheet of `tiles` and reads the PNG back.
    fn sheet(tiles: &[Tile], name: &str) -> RgbImage {
        let path = std::env::temp_dir().join(format!("whitted-sheet-{}-{name}.png", std::process::id()));
        contact_sheet(tiles, &path).unwrap();
        let img = image::open(&path).unwrap().into_rgb8();
        std::fs::remove_file(&path).unwrap();
        img
    }

    /// The top left corner of cell `i`, as the layout states it: row `i / COLUMNS`, column
    /// `i % COLUMNS`, each cell an image and its map side by side with a gap between (and one
    /// after), the label strip above them (and a gap below), the first a gap in from the edges.
    fn cell(i: u32) -> (u32, u32) {
        let (w, h) = (2 * IMAGE.0 + 2 * GAP, LABEL + IMAGE.1 + GAP);
        (GAP + (i % COLUMNS) * w, GAP + (i / COLUMNS) * h)
    }

    /// Whether every pixel of the `w` x `h` rectangle at `(x, y)` passes `test`.
    fn all(img: &RgbImage, (x, y): (u32, u32), (w, h): (u32, u32), test: impl Fn(Rgb<u8>) -> bool) -> bool {
        (y..y + h).all(|y| (x..x + w).all(|x| test(*img.get_pixel(x, y))))
    }

    /// What is wrong with `img` as the sheet of `tiles`, in words; empty when nothing is. In each
    /// of the tiles' cells: the image, all of it its colour, below the label strip; the error map,
    /// all its colour, a gap to its right, and white between them; in the strip, dark text
    /// beginning at the cell's left and no colour of any tile's. The cells after the last tile
    /// are white.
    fn problems(img: &RgbImage, tiles: &[Tile]) -> Vec<String> {
        let white = |p: Rgb<u8>| p == Rgb([255, 255, 255]);
        let colours: Vec<Rgb<u8>> =
            tiles.iter().flat_map(|t| [*t.image.get_pixel(0, 0), *t.error_map.get_pixel(0, 0)]).collect();
        let mut wrong = Vec::new();
        for (i, t) in tiles.iter().enumerate() {
            let (x, y) = cell(i as u32);
            let below = y + LABEL;
            let (image, map) = (*t.image.get_pixel(0, 0), *t.error_map.get_pixel(0, 0));
            if !all(img, (x, below), IMAGE, |p| p == image) {
                wrong.push(format!("tile {i}: its image is not at ({x}, {below})"));
            }
            if !all(img, (x + IMAGE.0 + GAP, below), IMAGE, |p| p == map) {
                wrong.push(format!("tile {i}: its error map is not to the right of its image"));
            }
            if !all(img, (x + IMAGE.0, below), (GAP, IMAGE.1), white) {
                wrong.push(format!("tile {i}: no white gap between the image and its map"));
            }
            if !all(img, (x, y), (2 * IMAGE.0 + GAP, LABEL), |p| !colours.contains(&p)) {
                wrong.push(format!("tile {i}: a tile's colour in the label strip"));
            }
            let dark = |p: Rgb<u8>| p.0.iter().all(|&c| c < 128);
            let text =
                (y..below).flat_map(|y| (x..x + 12).map(move |x| (x, y))).filter(|&(x, y)| dark(*img.get_pixel(x, y)));
            if text.count() < 10 {
                wrong.push(format!("tile {i}: no label at the left of its strip"));
            }
        }
        for i in tiles.len() as u32..tiles.len().div_ceil(COLUMNS as usize) as u32 * COLUMNS {
            if !all(img, cell(i), (2 * IMAGE.0 + GAP, LABEL + IMAGE.1), white) {
                wrong.push(format!("cell {i}, after the last tile, is not empty"));
            }
        }
        wrong
    }

    /// Five tiles of distinct flat colours make a sheet of two rows (four tiles, then one and
    /// three empty cells), each image and map where the layout says, whole and in its own
    /// colour, and each label in its own strip. Controls: the sheet with tiles 1 and 2 swapped,
    /// read as the sheet of the tiles in order, has both misplaced and nothing else; a tile whose
    /// label is empty is reported as unlabelled.
    #[test]
    fn each_tile_its_map_and_its_label_are_where_the_layout_puts_them() {
        let tiles: Vec<Tile> = (0..5).map(tile).collect();
        let img = sheet(&tiles, "sheet");
        assert_eq!(img.dimensions(), (GAP + 4 * (2 * IMAGE.0 + 2 * GAP), GAP + 2 * (LABEL + IMAGE.1 + GAP) + SCALE));
        assert_eq!(problems(&img, &tiles), Vec::<String>::new());

        let swapped: Vec<Tile> = [0, 2, 1, 3, 4].into_iter().map(tile).collect();
        let found = problems(&sheet(&swapped, "swapped"), &tiles);
        let misplaced =
            |i: usize| format!("tile {i}: its image is not at ({}, {})", cell(i as u32).0, cell(i as u32).1 + LABEL);
        assert_eq!(found.len(), 4, "{found:?}");
        assert!(found.contains(&misplaced(1)) && found.contains(&misplaced(2)), "{found:?}");

        let mut unlabelled: Vec<Tile> = (0..5).map(tile).collect();
        unlabelled[3].label.clear();
        assert_eq!(
            problems(&sheet(&unlabelled, "unlabelled"), &unlabelled),
            ["tile 3: no label at the left of its strip"]
        );
    }

    /// Below the grid, the colour bar is FLIP's scale as the maps use it, from 0 at its left to 1
    /// at its right, with `0` and `1` written under its ends and `FLIP` before it. Control: the
    /// same bar read against the scale reversed does not match (the check sees orientation).
    #[test]
    fn the_sheet_shows_the_maps_colour_scale_from_0_to_1() {
        let tiles: Vec<Tile> = (0..5).map(tile).collect();
        let img = sheet(&tiles, "scale");
        let grid_h = GAP + 2 * (LABEL + IMAGE.1 + GAP);
        let bar = scale_bar(img.width(), grid_h);
        assert!(bar.width > 100, "the five-tile sheet's bar is {} px", bar.width);
        let scale = FlipMap::scale(bar.width);
        let matches = |reversed: bool| {
            (0..bar.width).all(|x| {
                let want = *scale.get_pixel(if reversed { bar.width - 1 - x } else { x }, 0);
                (bar.y..bar.y + SCALE_BAR).all(|y| *img.get_pixel(bar.x + x, y) == want)
            })
        };
        assert!(matches(false), "the bar is not FLIP's scale from 0 to 1");
        assert!(!matches(true), "control: the reversed scale matches too");
        let (first, last) = (scale.get_pixel(0, 0).0, scale.get_pixel(bar.width - 1, 0).0);
        assert!(first.iter().all(|&c| c < 10), "0 is black in magma: {first:?}");
        assert!(last.iter().map(|&c| u32::from(c)).sum::<u32>() > 600, "1 is pale yellow in magma: {last:?}");
        let dark_in = |x0: u32, y0: u32, w: u32, h: u32| {
            (y0..y0 + h)
                .flat_map(|y| (x0..x0 + w).map(move |x| (x, y)))
                .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 128))
                .count()
        };
        let below = bar.y + SCALE_BAR + 2;
        assert!(dark_in(bar.x, below, 8, 14) >= 5, "no 0 under the bar's left end");
        assert!(dark_in(bar.x + bar.width - 8, below, 8, 14) >= 3, "no 1 under the bar's right end");
        assert!(dark_in(GAP, bar.y - 2, SCALE_CAPTION - 4, 14) >= 15, "no caption before the bar");
        assert!(dark_in(bar.x + 20, below, bar.width - 40, 14) == 0, "control: text where none is written");
    }

    /// No tiles, or tiles of different sizes, are an error, not an empty or garbled sheet.
    #[test]
    fn a_sheet_of_nothing_or_of_mismatched_tiles_is_an_error() {
        let path = std::env::temp_dir().join(format!("whitted-sheet-{}-bad.png", std::process::id()));
        assert!(matches!(contact_sheet(&[], &path), Err(PlotError::NoData { .. })));
        let mut odd = tile(1);
        odd.error_map = RgbImage::new(IMAGE.0 + 1, IMAGE.1);
        assert!(matches!(contact_sheet(&[tile(0), odd], &path), Err(PlotError::Draw(_))));
        assert!(!path.exists());
    }
}

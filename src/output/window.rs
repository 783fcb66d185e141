//! The rectangle of the frame a render covers: all of it, a crop, or one of N bands.

/// A rectangle of a `frame_width` x `frame_height` frame, in pixels from its top-left corner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Window {
    /// Left column, inclusive.
    pub x0: u32,
    /// Top row, inclusive.
    pub y0: u32,
    /// Columns in the window (at least 1).
    pub width: u32,
    /// Rows in the window (at least 1).
    pub height: u32,
    /// The whole frame's width: the camera's image plane is this wide whatever the window.
    pub frame_width: u32,
    /// The whole frame's height.
    pub frame_height: u32,
}

impl Window {
    /// The whole `width` x `height` frame.
    pub fn full(width: u32, height: u32) -> Window {
        Window { x0: 0, y0: 0, width, height, frame_width: width, frame_height: height }
    }

    /// Columns `x0..x1` and rows `y0..y1` (ends exclusive) of the frame, or why not: empty, or
    /// reaching past the frame.
    pub fn crop(x0: u32, y0: u32, x1: u32, y1: u32, frame_width: u32, frame_height: u32) -> Result<Window, String> {
        if x1 <= x0 || y1 <= y0 {
            return Err(format!("{x0},{y0},{x1},{y1} is empty: X1 must exceed X0 and Y1 must exceed Y0"));
        }
        if x1 > frame_width || y1 > frame_height {
            return Err(format!("{x0},{y0},{x1},{y1} reaches past the {frame_width}x{frame_height} frame"));
        }
        Ok(Window { x0, y0, width: x1 - x0, height: y1 - y0, frame_width, frame_height })
    }

    /// The `index`-th (from 1) of `count` bands of whole rows that together cover the frame,
    /// their heights differing by at most one row: what a job array's task renders.
    pub fn band(index: u32, count: u32, frame_width: u32, frame_height: u32) -> Result<Window, String> {
        if count == 0 || index == 0 || index > count {
            return Err(format!("{index}/{count}: I must be 1 to N (the first of four bands is 1/4)"));
        }
        if count > frame_height {
            return Err(format!(
                "{index}/{count}: the frame has only {frame_height} rows to share among {count} bands"
            ));
        }
        let row = |i: u32| (frame_height as u64 * i as u64 / count as u64) as u32;
        let (y0, y1) = (row(index - 1), row(index));
        Ok(Window { x0: 0, y0, width: frame_width, height: y1 - y0, frame_width, frame_height })
    }

    /// Whether the window is the whole frame.
    pub fn is_full(&self) -> bool {
        *self == Window::full(self.frame_width, self.frame_height)
    }

    /// The column after the window's last.
    pub fn x1(&self) -> u32 {
        self.x0 + self.width
    }

    /// The row after the window's last.
    pub fn y1(&self) -> u32 {
        self.y0 + self.height
    }

    /// Pixels in the window.
    pub fn pixels(&self) -> u64 {
        self.width as u64 * self.height as u64
    }

    /// How a part records its window in a PNG text chunk (`X0,Y0,X1,Y1 of WxH`, the `--crop`
    /// syntax and the frame), read back by `parse`.
    pub fn text(&self) -> String {
        format!("{},{},{},{} of {}x{}", self.x0, self.y0, self.x1(), self.y1(), self.frame_width, self.frame_height)
    }

    /// The window `text` wrote, or why the text is not one.
    pub fn parse(text: &str) -> Result<Window, String> {
        let bad = || format!("`{text}` is not a window (X0,Y0,X1,Y1 of WIDTHxHEIGHT)");
        let (corners, frame) = text.split_once(" of ").ok_or_else(bad)?;
        let c: Vec<u32> = corners.split(',').map(|v| v.trim().parse()).collect::<Result<_, _>>().map_err(|_| bad())?;
        let (w, h) = frame.split_once('x').ok_or_else(bad)?;
        let (w, h) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
        match c[..] {
            [x0, y0, x1, y1] => Window::crop(x0, y0, x1, y1, w, h),
            _ => Err(bad()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_cover_the_frame_once_and_differ_by_at_most_a_row() {
        for (h, n) in [(7, 3), (100, 7), (5, 5), (64, 1)] {
            let bands: Vec<Window> = (1..=n).map(|i| Window::band(i, n, 9, h).unwrap()).collect();
            assert_eq!(bands[0].y0, 0);
            assert_eq!(bands[n as usize - 1].y1(), h);
            for pair in bands.windows(2) {
                assert_eq!(pair[0].y1(), pair[1].y0);
            }
            let (lo, hi) = (bands.iter().map(|b| b.height).min(), bands.iter().map(|b| b.height).max());
            assert!(hi.unwrap() - lo.unwrap() <= 1 && lo.unwrap() >= 1, "{bands:?}");
        }
        assert!(Window::band(0, 4, 9, 9).is_err());
        assert!(Window::band(5, 4, 9, 9).is_err());
        assert!(Window::band(1, 10, 9, 9).is_err());
    }

    #[test]
    fn a_window_survives_its_text_and_bad_text_is_refused() {
        let w = Window::crop(3, 4, 10, 12, 16, 20).unwrap();
        assert_eq!(Window::parse(&w.text()), Ok(w));
        assert_eq!(w.text(), "3,4,10,12 of 16x20");
        assert!(Window::full(16, 20).is_full() && !w.is_full());
        for bad in ["3,4,10 of 16x20", "3,4,10,12", "3,4,10,12 of 16", "3,4,2,12 of 16x20", "0,0,17,1 of 16x20"] {
            assert!(Window::parse(bad).is_err(), "{bad}");
        }
    }
}

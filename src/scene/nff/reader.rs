//! The NFF reader's state, and its cursor over the file's words: each read takes one number,
//! point, colour or integer, or says which word is wrong and why.

use glam::DVec3;

use crate::scene::LoadOptions;
use crate::scene::error::{SceneError, SourceMap};
use crate::scene::types::*;

pub(super) type R<T> = Result<T, SceneError>;

/// One word of the file: its text, byte offset, line (from 1), and whether it starts its line.
#[derive(Clone, Copy)]
pub(super) struct Word<'a> {
    pub(super) text: &'a str,
    pub(super) at: usize,
    pub(super) line: usize,
    pub(super) first: bool,
}

/// The words of `text`, comments left out.
pub(super) fn words(text: &str) -> Vec<Word<'_>> {
    let mut out = Vec::new();
    let mut offset = 0;
    for (n, line) in text.split('\n').enumerate() {
        // A word that starts with `#` comments out the rest of its line.
        let words = crate::scene::words::words(line.as_bytes()).take_while(|(_, w)| w[0] != b'#');
        for (k, (start, w)) in words.enumerate() {
            let text = &line[start..start + w.len()];
            out.push(Word { text, at: offset + start, line: n + 1, first: k == 0 });
        }
        offset += line.len() + 1;
    }
    out
}

/// What the `v` entity gave.
#[derive(Clone, Copy)]
pub(super) struct View {
    pub(super) from: DVec3,
    pub(super) at: DVec3,
    pub(super) up: DVec3,
    pub(super) angle: f64,
    pub(super) width: u32,
    pub(super) height: u32,
}

/// One `l`: position, and colour if the file gives one.
pub(super) struct NffLight {
    pub(super) position: DVec3,
    pub(super) color: Option<DVec3>,
}

/// The reader's state: the words, where it is, and what it has built so far.
pub(super) struct Reader<'a> {
    pub(super) src: SourceMap<'a>,
    pub(super) words: Vec<Word<'a>>,
    pub(super) pos: usize,
    pub(super) options: LoadOptions,
    pub(super) background: DVec3,
    /// The view and its `v` word.
    pub(super) view: Option<(View, Word<'a>)>,
    pub(super) lights: Vec<NffLight>,
    pub(super) materials: Vec<Material>,
    /// The material of the last `f`, which the objects after it take.
    pub(super) fill: Option<u32>,
    pub(super) spheres: Vec<Sphere>,
    /// The exact open cylinders of `c` entities with equal radii.
    pub(super) quadrics: Vec<Quadric>,
    pub(super) triangles: Vec<Triangle>,
    pub(super) cones: usize,
    /// Objects with no area at all (every triangle degenerate), and the first one's line.
    pub(super) empty: (usize, Option<usize>),
    /// Polygons whose outlines cross themselves, and the first one's line.
    pub(super) not_simple: (usize, Option<usize>),
}

pub(super) fn is_number(w: &Word) -> bool {
    w.text.parse::<f64>().is_ok()
}

impl<'a> Reader<'a> {
    pub(super) fn error(&self, w: &Word, field: &str, message: impl Into<String>) -> SceneError {
        self.src.error(w.at..w.at + w.text.len(), field, message)
    }

    pub(super) fn error_at_end(&self, field: &str, message: impl Into<String>) -> SceneError {
        self.src.error(self.src.text.len()..self.src.text.len(), field, message)
    }

    pub(super) fn peek(&self) -> Option<Word<'a>> {
        self.words.get(self.pos).copied()
    }

    /// The next word as a finite number; `what` names it in the error where it is not one.
    pub(super) fn number(&mut self, field: &str, what: &dyn Fn() -> String) -> R<f64> {
        let Some(w) = self.peek() else {
            return Err(self.error_at_end(field, format!("the file ends where {} should be", what())));
        };
        let Ok(x) = w.text.parse::<f64>() else {
            return Err(self.error(&w, field, format!("expected {}, found `{}`", what(), w.text)));
        };
        if !x.is_finite() {
            return Err(self.error(&w, field, format!("{} must be a finite number, got `{}`", what(), w.text)));
        }
        self.pos += 1;
        Ok(x)
    }

    /// Three numbers, named `what`'s x, y, z (or `names`).
    pub(super) fn triple(&mut self, field: &str, what: &str, names: [&str; 3]) -> R<DVec3> {
        let mut v = [0.0; 3];
        for (x, name) in v.iter_mut().zip(names) {
            *x = self.number(field, &|| format!("{what} {name}"))?;
        }
        Ok(DVec3::from_array(v))
    }

    pub(super) fn point(&mut self, field: &str, what: &str) -> R<DVec3> {
        self.triple(field, what, ["x", "y", "z"])
    }

    /// A colour: three numbers, none negative.
    pub(super) fn color(&mut self, field: &str, what: &str) -> R<DVec3> {
        let start = self.pos;
        let c = self.triple(field, what, ["red", "green", "blue"])?;
        if c.min_element() < 0.0 {
            let w = self.words[start + (0..3).find(|&i| c[i] < 0.0).unwrap()];
            return Err(self.error(&w, field, format!("{what} components must not be negative, got {}", w.text)));
        }
        Ok(c)
    }

    /// A number that must not be negative.
    pub(super) fn nonneg(&mut self, field: &str, what: &str) -> R<f64> {
        let x = self.number(field, &|| what.to_string())?;
        if x < 0.0 {
            let w = self.words[self.pos - 1];
            return Err(self.error(&w, field, format!("{what} must not be negative, got {}", w.text)));
        }
        Ok(x)
    }

    /// The next word as an integer in `lo..=hi`.
    pub(super) fn integer(&mut self, field: &str, what: &str, lo: i64, hi: i64) -> R<i64> {
        let Some(w) = self.peek() else {
            return Err(self.error_at_end(field, format!("the file ends where {what} should be")));
        };
        let Ok(x) = w.text.parse::<i64>() else {
            return Err(self.error(&w, field, format!("{what} must be an integer, found `{}`", w.text)));
        };
        if x < lo || x > hi {
            return Err(self.error(&w, field, format!("{what} must lie in {lo}..={hi}, got {x}")));
        }
        self.pos += 1;
        Ok(x)
    }
}

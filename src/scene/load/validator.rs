//! The TOML loader's state and its checks of single values, each of which names the field it
//! checks when the value is wrong.

use std::collections::BTreeMap;
use std::ops::Range;

use glam::DVec3;
use toml::de::{DeTable, DeValue};

use crate::scene::LoadOptions;
use crate::scene::error::{SceneError, SourceMap};
use crate::scene::keys::{KeyTable, TableType};
use crate::scene::raw::S;

/// A key as written in the file, with its span.
pub(super) type Key = (String, Range<usize>);

/// The keys written in each object and material table, in the order they appear. The typed
/// tables (`RawObject`, `RawMaterial`) cannot report keys they do not know, and which keys are
/// valid depends on the table's `type`, so the loader checks these against `scene::keys`.
#[derive(Default)]
pub(super) struct WrittenKeys {
    pub(super) objects: Vec<Vec<Key>>,
    pub(super) materials: BTreeMap<String, Vec<Key>>,
}

impl WrittenKeys {
    pub(super) fn of(doc: &DeTable) -> WrittenKeys {
        fn keys(v: &DeValue) -> Vec<Key> {
            let DeValue::Table(t) = v else { return Vec::new() };
            let mut out: Vec<Key> = t.iter().map(|(k, _)| (k.get_ref().to_string(), k.span())).collect();
            out.sort_by_key(|(_, span)| span.start);
            out
        }
        let mut w = WrittenKeys::default();
        if let Some(DeValue::Array(a)) = doc.get("objects").map(|v| v.get_ref()) {
            w.objects = a.iter().map(|o| keys(o.get_ref())).collect();
        }
        if let Some(DeValue::Table(t)) = doc.get("materials").map(|v| v.get_ref()) {
            w.materials = t.iter().map(|(name, m)| (name.get_ref().to_string(), keys(m.get_ref()))).collect();
        }
        w
    }
}

/// The TOML loader's state: the source for errors, the keys as written, the options, and the
/// warnings so far. The checks of single values are here; the tables (`load`) and the objects
/// (`objects`) are read in files of their own.
pub(super) struct Validator<'a> {
    pub(super) src: SourceMap<'a>,
    pub(super) written: WrittenKeys,
    pub(super) options: LoadOptions,
    /// Warnings about values that load but are probably not what was meant (`kr` above 1),
    /// for `Scene::warnings`.
    pub(super) warnings: std::cell::RefCell<Vec<String>>,
}

pub(super) type R<T> = Result<T, SceneError>;

impl Validator<'_> {
    pub(super) fn err(&self, span: Range<usize>, field: &str, msg: impl Into<String>) -> SceneError {
        self.src.error(span, field, msg)
    }

    /// Rejects the first key in `written` that `table` does not list for `kind`, at the key.
    pub(super) fn check_keys<T: TableType>(
        &self,
        table: &KeyTable<T>,
        kind: T,
        written: Option<&Vec<Key>>,
        field: &str,
    ) -> R<()> {
        for (key, span) in written.into_iter().flatten() {
            table.check(kind, key).map_err(|msg| self.err(span.clone(), field, msg))?;
        }
        Ok(())
    }

    /// The `type` of a table of `table` (`field`, `{field}.type` in messages): missing, or
    /// unknown, is an error listing its types.
    pub(super) fn table_type<T: TableType>(
        &self,
        table: &KeyTable<T>,
        kind: &S<String>,
        span: Range<usize>,
        field: &str,
    ) -> R<T> {
        let Some(kind) = kind else {
            let types = table.type_names().join(" | ");
            return Err(self.err(span, &format!("{field}.type"), format!("missing `type` ({types})")));
        };
        let name = kind.get_ref();
        name.parse().map_err(|_| self.one_of(kind.span(), &format!("{field}.type"), name, &table.type_names()))
    }

    // ---- value helpers: each checks one kind of value and names the field on failure ----

    pub(super) fn one_of(&self, span: Range<usize>, field: &str, got: &str, options: &[&str]) -> SceneError {
        self.err(span, field, format!("unknown value \"{got}\" (expected one of: {})", options.join(", ")))
    }

    pub(super) fn int(&self, v: &S<i64>, field: &str, lo: i64, hi: i64) -> R<Option<i64>> {
        let Some(s) = v else { return Ok(None) };
        let x = *s.get_ref();
        if x < lo || x > hi {
            let what = if lo == 1 && x <= 0 {
                format!("must be at least 1, got {x}")
            } else {
                format!("must lie in {lo}..={hi}, got {x}")
            };
            return Err(self.err(s.span(), field, what));
        }
        Ok(Some(x))
    }

    pub(super) fn num(&self, v: &S<f64>, field: &str) -> R<Option<f64>> {
        let Some(s) = v else { return Ok(None) };
        let x = *s.get_ref();
        if !x.is_finite() {
            return Err(self.err(s.span(), field, format!("must be a finite number, got {x}")));
        }
        Ok(Some(x))
    }

    pub(super) fn nonneg(&self, v: &S<f64>, field: &str) -> R<Option<f64>> {
        let x = self.num(v, field)?;
        if let (Some(x), Some(s)) = (x, v)
            && x < 0.0
        {
            return Err(self.err(s.span(), field, format!("must not be negative, got {x}")));
        }
        Ok(x)
    }

    pub(super) fn positive(&self, v: &S<f64>, field: &str) -> R<Option<f64>> {
        let x = self.num(v, field)?;
        if let (Some(x), Some(s)) = (x, v)
            && x <= 0.0
        {
            return Err(self.err(s.span(), field, format!("must be positive, got {x}")));
        }
        Ok(x)
    }

    pub(super) fn vec3(&self, v: &S<Vec<f64>>, field: &str) -> R<Option<DVec3>> {
        let Some(s) = v else { return Ok(None) };
        let a = s.get_ref();
        if a.len() != 3 {
            return Err(self.err(s.span(), field, format!("must be a list of 3 numbers, got {}", a.len())));
        }
        if a.iter().any(|x| !x.is_finite()) {
            return Err(self.err(s.span(), field, "components must be finite numbers"));
        }
        Ok(Some(DVec3::new(a[0], a[1], a[2])))
    }

    pub(super) fn color(&self, v: &S<Vec<f64>>, field: &str) -> R<Option<DVec3>> {
        let c = self.vec3(v, field)?;
        if let (Some(c), Some(s)) = (c, v)
            && c.min_element() < 0.0
        {
            return Err(self.err(s.span(), field, "colour components must not be negative"));
        }
        Ok(c)
    }

    /// A filter colour: each component in [0, 1] (a filter above 1 would add light with every
    /// unit of distance, without bound).
    pub(super) fn filter(&self, v: &S<Vec<f64>>, field: &str) -> R<Option<DVec3>> {
        let c = self.color(v, field)?;
        if let (Some(c), Some(s)) = (c, v)
            && c.max_element() > 1.0
        {
            return Err(self.err(s.span(), field, "filter components must lie in [0, 1]"));
        }
        Ok(c)
    }

    pub(super) fn req_vec3(&self, v: &S<Vec<f64>>, field: &str, table: Range<usize>) -> R<DVec3> {
        self.vec3(v, field)?.ok_or_else(|| self.missing(table, field))
    }

    pub(super) fn req_unit(&self, v: &S<Vec<f64>>, field: &str, table: Range<usize>) -> R<DVec3> {
        let x = self.req_vec3(v, field, table)?;
        if x.length() == 0.0 {
            return Err(self.err(v.as_ref().unwrap().span(), field, "is the zero vector: it has no direction"));
        }
        Ok(x.normalize())
    }

    pub(super) fn req_num(&self, v: &S<f64>, field: &str, table: Range<usize>) -> R<f64> {
        self.num(v, field)?.ok_or_else(|| self.missing(table, field))
    }

    pub(super) fn req_positive(&self, v: &S<f64>, field: &str, table: Range<usize>) -> R<f64> {
        self.positive(v, field)?.ok_or_else(|| self.missing(table, field))
    }

    /// A value of one of the scene's enums, by its one spelling; an unknown one is an error at
    /// the value listing the spellings.
    pub(super) fn spelled<T: std::str::FromStr + strum::VariantNames>(
        &self,
        v: &toml::Spanned<String>,
        field: &str,
    ) -> R<T> {
        v.get_ref().parse().map_err(|_| self.one_of(v.span(), field, v.get_ref(), T::VARIANTS))
    }

    pub(super) fn missing(&self, table: Range<usize>, field: &str) -> SceneError {
        let key = field.rsplit('.').next().unwrap_or(field);
        self.err(table, field, format!("missing `{key}`"))
    }
}

pub(super) fn field_span<T>(v: &S<T>, table: &Range<usize>) -> Range<usize> {
    v.as_ref().map_or(table.clone(), |s| s.span())
}

//! The library side of `whitted accuracy`: what a configuration's image misses against a
//! converged reference (`metrics`), the table of every configuration measured (`csv`), which of
//! them are worth their time (`pareto`), and the report's plots (`plot`). Nothing here renders or
//! times anything; the command feeds it films and timings.

pub mod csv;
pub mod metrics;
pub mod pareto;
pub mod plot;
pub mod reference;
pub mod report;
pub mod run;
pub mod sheet;
pub mod sweep;

pub use csv::{Knob, Precision, Row};
pub use metrics::{FlipMap, ImageError, Metric, MetricsError, image_error, image_error_with_map};
pub use pareto::{Recommendation, pareto_front, recommend};

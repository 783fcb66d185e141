//! `whitted accuracy` beside its command line (`cli::accuracy`): what a configuration's image
//! misses against a converged reference (`metrics`), the table of every configuration measured
//! (`csv`), what the peer renderers' images miss against the same reference (`peers`), which of them are worth their time (`pareto`) and the one a target picks (`pick`),
//! the report's plots (`plot`), and the sweep that renders and times them (`sweep`, `run`).

pub mod csv;
pub mod metrics;
pub mod pareto;
pub mod peers;
pub mod pick;
pub mod plot;
pub mod reference;
pub mod report;
pub mod run;
pub mod sheet;
pub mod sweep;

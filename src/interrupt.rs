//! A request to stop rendering, from another thread or a signal handler (the binary's Ctrl-C):
//! the GPU back end stops before its next dispatch and the CPU reference before its next band
//! of rows, both with `Error::Interrupted`, and the caller discards the image rather than save
//! it.
//! A flag rather than a callback, because a signal handler may only store to an atomic: the
//! binary has signal-hook set it on Ctrl-C (`flag`).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, LazyLock};

static REQUESTED: LazyLock<Arc<AtomicBool>> = LazyLock::new(|| Arc::new(AtomicBool::new(false)));

/// The flag the renders poll, for a signal handler to set (`signal_hook::flag::register`):
/// setting it is `request`.
pub fn flag() -> Arc<AtomicBool> {
    Arc::clone(&REQUESTED)
}

/// Asks every render under way, and every later one until `clear`, to stop. Async-signal-safe
/// once `flag` (or any function here) has been called.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Whether a stop has been requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}

/// Withdraws the request, so that later renders run to the end.
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}

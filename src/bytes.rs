//! Byte counts as text, for the errors that name a size (a film too large to hold, a buffer past
//! an adapter's limit) and for `whitted info`.

/// `134217728` as "128.0 MiB (134217728 bytes)": a size a person can read, and the exact count.
pub fn bytes_text(bytes: u64) -> String {
    let mib = bytes as f64 / (1u64 << 20) as f64;
    if mib >= 1024.0 {
        format!("{:.1} GiB ({bytes} bytes)", mib / 1024.0)
    } else if mib >= 0.1 {
        format!("{mib:.1} MiB ({bytes} bytes)")
    } else {
        format!("{bytes} bytes")
    }
}

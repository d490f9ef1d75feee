//! Peak resident memory of this process, from `/proc/self/status` (Linux):
//! `VmHWM`, the high-water mark of the resident set. `None` elsewhere.

/// VmHWM in bytes.
pub fn peak_rss_bytes() -> Option<u64> {
    status_kib("VmHWM:").map(|k| k * 1024)
}

/// VmPeak (the peak of the virtual address space: it counts memory reserved
/// but never touched, e.g. a `Vec::with_capacity`) in bytes.
pub fn peak_virtual_bytes() -> Option<u64> {
    status_kib("VmPeak:").map(|k| k * 1024)
}

/// VmRSS (the resident set now) in bytes.
pub fn rss_bytes() -> Option<u64> {
    status_kib("VmRSS:").map(|k| k * 1024)
}

fn status_kib(field: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    field_kib(&status, field)
}

fn field_kib(status: &str, field: &str) -> Option<u64> {
    let line = status.lines().find(|l| l.starts_with(field))?;
    line[field.len()..]
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()
}

/// Resets VmHWM to the current resident set (`echo 5 > /proc/self/clear_refs`,
/// Linux ≥ 4.0), so that a later [`peak_rss_bytes`] is the peak since now.
/// Returns whether the reset was possible; without it the peak is the
/// process's since it started.
pub fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_is_at_least_the_resident_set_on_linux() {
        if cfg!(target_os = "linux") {
            // One read of the file: two reads would race the resident set.
            let status = std::fs::read_to_string("/proc/self/status").unwrap();
            let (peak, now) = (
                field_kib(&status, "VmHWM:").unwrap(),
                field_kib(&status, "VmRSS:").unwrap(),
            );
            assert!(peak >= now && now > 0, "peak {peak} now {now}");
        }
    }
}

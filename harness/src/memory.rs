//! Large buffers allocated fallibly: an image, a grid's cells and references, the counting
//! pass's scratch. Their sizes come from the input, so a request the machine cannot meet must be
//! an error line naming the buffer, not the allocator's abort.
//!
//! An allocation the allocator grants can still exhaust the machine (Linux overcommits), so the
//! scene's geometry and its grids are also held to a limit checked before they are allocated:
//! [`DEFAULT_MAX_BUILD_BYTES`] unless `FUJI_MAX_BUILD_BYTES` says otherwise.

use crate::error::{Error, Result};

/// The most bytes a built scene (triangles, shading, moving triangles) and its grids hold
/// without `FUJI_MAX_BUILD_BYTES`.
pub const DEFAULT_MAX_BUILD_BYTES: u64 = 16 << 30;

/// The environment variable that overrides [`DEFAULT_MAX_BUILD_BYTES`].
pub const MAX_BUILD_BYTES_VARIABLE: &str = "FUJI_MAX_BUILD_BYTES";

/// The limit on a build's bytes in force: the environment's whole number, else the default.
pub fn max_build_bytes() -> u64 {
    limit_from_env(MAX_BUILD_BYTES_VARIABLE, DEFAULT_MAX_BUILD_BYTES)
}

/// A byte limit: the whole number in the environment's `variable`, else `default`.
pub fn limit_from_env(variable: &str, default: u64) -> u64 {
    std::env::var(variable)
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(default)
}

/// What a build may still allocate: its limit and the bytes already held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// The limit, bytes.
    pub limit: u64,
    /// Bytes held.
    pub used: u64,
}

impl Budget {
    /// A budget of `limit` bytes, none held.
    pub const fn new(limit: u64) -> Self {
        Self { limit, used: 0 }
    }

    /// The limit in force ([`max_build_bytes`]), none held.
    pub fn from_env() -> Self {
        Self::new(max_build_bytes())
    }

    /// The same budget with `bytes` more held.
    pub const fn with(self, bytes: u64) -> Self {
        Self {
            limit: self.limit,
            used: self.used.saturating_add(bytes),
        }
    }

    /// `Ok` if `bytes` more fit, else the sentence that refuses `what`.
    pub fn check(&self, what: &str, bytes: u64) -> std::result::Result<(), String> {
        self.check_needs(what, Some(bytes), bytes)
    }

    /// [`check`](Self::check) for `bytes` that are only a part of what `what` needs.
    pub fn check_at_least(&self, what: &str, bytes: u64) -> std::result::Result<(), String> {
        self.check_needs(what, None, bytes)
    }

    fn check_needs(
        &self,
        what: &str,
        total: Option<u64>,
        bytes: u64,
    ) -> std::result::Result<(), String> {
        if self.used.saturating_add(bytes) <= self.limit {
            return Ok(());
        }
        let needs = total.map_or_else(String::new, |b| format!("{}, ", size(b)));
        Err(format!(
            "{what} would need {needs}more than the {} left of the build's limit of {} \
             ({MAX_BUILD_BYTES_VARIABLE}=BYTES raises it)",
            size(self.limit.saturating_sub(self.used)),
            size(self.limit)
        ))
    }
}

/// `bytes` for a reader: in bytes below a KiB, else in KiB, MiB or GiB with two decimals.
pub fn size(bytes: u64) -> String {
    const UNITS: [&str; 3] = ["KiB", "MiB", "GiB"];
    if bytes < 1024 {
        return format!("{bytes} bytes");
    }
    let mut value = bytes as f64 / 1024.0;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    format!("{value:.2} {}", UNITS[unit])
}

/// The bytes of `n` values of `T`.
pub fn bytes_of<T>(n: usize) -> u64 {
    (n as u64).saturating_mul(std::mem::size_of::<T>() as u64)
}

/// A vector of `n` copies of `value`, or an error naming `what` it was for if memory is short.
pub fn filled<T: Clone>(n: usize, value: T, what: &str) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| {
        Error::Render(format!(
            "cannot allocate {} bytes for {what}",
            n.saturating_mul(std::mem::size_of::<T>())
        ))
    })?;
    v.resize(n, value);
    Ok(v)
}

/// A vector of `n` default values ([`filled`]).
pub fn zeroed<T: Clone + Default>(n: usize, what: &str) -> Result<Vec<T>> {
    filled(n, T::default(), what)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_impossible_buffer_is_an_error_naming_it() {
        let err = zeroed::<u64>(usize::MAX / 4, "the test's buffer").unwrap_err();
        assert!(err.to_string().contains("the test's buffer"), "{err}");
        assert_eq!(filled(3, 7u8, "three").unwrap(), [7, 7, 7]);
    }

    #[test]
    fn sizes_read_in_the_largest_unit_below_them() {
        assert_eq!(size(0), "0 bytes");
        assert_eq!(size(1023), "1023 bytes");
        assert_eq!(size(1536), "1.50 KiB");
        assert_eq!(size(5 << 20), "5.00 MiB");
        assert_eq!(size(240 << 30), "240.00 GiB");
        assert_eq!(size(u64::MAX), "17179869184.00 GiB");
    }

    #[test]
    fn a_budget_refuses_what_passes_its_limit_and_names_the_variable() {
        let b = Budget::new(1 << 30).with(1 << 29);
        assert!(b.check("the test", 1 << 29).is_ok());
        let err = b.check("the test", (1 << 29) + 1).unwrap_err();
        assert!(err.starts_with("the test would need 512.00 MiB, "), "{err}");
        assert!(
            err.contains("512.00 MiB left of the build's limit of 1.00 GiB"),
            "{err}"
        );
        assert!(err.contains(MAX_BUILD_BYTES_VARIABLE), "{err}");
        let err = b.check_at_least("the test", 1 << 30).unwrap_err();
        assert!(
            err.starts_with("the test would need more than the 512.00 MiB left"),
            "{err}"
        );
    }
}

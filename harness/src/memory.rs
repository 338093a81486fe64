//! Large buffers allocated fallibly: an image, a grid's cells and references, the counting
//! pass's scratch. Their sizes come from the input, so a request the machine cannot meet must be
//! an error line naming the buffer, not the allocator's abort.

use crate::error::{Error, Result};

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
}

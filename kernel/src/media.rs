//! The stack of media a path is nested in, for the indices on both sides of a dielectric
//! interface: air at the bottom, the innermost medium on top.
//!
//! A fixed capacity ([`MAX_MEDIA`]) keeps a path's state small and allocation-free. A path nested
//! deeper than that keeps the outer media it had and replaces the innermost one on each further
//! entry ([`Media::enter`]); leaving then returns to the outer media, so a path through more
//! nested objects than the capacity sees wrong indices inside the deepest ones, never a panic.

use heapless::Vec;

/// The most media a path can be nested in (air included).
pub const MAX_MEDIA: usize = 4;

/// The indices of refraction of the media a path is in, the innermost last; air at the bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct Media {
    ior: Vec<f32, MAX_MEDIA>,
}

impl Media {
    /// Air alone.
    pub fn air() -> Self {
        let mut ior = Vec::new();
        // Capacity is at least one: the push cannot fail.
        let _ = ior.push(1.0);
        Self { ior }
    }

    /// The index of the medium the path is in.
    pub fn current(&self) -> f32 {
        self.ior.last().copied().unwrap_or(1.0)
    }

    /// The index of the medium around the current one.
    pub fn outside(&self) -> f32 {
        match self.ior.len() {
            0 | 1 => 1.0,
            n => self.ior[n - 2],
        }
    }

    /// Whether the path is in air, inside no object.
    pub fn in_air(&self) -> bool {
        self.ior.len() <= 1
    }

    /// How many media the path is in, air included.
    pub fn depth(&self) -> usize {
        self.ior.len()
    }

    /// Enters a medium of index `ior`; when the stack is full, the innermost medium is replaced
    /// instead.
    pub fn enter(&mut self, ior: f32) {
        if let Err(ior) = self.ior.push(ior) {
            if let Some(top) = self.ior.last_mut() {
                *top = ior;
            }
        }
    }

    /// Leaves the current medium (air is never left).
    pub fn leave(&mut self) {
        if self.ior.len() > 1 {
            self.ior.pop();
        }
    }

    /// Crosses a surface of index `ior`: enters it through its front, leaves the current medium
    /// through a back.
    pub fn cross(&mut self, entering: bool, ior: f32) {
        if entering {
            self.enter(ior);
        } else {
            self.leave();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nesting_beyond_the_capacity_replaces_the_innermost() {
        let mut m = Media::air();
        assert!(m.in_air() && m.current() == 1.0 && m.outside() == 1.0);
        for k in 1..MAX_MEDIA {
            m.enter(1.0 + k as f32);
        }
        assert_eq!(m.depth(), MAX_MEDIA);
        let full = m.clone();
        m.enter(9.0);
        assert_eq!(m.depth(), MAX_MEDIA);
        assert_eq!(m.current(), 9.0);
        assert_eq!(m.outside(), full.outside());
        // Leaving returns to the outer media, down to air and no further.
        for _ in 0..2 * MAX_MEDIA {
            m.leave();
        }
        assert_eq!(m, Media::air());
    }
}

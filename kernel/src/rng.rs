//! Counter-based random numbers.
//!
//! Every random number is a pure function of a key `(seed, pixel, sample, dimension)`: there is no
//! generator state to share, advance or split, so the result cannot depend on which thread renders
//! which tile, or in which order. The hash chains the SplitMix64 finalizer (Steele, Lea and Flood,
//! "Fast Splittable Pseudorandom Number Generators", 2014; constants of Stafford's "Mix13"), a
//! bijection of `u64`, once per key part. For a fixed seed and dimension the map
//! `(pixel, sample) -> u64` is therefore a bijection too: no two samples of one stream collide.

/// The SplitMix64 finalizer: a bijective avalanche mix of 64 bits.
pub const fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// 64 random bits for the key `(seed, pixel, sample, dimension)`.
pub const fn hash(seed: u64, pixel: u32, sample: u32, dimension: u32) -> u64 {
    let h = mix64(seed ^ 0x9E37_79B9_7F4A_7C15);
    let h = mix64(h ^ (((pixel as u64) << 32) | sample as u64));
    mix64(h ^ (dimension as u64).wrapping_mul(0xD1B5_4A32_D192_ED03))
}

/// The largest `f32` below one.
pub const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// A uniform `f32` in `[0, 1)` from the top 24 bits of `bits`: every value is a multiple of
/// `2^-24`, exactly representable, and all `2^24` of them are equally likely.
pub const fn unit_f32(bits: u64) -> f32 {
    (bits >> 40) as f32 * (1.0 / 16_777_216.0)
}

/// The random stream of one pixel sample: a key without its dimension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stream {
    seed: u64,
    pixel: u32,
    sample: u32,
}

impl Stream {
    /// The stream of sample `sample` of pixel `pixel` under `seed`.
    pub const fn new(seed: u64, pixel: u32, sample: u32) -> Self {
        Self {
            seed,
            pixel,
            sample,
        }
    }

    /// 64 random bits for dimension `dimension`.
    pub const fn bits(&self, dimension: u32) -> u64 {
        hash(self.seed, self.pixel, self.sample, dimension)
    }

    /// A uniform number in `[0, 1)` for dimension `dimension`.
    pub const fn uniform(&self, dimension: u32) -> f32 {
        unit_f32(self.bits(dimension))
    }

    /// 64 random bits for item `item` of dimension `dimension` (a light's shadow ray, say): a
    /// further bijective mix, so items of one dimension are as independent as dimensions.
    pub const fn bits_at(&self, dimension: u32, item: u64) -> u64 {
        mix64(self.bits(dimension) ^ item.wrapping_mul(0x9E37_79B9_7F4A_7C15))
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use proptest::prelude::*;

    /// Pearson's chi-squared statistic of `counts` against a uniform expectation.
    fn chi_squared(counts: &[u32], total: u32) -> f64 {
        let expected = f64::from(total) / counts.len() as f64;
        counts
            .iter()
            .map(|&c| {
                let d = f64::from(c) - expected;
                d * d / expected
            })
            .sum()
    }

    // Critical values of chi-squared at p = 1e-6 (one false alarm per million runs).
    const CHI2_63_DOF: f64 = 128.0;
    const CHI2_255_DOF: f64 = 361.0;

    proptest! {
        #![proptest_config(ProptestConfig {
            failure_persistence: Some(std::boxed::Box::new(
                proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_MANIFEST_DIR"), "/../target/proptest-regressions/kernel-rng.txt")),
            )),
            ..ProptestConfig::with_cases(24)
        })]

        #[test]
        fn uniform_over_samples(seed in any::<u64>(), pixel in any::<u32>(), dim in 0u32..64) {
            let n = 64_000;
            let mut counts = [0u32; 64];
            for s in 0..n {
                let u = Stream::new(seed, pixel, s).uniform(dim);
                prop_assert!((0.0..1.0).contains(&u));
                counts[(u * 64.0) as usize] += 1;
            }
            let chi2 = chi_squared(&counts, n);
            prop_assert!(chi2 < CHI2_63_DOF, "chi2 = {chi2}");
        }

        #[test]
        fn uniform_over_pixels(seed in any::<u64>(), sample in any::<u32>(), dim in 0u32..64) {
            let n = 64_000;
            let mut counts = [0u32; 64];
            for p in 0..n {
                let u = Stream::new(seed, p, sample).uniform(dim);
                counts[(u * 64.0) as usize] += 1;
            }
            let chi2 = chi_squared(&counts, n);
            prop_assert!(chi2 < CHI2_63_DOF, "chi2 = {chi2}");
        }

        /// Two dimensions of the same stream, and the same dimension of neighbouring pixels, are
        /// independent: their joint histogram on a 16 x 16 grid is uniform.
        #[test]
        fn streams_independent(seed in any::<u64>(), pixel in 0u32..1_000_000, dim in 0u32..64) {
            let n = 128_000;
            let mut same_stream = [0u32; 256];
            let mut next_pixel = [0u32; 256];
            let mut next_seed = [0u32; 256];
            for s in 0..n {
                let a = Stream::new(seed, pixel, s);
                let u = a.uniform(dim);
                let cell = |v: f32| (v * 16.0) as usize;
                same_stream[cell(u) * 16 + cell(a.uniform(dim + 1))] += 1;
                next_pixel[cell(u) * 16 + cell(Stream::new(seed, pixel + 1, s).uniform(dim))] += 1;
                next_seed[cell(u) * 16 + cell(Stream::new(seed.wrapping_add(1), pixel, s).uniform(dim))] += 1;
            }
            for (name, counts) in [("dimension", &same_stream), ("pixel", &next_pixel), ("seed", &next_seed)] {
                let chi2 = chi_squared(counts, n);
                prop_assert!(chi2 < CHI2_255_DOF, "{name}: chi2 = {chi2}");
            }
        }
    }

    #[test]
    fn chi_squared_detects_bias() {
        // The check must be able to fail: a stream that skips the top half of [0, 1) is rejected.
        let n = 64_000;
        let mut counts = [0u32; 64];
        for s in 0..n {
            let u = Stream::new(7, 0, s).uniform(0) * 0.5;
            counts[(u * 64.0) as usize] += 1;
        }
        assert!(chi_squared(&counts, n) > CHI2_63_DOF);
    }

    #[test]
    fn unit_f32_range() {
        assert_eq!(unit_f32(0), 0.0);
        assert_eq!(unit_f32(u64::MAX), ONE_MINUS_EPSILON);
    }

    #[test]
    fn keys_are_distinct_parts() {
        let base = hash(1, 2, 3, 4);
        assert_ne!(base, hash(2, 2, 3, 4));
        assert_ne!(base, hash(1, 3, 3, 4));
        assert_ne!(base, hash(1, 2, 4, 4));
        assert_ne!(base, hash(1, 2, 3, 5));
        // Swapping pixel and sample is a different key.
        assert_ne!(hash(1, 2, 3, 4), hash(1, 3, 2, 4));
    }
}

//! Stratified, jittered sample patterns built on the counter-based [`rng`](crate::rng).
//!
//! Pixel samples use Kensler's correlated multi-jittered pattern ("Correlated Multi-Jittered
//! Sampling", Pixar Technical Memo 13-01, 2013): for any sample count `N`, the `N` points of one
//! pixel are stratified in a `m x n` grid *and* in `N` strips along each axis, jittered inside their
//! cell, and scrambled by a hash-driven permutation keyed per pixel and per dimension. Sample `s`
//! of the pattern is computed directly from `s`, so no table is stored and any subset of samples
//! can be evaluated in any order.
//!
//! Every key is assigned once, here, so that no two purposes ever share random numbers. A key is
//! (seed, pixel, sample, dimension) ([`rng::hash`](crate::rng::hash)); its sample part tells the
//! purposes apart ([`KEY_SPACES`]):
//! - camera ray `s` of a pixel: sample `s`, below [`MAX_CAMERA_SAMPLES`], every dimension;
//! - the pattern scrambles a pixel's samples share: sample [`PATTERN_SAMPLE`];
//! - photon `i`: "pixel" `i` of sample [`PHOTON_SAMPLE`] ([`photon_stream`]).
//!
//! Within a key, the dimensions below name each random decision: [`DIM_PIXEL`] and its siblings
//! for the camera, `BOUNCE_*` for the choices of each bounce ([`PixelSampler::bounce_dim`]),
//! `PHOTON_*` for a photon's emission and bounces ([`photon_dim`]).

use crate::rng::{ONE_MINUS_EPSILON, Stream};
use core::ops::RangeInclusive;

/// The most camera rays per pixel: camera ray `s` is keyed by sample `s`, below this.
pub const MAX_CAMERA_SAMPLES: u32 = 1 << 20;
/// The sample key of the scrambles shared by all the samples of a pixel.
pub const PATTERN_SAMPLE: u32 = u32::MAX;
/// The sample key of photon streams: photon `i` is keyed as pixel `i` of this sample.
pub const PHOTON_SAMPLE: u32 = u32::MAX - 1;

/// Dimension of the subpixel position (a 2D pattern).
pub const DIM_PIXEL: u32 = 0;
/// Dimension of the time within the shutter interval (a 1D pattern).
pub const DIM_TIME: u32 = 1;
/// Dimension of the lens position (a 2D pattern, used by depth of field).
pub const DIM_LENS: u32 = 2;
/// First dimension free for per-bounce decisions; bounce `k` uses `DIM_BOUNCE + 16 k ..`
/// ([`PixelSampler::bounce_dim`]).
pub const DIM_BOUNCE: u32 = 16;
/// Within a bounce: the rotation of the disc table for ball lights' shadow rays.
pub const BOUNCE_DISC_ROTATION: u32 = 0;
/// Within a bounce: the jitter of ball lights' shadow rays.
pub const BOUNCE_DISC_JITTER: u32 = 1;
/// Within a bounce: the point of the disc that tilts a glossy reflection.
pub const BOUNCE_GLOSS: u32 = 2;
/// Within a bounce of a path-traced sample: the points of the lights' cones.
pub const BOUNCE_PATH_LIGHT: u32 = 3;
/// Within a bounce of a path-traced sample: which lobe of the material goes on.
pub const BOUNCE_PATH_LOBE: u32 = 4;
/// Within a bounce of a path-traced sample: the diffuse direction.
pub const BOUNCE_PATH_DIRECTION: u32 = 5;
/// Within a bounce of a path-traced sample: reflection or refraction at a dielectric.
pub const BOUNCE_PATH_FRESNEL: u32 = 6;
/// Within a bounce of a path-traced sample: Russian roulette.
pub const BOUNCE_PATH_ROULETTE: u32 = 7;
/// Within a bounce: the scramble of a diffuse point's final-gather directions (one pattern
/// over its gather rays).
pub const BOUNCE_GATHER_DIRECTION: u32 = 8;
/// Within a bounce: reflection or refraction where a gather ray meets a dielectric (one number
/// per gather ray and specular step).
pub const BOUNCE_GATHER_FRESNEL: u32 = 9;

/// Photon emission: the point of a ball light's sphere, or a point light's direction (two
/// dimensions from here).
pub const PHOTON_EMIT_POINT: u32 = 0;
/// Photon emission: a ball light's cosine-distributed direction (two dimensions from here).
pub const PHOTON_EMIT_DIRECTION: u32 = 2;
/// Photon emission: the instant within the shutter interval the photon is traced at.
pub const PHOTON_EMIT_TIME: u32 = 4;
/// Within a photon bounce: which lobe goes on (Russian roulette among the lobes).
pub const PHOTON_BOUNCE_LOBE: u32 = 0;
/// Within a photon bounce: the diffuse direction (two dimensions from here).
pub const PHOTON_BOUNCE_DIRECTION: u32 = 1;
/// Within a photon bounce: reflection or refraction at a dielectric.
pub const PHOTON_BOUNCE_FRESNEL: u32 = 3;

// The camera's dimensions and a photon's emission end before the first bounce's.
const _: () = assert!(
    DIM_LENS < DIM_BOUNCE
        && PHOTON_EMIT_DIRECTION + 2 <= PHOTON_EMIT_TIME
        && PHOTON_EMIT_TIME < DIM_BOUNCE
);

/// The dimension of a photon's bounce `bounce`'s choice `k` (`k < 16`), past its emission's.
pub const fn photon_dim(bounce: u32, k: u32) -> u32 {
    DIM_BOUNCE
        .saturating_add(bounce.saturating_mul(16))
        .saturating_add(k)
}

/// The random stream of photon `index` under `seed`.
pub const fn photon_stream(seed: u64, index: u32) -> Stream {
    Stream::new(seed, index, PHOTON_SAMPLE)
}

/// The keys one purpose uses: its sample parts and its dimensions.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeySpace {
    /// What the random numbers are for.
    pub purpose: &'static str,
    /// The sample parts of its keys.
    pub samples: RangeInclusive<u32>,
    /// The dimensions of its keys.
    pub dims: RangeInclusive<u32>,
}

/// Every purpose random numbers serve, with the keys it uses: no two overlap.
pub const KEY_SPACES: [KeySpace; 3] = [
    KeySpace {
        purpose: "camera rays",
        samples: 0..=MAX_CAMERA_SAMPLES - 1,
        dims: 0..=u32::MAX,
    },
    KeySpace {
        purpose: "pixel pattern scrambles",
        samples: PATTERN_SAMPLE..=PATTERN_SAMPLE,
        dims: 0..=u32::MAX,
    },
    KeySpace {
        purpose: "photons",
        samples: PHOTON_SAMPLE..=PHOTON_SAMPLE,
        dims: 0..=u32::MAX,
    },
];

/// Kensler's hashed permutation of `[0, len)`: `permute(i, len, key)` for `i` in `[0, len)` visits
/// every element of `[0, len)` once. Returns 0 for `len == 0`.
pub const fn permute(i: u32, len: u32, key: u32) -> u32 {
    Permutation::new(len, key).of(i)
}

/// The most columns or rows of a subpixel pattern whose permuted places
/// [`ScrambledCmj::for_each_point`] tables (patterns of up to 1,024 points).
const MAX_TABLED: usize = 32;

/// [`permute`] of one length under one key, with what does not depend on the index (the
/// walk's mask, the key's remainder) worked out once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Permutation {
    len: u32,
    key: u32,
    w: u32,
    /// `key % len`: the final rotation `(i + key) % len` of an `i < len` is `i + key % len`,
    /// less `len` once it reaches `len`.
    offset: u32,
}

impl Permutation {
    /// The permutation of `[0, len)` under `key`.
    pub const fn new(len: u32, key: u32) -> Self {
        let mut w = len.saturating_sub(1);
        w |= w >> 1;
        w |= w >> 2;
        w |= w >> 4;
        w |= w >> 8;
        w |= w >> 16;
        let offset = if len > 1 { key % len } else { 0 };
        Self {
            len,
            key,
            w,
            offset,
        }
    }

    /// Where the permutation takes `i` ([`permute`]`(i, len, key)`).
    #[inline]
    pub const fn of(&self, i: u32) -> u32 {
        let Self { len, offset, .. } = *self;
        if len <= 1 {
            return 0;
        }
        let i = self.walk(i);
        let j = i.wrapping_add(offset);
        if j >= len || j < i {
            j.wrapping_sub(len)
        } else {
            j
        }
    }

    /// Where the permutation takes each of `0..len`, if `len` is at most [`MAX_TABLED`].
    fn table(&self, len: u32) -> Option<heapless::Vec<u32, MAX_TABLED>> {
        let mut table = heapless::Vec::new();
        for i in 0..len {
            table.push(self.of(i)).ok()?;
        }
        Some(table)
    }

    /// Kensler's hashing rounds of `i`, repeated until the result falls in `[0, len)`.
    #[inline]
    const fn walk(&self, mut i: u32) -> u32 {
        let Self { len, key, w, .. } = *self;
        // Cycle-walking over the power-of-two domain `[0, w]`, on which each round is a
        // bijection; it ends because the walk started inside `[0, len)`.
        loop {
            i ^= key;
            i = i.wrapping_mul(0xE170_893D);
            i ^= key >> 16;
            i ^= (i & w) >> 4;
            i ^= key >> 8;
            i = i.wrapping_mul(0x0929_EB3F);
            i ^= key >> 23;
            i ^= (i & w) >> 1;
            i = i.wrapping_mul(1 | key >> 27);
            i = i.wrapping_mul(0x6935_FA69);
            i ^= (i & w) >> 11;
            i = i.wrapping_mul(0x74DC_B303);
            i ^= (i & w) >> 2;
            i = i.wrapping_mul(0x9E50_1CC3);
            i ^= (i & w) >> 2;
            i = i.wrapping_mul(0xC860_A3DF);
            i &= w;
            i ^= i >> 5;
            if i < len {
                break;
            }
        }
        i
    }
}

/// Kensler's hashed jitter in `[0, 1)` for index `i` under `key`.
pub const fn jitter(mut i: u32, key: u32) -> f32 {
    i ^= key;
    i ^= i >> 17;
    i ^= i >> 10;
    i = i.wrapping_mul(0xB365_34E5);
    i ^= i >> 12;
    i ^= i >> 21;
    i = i.wrapping_mul(0x93FC_4795);
    i ^= 0xDF6E_307F;
    i ^= i >> 17;
    i = i.wrapping_mul(1 | key >> 18);
    // Only 24 bits fit an f32 exactly; using them keeps the result below one.
    (i >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// Sample `s` of the `count`-point correlated multi-jittered pattern scrambled by `key`, in
/// `[0, 1)^2`. Indices past `count` wrap around.
pub fn cmj_2d(s: u32, count: u32, key: u32) -> [f32; 2] {
    Cmj::new(count).point(s, key)
}

/// The correlated multi-jittered pattern of `count` points, its `m x n` grid worked out once for
/// all of its points: [`Cmj::point`] is [`cmj_2d`] for this count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cmj {
    count: u32,
    m: u32,
    n: u32,
}

impl Cmj {
    /// The pattern of `count` points (at least one).
    pub fn new(count: u32) -> Self {
        let count = count.max(1);
        // m = floor(sqrt(count)) columns, n = ceil(count / m) rows.
        let wide = u64::from(count);
        let mut m = u64::from(libm::sqrtf(count as f32) as u32).max(1);
        while m > 1 && m * m > wide {
            m -= 1;
        }
        while (m + 1) * (m + 1) <= wide {
            m += 1;
        }
        let m = m as u32;
        Self {
            count,
            m,
            n: count.div_ceil(m),
        }
    }

    /// Point `s` of the pattern scrambled by `key`, in `[0, 1)^2`. Indices past the count wrap
    /// around.
    pub fn point(&self, s: u32, key: u32) -> [f32; 2] {
        self.scrambled(key).point(s)
    }

    /// The pattern scrambled by `key`, its permutations set up once for all its points.
    pub const fn scrambled(&self, key: u32) -> ScrambledCmj {
        let Self { count, m, n } = *self;
        ScrambledCmj {
            count,
            m,
            n,
            order: Permutation::new(count, key.wrapping_mul(0x5163_3E2D)),
            column: Permutation::new(m, key.wrapping_mul(0x68BC_21EB)),
            row: Permutation::new(n, key.wrapping_mul(0x02E5_BE93)),
            jitter_x: key.wrapping_mul(0x967A_889B),
            jitter_y: key.wrapping_mul(0x368C_C8B7),
        }
    }
}

/// A [`Cmj`] pattern under one scramble ([`Cmj::scrambled`]): a pixel's subpixel positions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ScrambledCmj {
    count: u32,
    m: u32,
    n: u32,
    order: Permutation,
    column: Permutation,
    row: Permutation,
    jitter_x: u32,
    jitter_y: u32,
}

impl ScrambledCmj {
    /// Point `s`, in `[0, 1)^2` ([`Cmj::point`] under this scramble's key).
    pub fn point(&self, s: u32) -> [f32; 2] {
        let s = self.order.of(below(s, self.count));
        let (column, row) = column_row(s, self.m);
        self.place(s, self.column.of(column), self.row.of(row))
    }

    /// Calls `f(s, point(s))` for every point `s` of the pattern, in order. A pattern's `count`
    /// points fall in only `m` columns and `n` rows: where both fit a table (up to 32 each),
    /// their places are permuted once into it, each the same as [`Self::point`] permutes it,
    /// rather than once per point.
    pub fn for_each_point(&self, mut f: impl FnMut(u32, [f32; 2])) {
        let Self { count, m, n, .. } = *self;
        let (Some(columns), Some(rows)) = (self.column.table(m), self.row.table(n)) else {
            (0..count).for_each(|s| f(s, self.point(s)));
            return;
        };
        for index in 0..count {
            let s = self.order.of(index);
            let (column, row) = column_row(s, m);
            match (columns.get(column as usize), rows.get(row as usize)) {
                (Some(&sx), Some(&sy)) => f(index, self.place(s, sx, sy)),
                _ => f(index, self.point(index)),
            }
        }
    }

    /// The point of permuted index `s`, in column `sx` and row `sy` after their permutations.
    #[inline(always)]
    fn place(&self, s: u32, sx: u32, sy: u32) -> [f32; 2] {
        let Self { count, m, n, .. } = *self;
        let jx = jitter(s, self.jitter_x);
        let jy = jitter(s, self.jitter_y);
        let x = over(sx as f32 + over(sy as f32 + jx, n), m);
        let y = over(s as f32 + jy, count);
        [
            into_stratum(x, sx * n + sy, m * n),
            into_stratum(y, s, count),
        ]
    }
}

/// `a / d as f32` for a non-negative `a` and a non-zero `d`: a product with the reciprocal when
/// `d` is a power of two, which scales by `2^-k` exactly as the division does (the quotients here
/// are zero or normal), without the division's latency.
#[inline(always)]
fn over(a: f32, d: u32) -> f32 {
    if d.is_power_of_two() {
        a * f32::from_bits((127 - d.trailing_zeros()) << 23)
    } else {
        a / d as f32
    }
}

/// `s % count` for a non-zero `count`; `s` itself, with no division, when it is already below.
#[inline(always)]
const fn below(s: u32, count: u32) -> u32 {
    if s < count { s } else { s % count }
}

/// `(s % m, s / m)` for a non-zero `m`: with a mask and a shift when `m` is a power of two (the
/// columns of every square count of samples that is one), the same quotient and remainder.
#[inline(always)]
const fn column_row(s: u32, m: u32) -> (u32, u32) {
    if m.is_power_of_two() {
        (s & (m - 1), s >> m.trailing_zeros())
    } else {
        (s % m, s / m)
    }
}

/// `v` moved by the few units in the last place that rounding may have taken it out of stratum
/// `index` of `[0, 1)` cut into `strata` equal strips: the result `r` satisfies
/// `index <= r * strata < index + 1` exactly (the products are exact in `f64`).
pub fn into_stratum(v: f32, index: u32, strata: u32) -> f32 {
    let n = f64::from(strata.max(1));
    let lo = f64::from(index);
    let mut v = v.clamp(0.0, ONE_MINUS_EPSILON);
    // A handful of steps always suffice: the rounding error is at most a few ulps.
    for _ in 0..8 {
        if f64::from(v) * n < lo {
            v = f32::from_bits(v.to_bits() + 1);
        } else if f64::from(v) * n >= lo + 1.0 && v > 0.0 {
            v = f32::from_bits(v.to_bits() - 1);
        } else {
            break;
        }
    }
    v
}

/// Sample `s` of a `count`-point stratified, jittered, scrambled 1D pattern in `[0, 1)`.
pub fn stratified_1d(s: u32, count: u32, key: u32) -> f32 {
    let count = count.max(1);
    let stratum = permute(s % count, count, key.wrapping_mul(0x8F2A_C3B1));
    let j = jitter(s % count, key.wrapping_mul(0x2D1F_0E97));
    into_stratum(over(stratum as f32 + j, count), stratum, count)
}

/// The sample patterns of one pixel sample: its stream plus the sample's place in the pixel's
/// stratified patterns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelSampler {
    stream: Stream,
    pattern: Stream,
    index: u32,
    count: u32,
}

impl PixelSampler {
    /// Sample `index` of the `count` samples of pixel `pixel` under `seed`.
    pub const fn new(seed: u64, pixel: u32, index: u32, count: u32) -> Self {
        Self {
            stream: Stream::new(seed, pixel, index),
            pattern: Stream::new(seed, pixel, PATTERN_SAMPLE),
            index,
            count,
        }
    }

    /// 32 random bits shared by every sample of this pixel, for dimension `dim`: the scrambling
    /// key of a stratified pattern that spans the pixel's samples.
    pub const fn pattern_key(&self, dim: u32) -> u32 {
        (self.pattern.bits(dim) >> 32) as u32
    }

    /// A stratified 2D point for dimension `dim`: the pixel's `count` samples are stratified among
    /// themselves in that dimension.
    pub fn stratified_2d(&self, dim: u32) -> [f32; 2] {
        cmj_2d(self.index, self.count, self.pattern_key(dim))
    }

    /// A stratified 1D value for dimension `dim`.
    pub fn stratified_1d(&self, dim: u32) -> f32 {
        stratified_1d(self.index, self.count, self.pattern_key(dim))
    }

    /// An independent uniform value for dimension `dim` (no stratification across samples).
    pub fn uniform(&self, dim: u32) -> f32 {
        self.stream.uniform(dim)
    }

    /// This sample's random stream.
    pub fn stream(&self) -> &Stream {
        &self.stream
    }

    /// This sample's index among the pixel's samples.
    pub fn index(&self) -> u32 {
        self.index
    }

    /// The pixel's sample count.
    pub fn count(&self) -> u32 {
        self.count
    }

    /// A point of the unit disc for dimension `dim` from the disc table: the pixel's samples take
    /// the points of the spiral for their count in turn, the spiral turned by an angle shared by
    /// the pixel's samples (so they stay an even spread) and each point jittered.
    pub fn disc_point(&self, dim: u32) -> [f32; 2] {
        let spiral = crate::disc::spiral_for(self.count);
        let turn = 2.0
            * core::f32::consts::PI
            * crate::rng::unit_f32(u64::from(self.pattern_key(dim)) << 32);
        let bits = self.stream.bits(dim);
        let [x, y] = crate::disc::point(
            spiral,
            self.index,
            crate::rng::unit_f32(bits),
            crate::rng::unit_f32(bits << 24),
        );
        let (s, c) = (libm::sinf(turn), libm::cosf(turn));
        [c * x - s * y, s * x + c * y]
    }

    /// The dimension of bounce `depth`'s choice `k` (`k < 16`).
    pub const fn bounce_dim(depth: u32, k: u32) -> u32 {
        DIM_BOUNCE + depth * 16 + k
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    /// The rotation by the key's remainder worked out once is the remainder of the sum, for
    /// lengths from 0 to `u32::MAX` (where the sum passes 32 bits) and keys of every size.
    #[test]
    fn prepared_permutations_are_kenslers() {
        let lens = [0, 1, 2, 3, 5, 16, 17, 1000, 1 << 31, u32::MAX - 1, u32::MAX];
        for (k, &len) in lens.iter().enumerate() {
            for j in 0..200u32 {
                let key = j.wrapping_mul(0x9E37_79B9) ^ (k as u32).wrapping_mul(0x85EB_CA6B);
                let key = if j % 7 == 0 { u32::MAX - j } else { key };
                let i = if len > 0 {
                    (j.wrapping_mul(0x2545_F491)) % len
                } else {
                    0
                };
                let p = Permutation::new(len, key);
                // Kensler's rotation: the remainder of the 64-bit sum.
                let rotated = if len <= 1 {
                    0
                } else {
                    ((u64::from(p.walk(i)) + u64::from(key)) % u64::from(len)) as u32
                };
                assert_eq!(permute(i, len, key), rotated, "{i} {len} {key}");
            }
        }
    }

    /// Space and time are sampled jointly: per pixel, the times of its samples fill the strata
    /// of the shutter one each, like its subpixel and lens samples fill theirs; across pixels,
    /// time is uncorrelated with the subpixel and the lens position (each dimension has its own
    /// permutation), so motion blur does not line up with the pixel pattern.
    #[test]
    fn time_is_stratified_and_decorrelated_from_pixel_and_lens() {
        let spp = 16;
        let mut sums = [0.0f64; 5];
        let mut products = [0.0f64; 4];
        let mut squares = [0.0f64; 5];
        let mut n = 0.0f64;
        for pixel in 0..4096u32 {
            let mut strata = [0u32; 16];
            for s in 0..spp {
                let p = PixelSampler::new(7, pixel, s, spp);
                let t = p.stratified_1d(DIM_TIME);
                let [x, y] = p.stratified_2d(DIM_PIXEL);
                let [lu, lv] = p.disc_point(DIM_LENS);
                strata[(t * spp as f32) as usize] += 1;
                let v = [
                    f64::from(t),
                    f64::from(x),
                    f64::from(y),
                    f64::from(lu),
                    f64::from(lv),
                ];
                for k in 0..5 {
                    sums[k] += v[k];
                    squares[k] += v[k] * v[k];
                }
                for k in 0..4 {
                    products[k] += v[0] * v[k + 1];
                }
                n += 1.0;
            }
            assert!(strata.iter().all(|&c| c == 1), "pixel {pixel}: {strata:?}");
        }
        for k in 0..4 {
            let cov = products[k] / n - sums[0] / n * sums[k + 1] / n;
            let var = |i: usize| squares[i] / n - (sums[i] / n) * (sums[i] / n);
            let rho = cov / libm::sqrt(var(0) * var(k + 1));
            assert!(
                rho.abs() < 0.02,
                "time against dimension {k}: correlation {rho}"
            );
        }
    }
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            failure_persistence: Some(std::boxed::Box::new(
                proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_MANIFEST_DIR"), "/../target/proptest-regressions/kernel-sampler.txt")),
            )),
            ..ProptestConfig::default()
        })]
        #[test]
        fn permute_is_a_permutation(len in 1u32..600, key in any::<u32>()) {
            let mut seen = [false; 600];
            for i in 0..len {
                let p = permute(i, len, key) as usize;
                prop_assert!(p < len as usize);
                prop_assert!(!seen[p], "{p} twice");
                seen[p] = true;
            }
        }

        /// Each of the `count` points falls in its own strip along x and along y.
        #[test]
        fn cmj_stratified(count in 1u32..300, key in any::<u32>()) {
            let mut xs = [false; 300];
            let mut ys = [false; 300];
            for s in 0..count {
                let [x, y] = cmj_2d(s, count, key);
                prop_assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
                // Strata are checked exactly: f32 * u32 is exact in f64.
                let yi = (f64::from(y) * f64::from(count)) as usize;
                prop_assert!(!ys[yi], "row strip {yi} twice");
                ys[yi] = true;
                // x is stratified into count strips only when the grid is full (m * n == count).
                let m = libm::sqrtf(count as f32) as u32;
                if m * m == count {
                    let xi = (f64::from(x) * f64::from(count)) as usize;
                    prop_assert!(!xs[xi], "column strip {xi} twice");
                    xs[xi] = true;
                }
            }
        }

        #[test]
        fn stratified_1d_one_per_stratum(count in 1u32..300, key in any::<u32>()) {
            let mut seen = [false; 300];
            for s in 0..count {
                let v = stratified_1d(s, count, key);
                prop_assert!((0.0..1.0).contains(&v));
                let i = (f64::from(v) * f64::from(count)) as usize;
                prop_assert!(!seen[i]);
                seen[i] = true;
            }
        }
    }

    /// No two purposes share a key: their sample parts (or dimensions) are disjoint.
    #[test]
    fn no_two_purposes_share_a_key() {
        let disjoint = |a: &RangeInclusive<u32>, b: &RangeInclusive<u32>| {
            a.end() < b.start() || b.end() < a.start()
        };
        for (i, a) in KEY_SPACES.iter().enumerate() {
            for b in &KEY_SPACES[i + 1..] {
                assert!(
                    disjoint(&a.samples, &b.samples) || disjoint(&a.dims, &b.dims),
                    "{} and {} share keys",
                    a.purpose,
                    b.purpose
                );
            }
        }
        // The key spaces are those the code uses: the streams built here.
        for pixel in [0u32, 1, 77, u32::MAX] {
            let photon = photon_stream(5, pixel);
            let pattern = PixelSampler::new(5, pixel, 0, 1).pattern;
            let last_camera = PixelSampler::new(5, pixel, MAX_CAMERA_SAMPLES - 1, 1).stream;
            for dim in 0..64 {
                let p = photon.bits(dim);
                assert_ne!(p, pattern.bits(dim), "photon {pixel} dim {dim} = pattern");
                assert_ne!(
                    p,
                    last_camera.bits(dim),
                    "photon {pixel} dim {dim} = camera"
                );
                assert_ne!(pattern.bits(dim), last_camera.bits(dim));
            }
        }
        // Within a bounce, the choices are distinct and below 16.
        let bounce = [
            BOUNCE_DISC_ROTATION,
            BOUNCE_DISC_JITTER,
            BOUNCE_GLOSS,
            BOUNCE_PATH_LIGHT,
            BOUNCE_PATH_LOBE,
            BOUNCE_PATH_DIRECTION,
            BOUNCE_PATH_FRESNEL,
            BOUNCE_PATH_ROULETTE,
            BOUNCE_GATHER_DIRECTION,
            BOUNCE_GATHER_FRESNEL,
        ];
        // The photon choices, each with the dimensions it spans.
        let photon = [
            (PHOTON_BOUNCE_LOBE, 1),
            (PHOTON_BOUNCE_DIRECTION, 2),
            (PHOTON_BOUNCE_FRESNEL, 1),
        ];
        let mut used = [0u32; 16];
        for k in bounce {
            used[k as usize] += 1;
        }
        assert!(
            used.iter().all(|&n| n <= 1),
            "bounce choices collide: {used:?}"
        );
        let mut used = [0u32; 16];
        for (k, n) in photon {
            for d in k..k + n {
                used[d as usize] += 1;
            }
        }
        assert!(
            used.iter().all(|&n| n <= 1),
            "photon choices collide: {used:?}"
        );
    }

    #[test]
    fn permute_degenerate_lengths() {
        assert_eq!(permute(5, 0, 3), 0);
        assert_eq!(permute(0, 1, 3), 0);
        assert!(permute(u32::MAX - 1, u32::MAX, 99) < u32::MAX);
    }

    /// The cases proptest once found: sums that rounded into the next stratum.
    #[test]
    fn rounding_stays_in_the_stratum() {
        for (count, key) in [(256u32, 433_008_546u32), (165, 2_433_966_999)] {
            let mut seen = [false; 256];
            for s in 0..count {
                let v = stratified_1d(s, count, key);
                let [_, y] = cmj_2d(s, count, key);
                let i = (f64::from(v) * f64::from(count)) as usize;
                assert!(
                    !core::mem::replace(&mut seen[i], true),
                    "1d stratum {i} twice"
                );
                let yi = (f64::from(y) * f64::from(count)) as usize;
                assert!(yi < count as usize);
            }
        }
        assert!(f64::from(into_stratum(0.1, 1, 10)) * 10.0 >= 1.0);
        assert!((f64::from(into_stratum(1.0, 9, 10)) * 10.0) < 10.0);
    }

    #[test]
    fn index_splits_are_division_and_remainder() {
        for m in (1..=1100).chain([1 << 16, (1 << 31) - 1, 1 << 31, u32::MAX]) {
            for s in (0..2100).chain([u32::MAX - 1, u32::MAX, 1 << 31, m - 1, m, m.wrapping_add(1)])
            {
                assert_eq!(column_row(s, m), (s % m, s / m), "{s} over {m}");
                assert_eq!(below(s, m), s % m, "{s} below {m}");
            }
        }
    }

    #[test]
    fn every_point_in_order_is_each_point() {
        // Up to 1100 points: past 1024 the rows no longer fit the table, past 1088 the columns.
        for count in (1..=300).chain([1023, 1024, 1025, 1088, 1089, 1100]) {
            for key in [0, 1, 0x9E37_79B9, u32::MAX] {
                let pattern = Cmj::new(count).scrambled(key.wrapping_mul(count));
                let mut next = 0;
                pattern.for_each_point(|s, [x, y]| {
                    assert_eq!(s, next, "count {count}");
                    let [ex, ey] = pattern.point(s);
                    assert_eq!((x.to_bits(), y.to_bits()), (ex.to_bits(), ey.to_bits()));
                    next += 1;
                });
                assert_eq!(next, count, "count {count}");
            }
        }
    }

    #[test]
    fn over_is_the_division() {
        // What the pattern divides: zero, and sums of a whole index and a 24-bit jitter.
        let fixed = [
            0.0f32,
            1.0 / 16_777_216.0,
            1.0,
            3.0,
            16_777_215.0,
            33_554_432.0,
        ];
        let check = |a: f32| {
            let divisors = (1..=1100).chain((0..32).map(|k| 1u32 << k));
            for d in divisors.chain([3 << 20, u32::MAX]) {
                let expected = a / d as f32;
                assert_eq!(over(a, d).to_bits(), expected.to_bits(), "{a} / {d}");
            }
        };
        fixed.into_iter().for_each(check);
        let mut bits = 0x2545_F491u32;
        for _ in 0..5_000 {
            bits ^= bits << 13;
            bits ^= bits >> 17;
            bits ^= bits << 5;
            let whole = (bits >> 8) % 70_000;
            check(whole as f32 + (bits & 0xFF_FFFF) as f32 * (1.0 / 16_777_216.0));
        }
    }

    #[test]
    fn cmj_zero_count_does_not_panic() {
        let [x, y] = cmj_2d(3, 0, 1);
        assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
    }
}

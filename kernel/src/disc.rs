//! The unit-disc table: evenly spread points for soft shadows, angular jitter and lenses.
//!
//! A Vogel spiral (Vogel, "A better way to construct the sunflower head", Mathematical
//! Biosciences 1979): point `k` of `N` lies at radius `sqrt((k + 1/2) / N)` and angle
//! `k * pi * (3 - sqrt 5)` (the golden angle). Each point owns an equal area of the disc, and
//! neighbours are nearly equidistant, with no clumps and no grid-aligned gaps. The table is
//! constant data, so every target reads the same bits; a test regenerates it with `libm`.
//!
//! A sample picks a table point by a per-pixel rotation of its index, then jitters it within
//! about half the spacing of the points, so that many samples still cover the disc continuously.

/// The number of points in the table.
pub const DISC_POINTS: usize = 64;

/// The spiral's points, `[x, y]` in the unit disc.
pub const DISC: [[f32; 2]; DISC_POINTS] = [
    [0.088388346, 0.0],
    [-0.11288609, 0.10341291],
    [0.017279025, -0.19688559],
    [0.14228562, 0.18558638],
    [-0.2611116, -0.046186965],
    [0.2473477, -0.15734236],
    [-0.08273296, 0.3077625],
    [-0.15778074, -0.30379722],
    [0.34232107, 0.12501511],
    [-0.35612804, 0.14700449],
    [0.17167725, -0.36686432],
    [0.12686512, 0.404466],
    [-0.38237295, -0.22159293],
    [0.448567, -0.0986162],
    [-0.27375346, 0.38938612],
    [-0.06324339, -0.48804486],
    [0.38825238, 0.32721952],
    [-0.522466, 0.021605609],
    [0.38109884, -0.37924424],
    [-0.025496988, 0.5513959],
    [-0.36261675, -0.43453607],
    [0.574425, 0.07728807],
    [-0.48670912, 0.33863953],
    [0.13299693, -0.5911847],
    [0.30761498, 0.5368291],
    [-0.6013578, -0.19184956],
    [0.5841426, -0.2698887],
    [-0.25306517, 0.6046863],
    [-0.2258551, -0.6279347],
    [0.60097617, 0.31585622],
    [-0.6675333, 0.17595963],
    [0.37943053, -0.59010166],
    [0.12069909, 0.7023135],
    [-0.57200783, -0.442995],
    [0.7317019, -0.06062001],
    [-0.50576025, 0.54671204],
    [0.003684028, -0.7551814],
    [0.51430494, 0.56694615],
    [-0.7722949, -0.07157611],
    [0.6257873, -0.47495025],
    [-0.14238057, 0.7826495],
    [-0.42888394, -0.6815395],
    [0.78592014, 0.21538812],
    [-0.7334855, 0.37641266],
    [0.28986168, -0.7818521],
    [0.31791148, 0.7809416],
    [-0.7702639, -0.36504245],
    [0.8232633, -0.25382087],
    [-0.44015652, 0.7510491],
    [-0.18464324, -0.85985136],
    [0.72417736, 0.5144217],
    [-0.89015734, 0.1109386],
    [0.58705425, -0.6896954],
    [0.033319898, 0.91368884],
    [-0.64772695, -0.6572764],
    [0.93001413, 0.047552247],
    [-0.7243231, 0.5984718],
    [0.13097532, -0.9387667],
    [0.5422049, 0.7874493],
    [-0.93964905, -0.21621105],
    [0.8459368, -0.47927395],
    [-0.3024919, 0.93243563],
    [-0.4100971, -0.89910114],
    [0.91697586, 0.38902795],
];

/// Half the typical distance between neighbouring table points: the jitter radius.
pub const JITTER: f32 = 0.11;

/// Point `k` of the table (wrapping), moved by the jitter `(u, v)` in `[0, 1)^2` and kept in the
/// unit disc.
pub fn point(k: u32, u: f32, v: f32) -> [f32; 2] {
    let [x, y] = DISC[k as usize % DISC_POINTS];
    let x = x + (2.0 * u - 1.0) * JITTER;
    let y = y + (2.0 * v - 1.0) * JITTER;
    let r2 = x * x + y * y;
    if r2 > 1.0 {
        let s = 1.0 / libm::sqrtf(r2);
        [x * s, y * s]
    } else {
        [x, y]
    }
}

/// A uniform random point of the unit disc from `(u, v)` in `[0, 1)^2` (Shirley and Chiu's
/// concentric map), the plain random alternative the table is measured against.
pub fn concentric(u: f32, v: f32) -> [f32; 2] {
    let a = 2.0 * u - 1.0;
    let b = 2.0 * v - 1.0;
    if a == 0.0 && b == 0.0 {
        return [0.0, 0.0];
    }
    let quarter = core::f32::consts::FRAC_PI_4;
    let (r, theta) = if a * a > b * b {
        (a, quarter * (b / a))
    } else {
        (b, 2.0 * quarter - quarter * (a / b))
    };
    [r * libm::cosf(theta), r * libm::sinf(theta)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_the_vogel_spiral() {
        let golden = core::f64::consts::PI * (3.0 - libm::sqrt(5.0));
        for (k, p) in DISC.iter().enumerate() {
            let r = libm::sqrt((k as f64 + 0.5) / DISC_POINTS as f64);
            let a = k as f64 * golden;
            let (x, y) = ((r * libm::cos(a)) as f32, (r * libm::sin(a)) as f32);
            assert!(
                (x - p[0]).abs() <= f32::EPSILON && (y - p[1]).abs() <= f32::EPSILON,
                "{k}"
            );
        }
    }

    #[test]
    fn evenly_spread() {
        // No two points closer than 0.19 (a uniform random set of 64 has pairs 10 times closer).
        let mut min = f32::MAX;
        for (i, a) in DISC.iter().enumerate() {
            for b in &DISC[i + 1..] {
                let d = libm::sqrtf((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]));
                min = min.min(d);
            }
        }
        assert!(min > 0.19, "{min}");
        // Equal areas: half the points lie within radius sqrt(1/2).
        let inner = DISC
            .iter()
            .filter(|p| p[0] * p[0] + p[1] * p[1] < 0.5)
            .count();
        assert_eq!(inner, DISC_POINTS / 2);
    }

    #[test]
    fn jittered_points_stay_in_the_disc() {
        for k in 0..DISC_POINTS as u32 * 4 {
            for (u, v) in [(0.0, 0.0), (0.999, 0.999), (0.5, 0.0), (0.0, 0.999)] {
                let [x, y] = point(k, u, v);
                assert!(x * x + y * y <= 1.0 + 1e-6);
            }
        }
        let [x, y] = concentric(0.999_999, 0.5);
        assert!(x * x + y * y <= 1.0 + 1e-6);
        assert_eq!(concentric(0.5, 0.5), [0.0, 0.0]);
    }
}

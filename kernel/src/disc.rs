//! The unit-disc table: evenly spread points for soft shadows, angular jitter and lenses.
//!
//! Vogel spirals (Vogel, "A better way to construct the sunflower head", Mathematical
//! Biosciences 1979): point `k` of `N` lies at radius `sqrt((k + 1/2) / N)` and angle
//! `k * pi * (3 - sqrt 5)` (the golden angle). Each point owns an equal area of the disc, and
//! neighbours are nearly equidistant, with no clumps and no grid-aligned gaps. The table holds the
//! spirals of 1, 2, 4, ..., 64 points, so that `n` rays use a spiral that is itself an even spread
//! of `n` points (a subset of one large spiral is not: every eighth point of a spiral lies along
//! one of its arms). It is constant data, so every target reads the same bits; a test regenerates
//! it with `libm`.
//!
//! A shading point turns the whole spiral by a random angle, and each ray jitters its point
//! within about half the spiral's spacing, so that many samples cover the disc continuously.

/// The largest spiral in the table.
pub const DISC_POINTS: usize = 64;

/// Vogel spirals of 1, 2, 4, ..., 64 points, one after the other: the spiral of `m` points
/// starts at entry `m - 1`.
// Generated from the formula above and checked against it by a test; digits are kept as
// generated, whatever they happen to resemble.
#[allow(clippy::excessive_precision, clippy::approx_constant)]
pub const DISC: [[f32; 2]; 2 * DISC_POINTS - 1] = [
    // 1 point
    [0.70710678, 0.0],
    // 2 points
    [0.5, 0.0],
    [-0.6385802, 0.58499175],
    // 4 points
    [0.35355339, 0.0],
    [-0.45154438, 0.41365164],
    [0.0691161, -0.78754236],
    [0.56914244, 0.7423455],
    // 8 points
    [0.25, 0.0],
    [-0.3192901, 0.29249588],
    [0.048872466, -0.55687654],
    [0.40244448, 0.52491756],
    [-0.7385351, -0.130636463],
    [0.6996049, -0.4450314],
    [-0.23400416, 0.8704838],
    [-0.4462713, -0.85926825],
    // 16 points
    [0.176776695, 0.0],
    [-0.22577219, 0.20682582],
    [0.03455805, -0.39377118],
    [0.28457122, 0.37117276],
    [-0.5222232, -0.09237393],
    [0.4946954, -0.31468471],
    [-0.165465927, 0.615525],
    [-0.31556147, -0.607594404],
    [0.68464216, 0.25003022],
    [-0.7122561, 0.29400896],
    [0.3433545, -0.73372862],
    [0.25373024, 0.808932],
    [-0.7647459, -0.44318588],
    [0.897134, -0.1972324],
    [-0.5475069, 0.77877223],
    [-0.126486773, -0.9760897],
    // 32 points
    [0.125, 0.0],
    [-0.15964505, 0.14624794],
    [0.024436233, -0.27843827],
    [0.20122224, 0.26245878],
    [-0.36926756, -0.065318231],
    [0.34980247, -0.2225157],
    [-0.11700208, 0.4352419],
    [-0.22313565, -0.42963412],
    [0.48411512, 0.17679806],
    [-0.5036411, 0.20789573],
    [0.2427883, -0.51882448],
    [0.17941437, 0.5720013],
    [-0.540757, -0.31337974],
    [0.634369523, -0.13946436],
    [-0.38714585, 0.55067513],
    [-0.08943965, -0.690199644],
    [0.549071757, 0.46275826],
    [-0.7388785, 0.030554945],
    [0.53895513, -0.5363323],
    [-0.036058186, 0.77979152],
    [-0.512817532, -0.6145268],
    [0.8123596, 0.109301834],
    [-0.6883106, 0.47890862],
    [0.18808606, -0.83606138],
    [0.43503327, 0.75919105],
    [-0.8504484, -0.27131624],
    [0.8261024, -0.38168026],
    [-0.3578882, 0.8551556],
    [-0.31940733, -0.88803376],
    [0.84990864, 0.44668816],
    [-0.94403465, 0.2488445],
    [0.5365958, -0.83452977],
    // 64 points
    [0.088388348, 0.0],
    [-0.11288609, 0.10341291],
    [0.017279026, -0.19688559],
    [0.14228561, 0.18558638],
    [-0.2611116, -0.046186964],
    [0.2473477, -0.15734236],
    [-0.08273296, 0.3077625],
    [-0.15778073, -0.303797202],
    [0.34232108, 0.12501511],
    [-0.35612804, 0.14700448],
    [0.17167725, -0.36686431],
    [0.12686512, 0.404466],
    [-0.38237295, -0.22159294],
    [0.448567, -0.0986162],
    [-0.27375345, 0.38938612],
    [-0.06324339, -0.48804485],
    [0.388252363, 0.327219502],
    [-0.522466, 0.0216056085],
    [0.381098824, -0.37924423],
    [-0.025496988, 0.5513959],
    [-0.36261675, -0.43453606],
    [0.574425, 0.07728807],
    [-0.48670912, 0.33863953],
    [0.13299693, -0.5911847],
    [0.30761497, 0.5368291],
    [-0.6013578, -0.1918495522],
    [0.5841426, -0.2698887],
    [-0.25306517, 0.6046863],
    [-0.2258551, -0.6279347],
    [0.60097616, 0.31585623],
    [-0.6675333, 0.175959636],
    [0.37943053, -0.59010166],
    [0.12069909, 0.7023135],
    [-0.57200781, -0.442995],
    [0.7317019, -0.06062001],
    [-0.50576027, 0.54671203],
    [0.003684028, -0.7551814],
    [0.51430495, 0.56694614],
    [-0.7722949, -0.07157611],
    [0.6257873, -0.47495026],
    [-0.14238057, 0.7826495],
    [-0.42888394, -0.6815395],
    [0.78592013, 0.215388125],
    [-0.7334855, 0.37641266],
    [0.28986168, -0.7818521],
    [0.31791147, 0.7809416],
    [-0.7702639, -0.36504245],
    [0.8232633, -0.25382087],
    [-0.44015653, 0.7510491],
    [-0.18464324, -0.85985137],
    [0.72417736, 0.5144217],
    [-0.89015736, 0.1109386],
    [0.58705426, -0.6896954],
    [0.0333198996, 0.91368883],
    [-0.64772696, -0.6572764],
    [0.93001413, 0.047552248],
    [-0.7243231, 0.5984718],
    [0.13097532, -0.9387667],
    [0.5422049, 0.7874493],
    [-0.93964902, -0.216211044],
    [0.8459368, -0.47927395],
    [-0.3024919, 0.932435602],
    [-0.4100971, -0.89910115],
    [0.91697587, 0.389027966],
];

/// The spiral of `m` points, for `m` a power of two up to [`DISC_POINTS`].
pub fn spiral(m: usize) -> &'static [[f32; 2]] {
    let m = m.clamp(1, DISC_POINTS);
    let m = if m.is_power_of_two() {
        m
    } else {
        m.next_power_of_two() / 2
    };
    DISC.get(m - 1..2 * m - 1).unwrap_or(&DISC[..1])
}

/// The spiral that serves `n` rays: the largest with at most `n` points (rays beyond it cycle
/// through it again, with fresh jitter).
pub fn spiral_for(n: u32) -> &'static [[f32; 2]] {
    spiral((n as usize).min(DISC_POINTS))
}

/// Half the typical distance between neighbouring points of the 64-point spiral: the jitter
/// radius there, scaled by `sqrt(64 / m)` for the spiral of `m` points.
pub const JITTER: f32 = 0.11;

/// Point `k` of `spiral` (wrapping), moved by the jitter `(u, v)` in `[0, 1)^2` scaled to the
/// spiral's spacing, and kept in the unit disc.
pub fn point(spiral: &[[f32; 2]], k: u32, u: f32, v: f32) -> [f32; 2] {
    point_with_jitter(spiral, k, u, v, 1.0)
}

/// [`point`] with its jitter scaled by `amount` (0: the bare table points; 1: [`point`], bit for
/// bit).
pub fn point_with_jitter(spiral: &[[f32; 2]], k: u32, u: f32, v: f32, amount: f32) -> [f32; 2] {
    let m = spiral.len().max(1);
    let [x, y] = spiral.get(k as usize % m).copied().unwrap_or([0.0, 0.0]);
    // Half the spacing of m points over the unit disc's area: sqrt(pi / m) / 2.
    let jitter = JITTER * libm::sqrtf(DISC_POINTS as f32 / m as f32) * amount;
    let x = x + (2.0 * u - 1.0) * jitter;
    let y = y + (2.0 * v - 1.0) * jitter;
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
    fn jitter_amount_limits() {
        let spiral = spiral_for(16);
        for k in 0..16 {
            let (u, v) = (0.9, 0.13);
            // No jitter: the bare table point; full jitter: `point`, bit for bit.
            assert_eq!(point_with_jitter(spiral, k, u, v, 0.0), spiral[k as usize]);
            assert_eq!(
                point_with_jitter(spiral, k, u, v, 1.0),
                point(spiral, k, u, v)
            );
        }
    }

    #[test]
    fn table_is_the_vogel_spirals() {
        let golden = core::f64::consts::PI * (3.0 - libm::sqrt(5.0));
        let mut m = 1;
        while m <= DISC_POINTS {
            let s = spiral(m);
            assert_eq!(s.len(), m);
            for (k, p) in s.iter().enumerate() {
                let r = libm::sqrt((k as f64 + 0.5) / m as f64);
                let a = k as f64 * golden;
                let (x, y) = ((r * libm::cos(a)) as f32, (r * libm::sin(a)) as f32);
                assert!((x - p[0]).abs() <= f32::EPSILON && (y - p[1]).abs() <= f32::EPSILON);
            }
            m *= 2;
        }
        assert_eq!(spiral_for(5).len(), 4);
        assert_eq!(spiral_for(1000).len(), 64);
        assert_eq!(spiral_for(0).len(), 1);
    }

    #[test]
    fn evenly_spread() {
        // No two points of the 64-point spiral closer than 0.19 (a uniform random set of 64 has
        // pairs 10 times closer), and equal areas: half the points within radius sqrt(1/2).
        let s = spiral(DISC_POINTS);
        let mut min = f32::MAX;
        for (i, a) in s.iter().enumerate() {
            for b in &s[i + 1..] {
                let d = libm::sqrtf((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]));
                min = min.min(d);
            }
        }
        assert!(min > 0.19, "{min}");
        let inner = s.iter().filter(|p| p[0] * p[0] + p[1] * p[1] < 0.5).count();
        assert_eq!(inner, DISC_POINTS / 2);
    }

    #[test]
    fn jittered_points_stay_in_the_disc() {
        for m in [1, 2, 8, 64] {
            for k in 0..DISC_POINTS as u32 * 4 {
                for (u, v) in [(0.0, 0.0), (0.999, 0.999), (0.5, 0.0), (0.0, 0.999)] {
                    let [x, y] = point(spiral(m), k, u, v);
                    assert!(x * x + y * y <= 1.0 + 1e-6);
                }
            }
        }
        let [x, y] = concentric(0.999_999, 0.5);
        assert!(x * x + y * y <= 1.0 + 1e-6);
        assert_eq!(concentric(0.5, 0.5), [0.0, 0.0]);
    }
}

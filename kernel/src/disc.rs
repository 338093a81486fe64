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
    [0.0883883461356163, 0.0],
    [-0.11288609355688095, 0.10341291129589081],
    [0.01727902516722679, -0.1968855857849121],
    [0.14228561520576477, 0.1855863779783249],
    [-0.2611115872859955, -0.046186964958906174],
    [0.24734769761562347, -0.1573423594236374],
    [-0.08273296058177948, 0.3077625036239624],
    [-0.1577807366847992, -0.3037972152233124],
    [0.3423210680484772, 0.12501510977745056],
    [-0.3561280369758606, 0.14700448513031006],
    [0.17167724668979645, -0.36686432361602783],
    [0.12686511874198914, 0.40446600317955017],
    [-0.3823729455471039, -0.22159293293952942],
    [0.4485670030117035, -0.09861619770526886],
    [-0.27375346422195435, 0.3893861174583435],
    [-0.06324338912963867, -0.4880448579788208],
    [0.3882523775100708, 0.32721951603889465],
    [-0.5224660038948059, 0.021605608984827995],
    [0.38109883666038513, -0.37924423813819885],
    [-0.025496987625956535, 0.5513958930969238],
    [-0.36261674761772156, -0.43453606963157654],
    [0.5744249820709229, 0.07728806883096695],
    [-0.4867091178894043, 0.3386395275592804],
    [0.13299693167209625, -0.591184675693512],
    [0.3076149821281433, 0.5368291139602661],
    [-0.6013578176498413, -0.19184955954551697],
    [0.5841426253318787, -0.269888699054718],
    [-0.25306516885757446, 0.6046863198280334],
    [-0.22585509717464447, -0.6279346942901611],
    [0.6009761691093445, 0.3158562183380127],
    [-0.667533278465271, 0.17595963180065155],
    [0.37943053245544434, -0.5901016592979431],
    [0.12069909274578094, 0.7023134827613831],
    [-0.5720078349113464, -0.44299501180648804],
    [0.7317019104957581, -0.060620009899139404],
    [-0.5057602524757385, 0.5467120409011841],
    [0.0036840280517935753, -0.7551813721656799],
    [0.5143049359321594, 0.5669461488723755],
    [-0.7722948789596558, -0.07157611101865768],
    [0.6257873177528381, -0.47495025396347046],
    [-0.14238056540489197, 0.7826495170593262],
    [-0.42888393998146057, -0.6815394759178162],
    [0.7859201431274414, 0.21538811922073364],
    [-0.7334855198860168, 0.37641265988349915],
    [0.28986167907714844, -0.781852126121521],
    [0.3179114758968353, 0.7809416055679321],
    [-0.7702639102935791, -0.36504244804382324],
    [0.8232632875442505, -0.25382086634635925],
    [-0.4401565194129944, 0.7510491013526917],
    [-0.1846432387828827, -0.8598513603210449],
    [0.724177360534668, 0.5144217014312744],
    [-0.8901573419570923, 0.11093860119581223],
    [0.5870542526245117, -0.689695417881012],
    [0.03331989794969559, 0.9136888384819031],
    [-0.6477269530296326, -0.6572763919830322],
    [0.9300141334533691, 0.04755224660038948],
    [-0.7243230938911438, 0.5984718203544617],
    [0.13097532093524933, -0.9387667179107666],
    [0.5422049164772034, 0.787449300289154],
    [-0.9396490454673767, -0.21621105074882507],
    [0.8459367752075195, -0.4792739450931549],
    [-0.3024919033050537, 0.9324356317520142],
    [-0.4100970923900604, -0.8991011381149292],
    [0.9169758558273315, 0.3890279531478882],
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
        for i in 0..DISC_POINTS {
            for j in i + 1..DISC_POINTS {
                let (a, b) = (DISC[i], DISC[j]);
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

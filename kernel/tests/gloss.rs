//! Angular jitter: every jittered direction lies in its cone, and a zero angle is the mirror.

use fuji_kernel::disc::{DISC_POINTS, concentric, point, spiral};
use fuji_kernel::rng::Stream;
use fuji_kernel::scatter::jitter_direction;
use glam::Vec3;

#[test]
fn jittered_directions_stay_in_the_cone() {
    for k in 0..2000u32 {
        let s = Stream::new(4, k, 0);
        let d = Vec3::new(s.uniform(0) - 0.5, s.uniform(1) - 0.5, s.uniform(2) - 0.5).normalize();
        for angle_deg in [0.5f32, 5.0, 20.0, 60.0, 89.0] {
            let angle = angle_deg.to_radians();
            let tan = libm::tanf(angle);
            let table = point(spiral(DISC_POINTS), k, s.uniform(3), s.uniform(4));
            for p in [
                table,
                concentric(s.uniform(5), s.uniform(6)),
                [1.0, 0.0],
                [0.0, -1.0],
            ] {
                let j = jitter_direction(d, tan, p);
                assert!((j.length() - 1.0).abs() < 1e-5);
                let between = libm::acosf(j.dot(d).clamp(-1.0, 1.0));
                assert!(
                    between <= angle + 1e-3,
                    "{angle_deg}: {}",
                    between.to_degrees()
                );
            }
        }
    }
}

#[test]
fn rim_points_reach_the_cone_edge() {
    let d = Vec3::new(0.3, -0.5, 0.8).normalize();
    let angle = 10.0f32.to_radians();
    let j = jitter_direction(d, libm::tanf(angle), [0.0, 1.0]);
    assert!((libm::acosf(j.dot(d)) - angle).abs() < 1e-4);
}

#[test]
fn zero_angle_is_the_mirror() {
    let d = Vec3::new(0.3, -0.5, 0.8).normalize();
    for p in [[0.0, 0.0], [0.7, -0.7], [1.0, 0.0]] {
        assert_eq!(jitter_direction(d, 0.0, p), d);
    }
}

//! The sRGB transfer function (IEC 61966-2-1), for 8-bit output images.

/// The 8-bit sRGB code of a linear value, clamped to `[0, 1]`; NaN encodes as 0.
pub fn encode(linear: f32) -> u8 {
    if !(linear > 0.0) {
        return 0;
    }
    let c = linear.min(1.0);
    let v = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * libm::powf(c, 1.0 / 2.4) - 0.055
    };
    // Round to nearest; `as` saturates.
    (v * 255.0 + 0.5) as u8
}

/// The linear value of an 8-bit sRGB code.
pub fn decode(code: u8) -> f32 {
    let c = f32::from(code) / 255.0;
    if c <= 0.040_45 {
        c / 12.92
    } else {
        libm::powf((c + 0.055) / 1.055, 2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_every_code() {
        for code in 0..=255u8 {
            assert_eq!(encode(decode(code)), code);
        }
    }

    #[test]
    fn limits() {
        assert_eq!(encode(f32::NAN), 0);
        assert_eq!(encode(-1.0), 0);
        assert_eq!(encode(2.0), 255);
        assert_eq!(encode(f32::INFINITY), 255);
        assert_eq!(encode(0.5), 188);
    }
}

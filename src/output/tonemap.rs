//! From linear radiance to display values: tone mapping into [0, 1], then the gamma encoding,
//! for 8-bit output (PNG, `Film::to_rgb8`) and for comparisons judged as a viewer sees them.

use crate::scene::{Gamma, Tonemap};

/// One pixel's tone mapping and encoding.
pub fn display(c: [f32; 3], tonemap: Tonemap, gamma: Gamma) -> [u8; 3] {
    let mapped = tone_map(c, tonemap);
    mapped.map(|x| (encode(x, gamma) * 255.0 + 0.5).clamp(0.0, 255.0) as u8)
}

/// Brings a colour into [0, 1]: `max_to_one` divides by the largest channel when it exceeds 1
/// (keeping hue), `clamp` clips each channel.
pub fn tone_map(c: [f32; 3], tonemap: Tonemap) -> [f32; 3] {
    let c = c.map(|x| if x.is_finite() { x.max(0.0) } else { 0.0 });
    match tonemap {
        Tonemap::Clamp => c.map(|x| x.min(1.0)),
        Tonemap::MaxToOne => {
            let m = c[0].max(c[1]).max(c[2]);
            if m > 1.0 { c.map(|x| x / m) } else { c }
        }
    }
}

/// Applies `gamma` to one tone-mapped channel in [0, 1]: `x^(1/g)` for `Gamma::Power(g)`,
/// or the sRGB transfer function.
pub fn encode(x: f32, gamma: Gamma) -> f32 {
    match gamma {
        Gamma::Power(1.0) => x,
        Gamma::Power(g) => x.powf(1.0 / g as f32),
        Gamma::Srgb => {
            if x <= 0.003_130_8 {
                12.92 * x
            } else {
                1.055 * x.powf(1.0 / 2.4) - 0.055
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_to_one_keeps_hue_and_clamp_clips() {
        assert_eq!(tone_map([2.0, 1.0, 0.5], Tonemap::MaxToOne), [1.0, 0.5, 0.25]);
        assert_eq!(tone_map([2.0, 1.0, 0.5], Tonemap::Clamp), [1.0, 1.0, 0.5]);
        assert_eq!(tone_map([0.5, 0.25, 0.0], Tonemap::MaxToOne), [0.5, 0.25, 0.0]);
    }

    #[test]
    fn srgb_encodes_the_standard_points() {
        assert!((encode(0.5, Gamma::Srgb) - 0.735_357).abs() < 1e-5);
        assert_eq!(encode(0.0, Gamma::Srgb), 0.0);
        assert!((encode(1.0, Gamma::Srgb) - 1.0).abs() < 1e-6);
        assert_eq!(encode(0.25, Gamma::Power(1.0)), 0.25);
        assert!((encode(0.25, Gamma::Power(2.0)) - 0.5).abs() < 1e-6);
    }
}

//! fdlibm's polynomial kernels, inlined into the hot loops where the platform's routines would
//! be a call: sin and cos of the instrument angles in the compensation (blocks 1 and 2, spec
//! section 4), atan2 of the planetocentric coordinates and Euler angles (blocks 5 and 6). Plain
//! products and sums, one rounding each, so they give the same bits on every CPU; each is within
//! 1 ulp of the platform's routine (tests below). Arguments outside their ranges go to
//! [`super::sin_cos`] and [`super::atan2`].

use super::{atan2, sin_cos};

/// `(sin x, cos x)` for the compensation's hot loop, inlined into it: for |x| < 3π/4, the range
/// of every instrument angle, by the polynomial kernels of fdlibm (below), half the
/// instructions of the general routine; beyond, [`sin_cos`]. Within 1 ulp of the correctly
/// rounded values for |x| ≤ π/4; for π/4 < |x| < 3π/4 the reduced argument x ∓ π/2 is off by at
/// most 2e-21 (the neglected part of π/2), an absolute error that only matters to a result near
/// zero. Not for general use: inlined into the cold branches of other callers, the kernels made the
/// mechanization benchmark 30 % slower.
// The constants are written as fdlibm prints them, so they can be checked against it.
#[allow(clippy::excessive_precision)]
#[inline(always)]
pub fn fast_sin_cos(x: f64) -> (f64, f64) {
    // fdlibm's split of π/2: the first 33 bits (so x − PIO2_HI is exact for
    // π/4 ≤ |x| ≤ 3π/4, Sterbenz) and the next 53.
    const PIO2_HI: f64 = 1.570_796_326_734_125_614_17;
    const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11;
    const FRAC_PI_4: f64 = core::f64::consts::FRAC_PI_4;
    let magnitude = x.abs();
    if magnitude <= FRAC_PI_4 {
        (kernel_sin(x), kernel_cos(x))
    } else if magnitude < 3.0 * FRAC_PI_4 {
        let sign = if x > 0.0 { 1.0 } else { -1.0 };
        let reduced = (x - sign * PIO2_HI) - sign * PIO2_LO;
        // x = reduced ± π/2: sin x = ±cos(reduced), cos x = ∓sin(reduced).
        (sign * kernel_cos(reduced), -sign * kernel_sin(reduced))
    } else {
        sin_cos(x)
    }
}

// The kernels and their coefficients are fdlibm's __kernel_sin and __kernel_cos (k_sin.c and
// k_cos.c, also in musl and the libm crate), with a zero tail:
// Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
// Developed at SunSoft, a Sun Microsystems, Inc. business.
// Permission to use, copy, modify, and distribute this software is freely granted, provided that
// this notice is preserved.

/// sin x for |x| ≤ π/4: x + x³ P(x²), |error of P| < 2^-58 relative.
#[allow(clippy::excessive_precision)]
#[inline(always)]
fn kernel_sin(x: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_243_48e-01;
    const S2: f64 = 8.333_333_333_322_489_461_24e-03;
    const S3: f64 = -1.984_126_982_985_794_931_34e-04;
    const S4: f64 = 2.755_731_370_707_006_767_89e-06;
    const S5: f64 = -2.505_076_025_340_686_341_95e-08;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    let z = x * x;
    let w = z * z;
    let r = z * w * (z * S6 + S5) + (z * (z * S4 + S3) + S2);
    z * x * (z * r + S1) + x
}

/// cos x for |x| ≤ π/4: 1 − x²/2 + x⁴ Q(x²), the 1 − x²/2 part kept exact to the last bit.
#[allow(clippy::excessive_precision)]
#[inline(always)]
fn kernel_cos(x: f64) -> f64 {
    const C1: f64 = 4.166_666_666_666_660_190_37e-02;
    const C2: f64 = -1.388_888_888_887_410_957_49e-03;
    const C3: f64 = 2.480_158_728_947_672_941_78e-05;
    const C4: f64 = -2.755_731_435_139_066_330_35e-07;
    const C5: f64 = 2.087_572_321_298_174_827_90e-09;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let z = x * x;
    let w = z * z;
    let r = w * w * (z * (z * C6 + C5) + C4) + z * (z * (z * C3 + C2) + C1);
    let half_z = 0.5 * z;
    let one_minus = 1.0 - half_z;
    one_minus + (z * r + ((1.0 - one_minus) - half_z))
}

/// `atan2(y, x)` for the coordinates and Euler angles of every output sample, inlined into
/// them: fdlibm's atan (s_atan.c, in musl and the libm crate) on |y|/|x| with its five
/// intervals and hi/lo constants, each reduction written on y and x directly so that one
/// division serves, then the quadrant of e_atan2.c. Within 1 ulp of the correctly rounded value
/// and a third faster than glibc's routine. Zeros, infinities, NaN and magnitudes beyond 1e300
/// (where the reductions could overflow) go to [`atan2`].
#[allow(clippy::excessive_precision)]
#[inline(always)]
pub fn fast_atan2(y: f64, x: f64) -> f64 {
    // atan of 0.5, 1 (π/4), 1.5 and ∞ (π/2), split hi + lo, and π for the left half-plane; the
    // hi parts of π/4, π/2 and π are core's constants, the doubles fdlibm prints.
    use core::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI as PI_HI};
    const ATAN_HALF: (f64, f64) = (
        4.636_476_090_008_060_935_15e-01,
        2.269_877_745_296_168_709_24e-17,
    );
    const ATAN_ONE: (f64, f64) = (FRAC_PI_4, 3.061_616_997_868_383_017_93e-17);
    const ATAN_THREE_HALVES: (f64, f64) = (
        9.827_937_232_473_290_540_82e-01,
        1.390_331_103_123_099_845_16e-17,
    );
    const ATAN_INFINITY: (f64, f64) = (FRAC_PI_2, 6.123_233_995_736_766_035_87e-17);
    const PI: (f64, f64) = (PI_HI, 1.224_646_799_147_353_177_20e-16);
    let (ax, ay) = (x.abs(), y.abs());
    let largest = ax.max(ay);
    if !(largest > 0.0 && largest < 1e300) {
        return atan2(y, x);
    }
    // atan(|y|/|x|) = base + atan(t), |t| ≤ 7/16, the kernel's range.
    let (t, (base_hi, base_lo)) = if ay < 0.4375 * ax {
        (ay / ax, (0.0, 0.0))
    } else if ay < 0.6875 * ax {
        ((2.0 * ay - ax) / (2.0 * ax + ay), ATAN_HALF)
    } else if ay < 1.1875 * ax {
        ((ay - ax) / (ay + ax), ATAN_ONE)
    } else if ay < 2.4375 * ax {
        ((ay - 1.5 * ax) / (ax + 1.5 * ay), ATAN_THREE_HALVES)
    } else {
        (-ax / ay, ATAN_INFINITY)
    };
    let first_quadrant = base_hi - ((t * kernel_atan(t) - base_lo) - t);
    let upper_half = if x < 0.0 {
        PI.0 - (first_quadrant - PI.1)
    } else {
        first_quadrant
    };
    upper_half.copysign(y)
}

// The coefficients are fdlibm's s_atan.c, under the notice above.

/// (t − atan t)/t for |t| ≤ 7/16: t² P(t²) with P of degree 10, split into odd and even parts.
#[allow(clippy::excessive_precision)]
#[inline(always)]
fn kernel_atan(t: f64) -> f64 {
    const AT: [f64; 11] = [
        3.333_333_333_333_293_180_27e-01,
        -1.999_999_999_987_648_324_76e-01,
        1.428_571_427_250_346_637_11e-01,
        -1.111_111_040_546_235_578_80e-01,
        9.090_887_133_436_506_561_96e-02,
        -7.691_876_205_044_829_994_95e-02,
        6.661_073_137_387_531_206_69e-02,
        -5.833_570_133_790_573_486_45e-02,
        4.976_877_994_615_932_360_17e-02,
        -3.653_157_274_421_691_552_70e-02,
        1.628_582_011_536_578_236_23e-02,
    ];
    let z = t * t;
    let w = z * z;
    let even = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let odd = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    even + odd
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Units in the last place between `value` and `reference` (the spacing at |reference|, at
    /// least that at 2^-30 so that values near zero are judged on their absolute error).
    fn ulps(value: f64, reference: f64) -> f64 {
        let spacing = f64::EPSILON * reference.abs().max(2.0_f64.powi(-30));
        (value - reference).abs() / spacing
    }

    /// The kernels against the platform's sin and cos on a fine grid over ±3π/4 and across the
    /// switch points, and the library beyond.
    #[test]
    fn fast_sin_cos_is_within_an_ulp_of_the_platform() {
        let limit = 3.0 * core::f64::consts::FRAC_PI_4;
        let mut worst: f64 = 0.0;
        let steps = 200_001;
        for step in 0..steps {
            let x = -1.2 * limit + 2.4 * limit * step as f64 / (steps - 1) as f64;
            let (s, c) = fast_sin_cos(x);
            worst = worst.max(ulps(s, x.sin())).max(ulps(c, x.cos()));
        }
        for edge in [
            core::f64::consts::FRAC_PI_4,
            limit,
            core::f64::consts::FRAC_PI_2,
        ] {
            let mut x = edge;
            for _ in 0..64 {
                for probe in [x, -x] {
                    let (s, c) = fast_sin_cos(probe);
                    worst = worst.max(ulps(s, probe.sin())).max(ulps(c, probe.cos()));
                }
                x = f64::from_bits(x.to_bits() - 1);
            }
        }
        assert!(worst <= 1.0, "worst {worst} ulp");
        assert_eq!(fast_sin_cos(0.0), (0.0, 1.0));
        assert_eq!(fast_sin_cos(10.0), (10.0_f64.sin(), 10.0_f64.cos()));
        let (s, c) = fast_sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }

    /// Against the platform's atan2 at random angles over all four quadrants and at magnitudes
    /// from 1e-10 to 1e14, across each interval boundary of the reduction, and bit for bit at
    /// the signed zeros, infinities and NaN.
    #[test]
    fn fast_atan2_is_within_an_ulp_of_the_platform() {
        let mut worst: f64 = 0.0;
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        for sample in 0..400_000_u32 {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let angle =
                ((seed >> 11) as f64 / (1_u64 << 53) as f64 - 0.5) * 2.0 * core::f64::consts::PI;
            let radius = 10.0_f64.powf(f64::from(sample % 97) / 4.0 - 10.0);
            let (y, x) = (radius * angle.sin(), radius * angle.cos());
            worst = worst.max(ulps(fast_atan2(y, x), y.atan2(x)));
        }
        for ratio in [0.4375, 0.6875, 1.1875, 2.4375] {
            let mut y = ratio;
            for _ in 0..64 {
                for (sy, sx) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
                    let (py, px) = (sy * y, sx * 1.0);
                    worst = worst.max(ulps(fast_atan2(py, px), py.atan2(px)));
                }
                y = f64::from_bits(y.to_bits() + 1);
            }
        }
        assert!(worst <= 1.0, "worst {worst} ulp");
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e305,
        ];
        for y in special {
            for x in special {
                let (ours, platform) = (fast_atan2(y, x), y.atan2(x));
                assert!(
                    ours.to_bits() == platform.to_bits() || (ours.is_nan() && platform.is_nan()),
                    "atan2({y}, {x}): {ours} against {platform}"
                );
            }
        }
    }
}

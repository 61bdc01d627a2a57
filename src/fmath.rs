//! Deterministic `f32` helpers for the per-vertex stages.
//!
//! Built from `+ - * /` and integer conversions only, so they give the same
//! bits on x86-64 (SSE) and on Cortex-M (FPU or soft float). std's methods
//! would differ between host and firmware; micromath's are too coarse for a
//! camera (its sqrt is a bit trick good to a few per cent).

/// `x.floor()` for finite `x` (values past 2^31 are returned unchanged: they are integers).
pub fn floor(x: f32) -> f32 {
    if !(x.abs() < 2_147_483_648.0) {
        return x;
    }
    let t = x as i32 as f32;
    if t > x { t - 1.0 } else { t }
}

/// Square root, within 1 ulp: a bit-level first guess refined by three Newton steps.
///
/// ```
/// assert!((fixel::fmath::sqrt(2.0) - core::f32::consts::SQRT_2).abs() < 1e-6);
/// assert_eq!(fixel::fmath::sqrt(0.0), 0.0);
/// ```
pub fn sqrt(x: f32) -> f32 {
    if !(x > 0.0) || !x.is_finite() {
        return if x == 0.0 || x.is_infinite() && x > 0.0 {
            x
        } else {
            f32::NAN
        };
    }
    let mut y = f32::from_bits((x.to_bits() >> 1) + 0x1fbd_1df5);
    for _ in 0..3 {
        y = 0.5 * (y + x / y);
    }
    y
}

/// `(sin x, cos x)`, absolute error under 2e-7 for |x| < 2^12, reduced by
/// multiples of pi/2 with a two-part constant.
///
/// ```
/// let (s, c) = fixel::fmath::sin_cos(1.0);
/// assert!((s - 0.841_470_98).abs() < 1e-6 && (c - 0.540_302_3).abs() < 1e-6);
/// ```
pub fn sin_cos(x: f32) -> (f32, f32) {
    if !x.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    const FRAC_2_PI: f32 = core::f32::consts::FRAC_2_PI;
    const PIO2_HI: f32 = core::f32::consts::FRAC_PI_2; // f32 nearest pi/2
    const PIO2_LO: f32 = -4.371_139e-8; // pi/2 - PIO2_HI
    let k = floor(x * FRAC_2_PI + 0.5);
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let r2 = r * r;
    // Taylor polynomials, |r| <= pi/4 (+ a little): error < 1e-8 before rounding.
    let s = r
        * (1.0
            + r2 * (-1.0 / 6.0
                + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (1.0 / 362_880.0)))));
    let c = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40_320.0 + r2 * (-1.0 / 3_628_800.0)))));
    match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

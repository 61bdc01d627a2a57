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

/// Square root, within 1 ulp for every positive `f32` (subnormals
/// included): a bit-level first guess refined by three Newton steps.
///
/// ```
/// assert!((fixel::fmath::sqrt(2.0) - core::f32::consts::SQRT_2).abs() < 1e-6);
/// assert_eq!(fixel::fmath::sqrt(0.0), 0.0);
/// assert!((fixel::fmath::sqrt(1e-40) / 1e-20 - 1.0).abs() < 1e-5); // subnormal
/// ```
pub fn sqrt(x: f32) -> f32 {
    if !(x > 0.0) || !x.is_finite() {
        return if x == 0.0 || x.is_infinite() && x > 0.0 {
            x
        } else {
            f32::NAN
        };
    }
    // Subnormals: the bit-level guess needs a normal number; scale by 2^64
    // (exact) and the root back by 2^-32 (exact).
    if x < f32::MIN_POSITIVE {
        return sqrt(x * 18_446_744_073_709_551_616.0) * (1.0 / 4_294_967_296.0);
    }
    let mut y = f32::from_bits((x.to_bits() >> 1) + 0x1fbd_1df5);
    for _ in 0..3 {
        y = 0.5 * (y + x / y);
    }
    y
}

/// `(sin x, cos x)`, absolute error under 2.5e-7 for |x| < 2^12 (beyond, the
/// error grows with |x|), reduced by multiples of pi/2 with a three-part
/// constant whose first two parts have at most 12 significant bits, so
/// their products with the multiple are exact. Any finite `x` gives values
/// in `[-1, 1]` (up to rounding); NaN or infinite `x` gives NaN.
///
/// ```
/// let (s, c) = fixel::fmath::sin_cos(1.0);
/// assert!((s - 0.841_470_98).abs() < 1e-6 && (c - 0.540_302_3).abs() < 1e-6);
/// let (s, c) = fixel::fmath::sin_cos(f32::MAX);
/// assert!(s.abs() <= 1.0 && c.abs() <= 1.0);
/// ```
pub fn sin_cos(x: f32) -> (f32, f32) {
    if !x.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    const FRAC_2_PI: f32 = core::f32::consts::FRAC_2_PI;
    // pi/2 = P1 + P2 + P3: P1 = 201/128 and P2 (12 bits) multiply any
    // k < 2^12 exactly, and x - k P1 - k P2 is then exact too.
    const P1: f32 = 1.570_312_5;
    const P2: f32 = f32::from_bits(0x39FD_A000); // 4.837513e-4
    const P3: f32 = 7.549_79e-8;
    let k = floor(x * FRAC_2_PI + 0.5);
    let mut r = ((x - k * P1) - k * P2) - k * P3;
    let mut quadrant = (k as i64).rem_euclid(4);
    // Past about 2^24 the step above loses the low bits of k and leaves
    // |r| far above pi/4 (up to inf at f32::MAX): reduce what is left
    // again, a few passes at most, so that the result stays a bounded,
    // deterministic (if meaningless) sine and cosine. Never runs for the
    // |x| < 2^12 of the error bound, so those results are unchanged.
    let mut passes = 0;
    while !(r.abs() <= 1.0) {
        passes += 1;
        if passes > 8 || !r.is_finite() {
            r = 0.0;
            break;
        }
        let k = floor(r * FRAC_2_PI + 0.5);
        r = ((r - k * P1) - k * P2) - k * P3;
        quadrant = (quadrant + (k as i64).rem_euclid(4)) % 4;
    }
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
    match quadrant {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// [`floor_i32`] for cores with an FPU: `x` truncated by the saturating
/// conversion (NaN gives 0), one less where that is above `x` (never past
/// `i32::MIN`). The same value for every `f32`: an `f32` beyond 2^24 in
/// magnitude is whole, so the truncation converts back exactly. Two
/// conversions and a compare, where `floor(x) as i32` takes a range test
/// and three conversions.
#[inline(always)]
pub(crate) fn floor_i32_fpu(x: f32) -> i32 {
    let t = x as i32;
    if t as f32 > x { t.saturating_sub(1) } else { t }
}

/// `x.floor() as i32`, exactly, from the bits of `x` (32-bit integer
/// operations only): the floor for `|x| < 2^31`, saturating past it as `as`
/// does, NaN gives 0.
///
/// ```
/// use fixel::fmath::floor_i32;
/// assert_eq!((floor_i32(2.5), floor_i32(-2.5), floor_i32(-0.0), floor_i32(-1e-30)), (2, -3, 0, -1));
/// assert_eq!((floor_i32(3e9), floor_i32(-3e9), floor_i32(f32::NAN)), (i32::MAX, i32::MIN, 0));
/// assert_eq!(floor_i32(-2_147_483_648.0), i32::MIN);
/// ```
pub fn floor_i32(x: f32) -> i32 {
    let bits = x.to_bits();
    let neg = bits >> 31 != 0;
    let exp = (bits >> 23) & 0xFF;
    if exp == 0xFF && bits & 0x7F_FFFF != 0 {
        return 0; // NaN
    }
    if exp < 127 {
        // |x| < 1: 0, or -1 below zero (-0.0 is zero).
        return if neg && bits << 1 != 0 { -1 } else { 0 };
    }
    let e = exp - 127;
    if e >= 31 {
        return if neg { i32::MIN } else { i32::MAX };
    }
    let mant = (bits & 0x7F_FFFF) | 0x80_0000;
    let (whole, exact) = if e >= 23 {
        (mant << (e - 23), true)
    } else {
        (mant >> (23 - e), mant & ((1 << (23 - e)) - 1) == 0)
    };
    // whole < 2^31 (e <= 30), so the casts are exact.
    if neg {
        -(whole as i32) - i32::from(!exact)
    } else {
        whole as i32
    }
}

/// `floor` of an `f64` without `std` (values past 4e18, already whole, are
/// returned unchanged; NaN as is): the set-up of the solid and volume
/// textures, once per shader.
///
/// ```
/// assert_eq!(fixel::fmath::floor_f64(-2.5), -3.0);
/// assert_eq!(fixel::fmath::floor_f64(7.0), 7.0);
/// ```
#[inline]
pub fn floor_f64(x: f64) -> f64 {
    if !(x.abs() < 4.0e18) {
        return x;
    }
    let t = x as i64 as f64;
    if t > x { t - 1.0 } else { t }
}

/// `m << e` for `m < 2^24` and `e < 39` (so under 2^62): on ARMv6-M from
/// 32-bit halves, where a 64-bit shift by a variable amount is a library
/// call. (`formats::shl64` on `i64::from(m)` gives the same value; on a
/// 32-bit factor this one is shorter: 0.2 insns/px on ARMv6-M, measured.)
#[inline(always)]
fn shl_small(m: u32, e: u32) -> i64 {
    if cfg!(fixel_mul16) {
        shl_halves(m, e)
    } else {
        i64::from(m) << e
    }
}

/// [`shl_small`] from 32-bit halves (`e < 64`).
#[inline(always)]
fn shl_halves(m: u32, e: u32) -> i64 {
    let (lo, hi) = if e >= 32 {
        (0, m << ((e - 32) & 31))
    } else if e == 0 {
        (m, 0)
    } else {
        (m << e, m >> (32 - e))
    };
    (i64::from(hi) << 32) | i64::from(lo)
}

/// `floor(x * 2^frac)` as an `i64`, exactly, from the bits of `x` (no float
/// operation, so no soft-float call on FPU-less cores); saturates from
/// `|x| 2^frac >= 2^62` on, NaN gives 0. `frac` at most 62.
///
/// ```
/// assert_eq!(fixel::fmath::floor_fixed(1.5, 4), 24);
/// assert_eq!(fixel::fmath::floor_fixed(-0.3, 8), -77);
/// assert_eq!(fixel::fmath::floor_fixed(f32::NAN, 8), 0);
/// ```
pub fn floor_fixed(x: f32, frac: u32) -> i64 {
    let bits = x.to_bits();
    let neg = bits >> 31 != 0;
    let exp = ((bits >> 23) & 0xFF) as i32;
    if exp == 0xFF {
        return if bits & 0x7F_FFFF != 0 {
            0
        } else if neg {
            i64::MIN
        } else {
            i64::MAX
        };
    }
    let mant = i64::from(bits & 0x7F_FFFF) | if exp == 0 { 0 } else { 1 << 23 };
    // |x| 2^frac = mant 2^e
    let e = if exp == 0 { -149 } else { exp - 150 } + frac.min(62) as i32;
    if e >= 0 {
        // mant < 2^24 (at least 2^23 where e >= 0: a normal number), so
        // mant 2^e < 2^62 exactly when e < 39.
        if e >= 39 {
            return if neg { i64::MIN } else { i64::MAX };
        }
        let v = shl_small(mant as u32, e as u32);
        return if neg { -v } else { v };
    }
    let sh = (-e).min(63) as u32;
    let whole = mant >> sh;
    if neg {
        let exact = whole << sh == mant;
        -(whole + i64::from(!exact))
    } else {
        whole
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_i32_is_floor_as_i32_for_every_kind_of_f32() {
        // Every exponent, both signs, mantissas from a fixed sequence, and
        // the specials: the bit-level floor equals the float one.
        let mut m = 0x0123_4567_u32;
        for bits in (0..=0x1FFu32)
            .flat_map(|se| (0..64).map(move |k| (se << 23) | ((k * 0x2_0F3B) & 0x7F_FFFF)))
        {
            m = m.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            for b in [bits, (bits & !0x7F_FFFF) | (m & 0x7F_FFFF)] {
                let x = f32::from_bits(b);
                assert_eq!(floor_i32(x), floor(x) as i32, "{x:e} ({b:#010x})");
                assert_eq!(floor_i32_fpu(x), floor(x) as i32, "{x:e} ({b:#010x})");
            }
        }
    }

    /// The FPU form of the floor equals `floor(x) as i32` for every `f32`
    /// (in release about 10 s: `cargo test --release -p fixel --lib --
    /// --ignored floor_i32_fpu`; CI runs it).
    #[test]
    #[ignore = "2^32 inputs: run in release (CI does)"]
    fn floor_i32_fpu_for_every_f32() {
        for b in 0..=u32::MAX {
            let x = f32::from_bits(b);
            assert_eq!(floor_i32_fpu(x), floor(x) as i32, "{x:e} ({b:#010x})");
        }
    }

    /// The bit-level `floor(x 2^frac)` is the f64 one, saturated, for
    /// every exponent, both signs and the fractions fixel uses and more;
    /// and the shift from halves (ARMv6-M's) is the 64-bit shift.
    #[test]
    fn floor_fixed_is_the_f64_floor_and_its_shift_the_64_bit_one() {
        let mut m = 0x0765_4321_u32;
        for bits in (0..=0x1FFu32)
            .flat_map(|se| (0..16).map(move |k| (se << 23) | ((k * 0x8_1F3B) & 0x7F_FFFF)))
        {
            m = m.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            for b in [bits, (bits & !0x7F_FFFF) | (m & 0x7F_FFFF)] {
                let x = f32::from_bits(b);
                if x.is_nan() {
                    continue;
                }
                for frac in [0, 8, 12, 16, 24, 32, 40, 62] {
                    let exact = (f64::from(x) * 2f64.powi(frac as i32)).floor();
                    // Past 2^62 in magnitude it saturates.
                    let want = if exact >= 2f64.powi(62) {
                        i64::MAX
                    } else if exact <= -(2f64.powi(62)) {
                        i64::MIN
                    } else {
                        exact as i64
                    };
                    assert_eq!(floor_fixed(x, frac), want, "{x:e} ({b:#010x}) frac {frac}");
                }
            }
        }
        for e in 0..39 {
            for m in [1u32 << 23, (1 << 24) - 1, 0x00A5_5A5A, 0x0080_0001, 0, 1] {
                assert_eq!(shl_halves(m, e), i64::from(m) << e, "{m:#x} << {e}");
            }
        }
    }

    #[test]
    fn sin_cos_within_its_bound_over_the_stated_range() {
        let mut worst = 0.0f64;
        let mut x = -4096.0f32;
        while x < 4096.0 {
            for x in [x, x + 0.123_456, 4095.9, -4095.9, 1000.0] {
                let (s, c) = sin_cos(x);
                let xf = f64::from(x);
                worst = worst
                    .max((f64::from(s) - xf.sin()).abs())
                    .max((f64::from(c) - xf.cos()).abs());
            }
            x += 0.377;
        }
        assert!(worst < 2.5e-7, "worst {worst:e}");
    }

    #[test]
    fn sqrt_within_one_ulp_everywhere() {
        // Every 97th bit pattern of the positive finite f32s, subnormals included.
        let mut bits = 1u32;
        while bits < 0x7F80_0000 {
            let x = f32::from_bits(bits);
            let y = sqrt(x);
            let exact = f64::from(x).sqrt();
            let ulp = f64::from(f32::from_bits(y.to_bits() + 1)) - f64::from(y);
            assert!(
                (f64::from(y) - exact).abs() <= ulp,
                "sqrt({x:e}) = {y:e}, exact {exact:e}"
            );
            bits += 97;
        }
        let tiny = f32::from_bits(1); // 1.4e-45
        assert!((f64::from(sqrt(tiny)) / f64::from(tiny).sqrt() - 1.0).abs() < 1e-7);
    }
}

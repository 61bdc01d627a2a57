//! Fixed-point trigonometry for the per-pixel paths: shifts, adds, multiplies
//! and table look-ups only (no division, no floats), so results are the same
//! bits on every target.
//!
//! * [`sin_pi`]: `sin(pi x)` with `x` in half turns, absolute error under 2^-14
//!   for every `x` (the argument is reduced exactly, by masking).
//! * [`atan2`], [`acos`]: CORDIC, error under 1e-4 rad (tested densely
//!   against `f64`), angles returned as a fraction of a full turn.
//!
//! ```
//! use fixel::material::trig::{atan2, sin_pi, HalfTurns};
//! let s = sin_pi(HalfTurns::from_num(0.5)); // sin(pi / 2)
//! assert!((s.to_num::<f64>() - 1.0).abs() < 1e-4);
//! let a = atan2(1, 1); // 45 degrees = 1/8 turn
//! assert!((a.to_num::<f64>() - 0.125).abs() < 1e-5);
//! ```

pub use crate::formats::{Cosine, HalfTurns, Turns, Unit};

/// Quarter-wave table: `round(sin(pi/2 * k / 256) * 2^15)` for `k = 0..=256`.
static QUARTER_SINE: [u16; 257] = quarter_sine_table();

const fn sin_f64(x: f64) -> f64 {
    // Taylor series, |x| <= pi/2: terms decrease fast; 14 terms are exact to f64.
    let x2 = x * x;
    let mut term = x;
    let mut sum = x;
    let mut k = 1;
    while k < 14 {
        term = -term * x2 / (((2 * k) * (2 * k + 1)) as f64);
        sum += term;
        k += 1;
    }
    sum
}

const fn quarter_sine_table() -> [u16; 257] {
    let mut t = [0u16; 257];
    let mut k = 0;
    while k <= 256 {
        let x = core::f64::consts::FRAC_PI_2 * (k as f64) / 256.0;
        t[k] = (sin_f64(x) * 32768.0 + 0.5) as u16;
        k += 1;
    }
    t
}

/// `sin(pi x)`, `x` in half turns: a quarter-wave table of 257 entries with
/// linear interpolation. The argument is reduced mod 2 exactly (a mask), so
/// the error bound (under 2^-14, measured 3.1e-5) holds for every input.
#[inline]
pub fn sin_pi(x: HalfTurns) -> Unit {
    // Phase mod 2 half turns, in 2^-16 units: [0, 2^17).
    let p = (x.to_bits() as u32) & 0x1_FFFF;
    let negative = p >= 0x1_0000;
    let q = p & 0xFFFF; // [0, 1) half turn
    // Fold [1/2, 1) onto (0, 1/2]: sin(pi (1 - q)) = sin(pi q). q in [0, 2^15].
    let q = if q > 0x8000 { 0x1_0000 - q } else { q };
    let k = (q >> 7) as usize; // 0..=256
    let f = (q & 0x7F) as i32; // 7-bit fraction of a table step
    let a = i32::from(QUARTER_SINE[k.min(256)]);
    let b = i32::from(QUARTER_SINE[(k + 1).min(256)]);
    let v = a + (((b - a) * f + 64) >> 7);
    Unit::from_bits(if negative { -v } else { v })
}

/// CORDIC steps.
const CORDIC_STEPS: usize = 16;

/// `atan(2^-i)` in turns (2^32 per turn), rounded.
static ATAN_TURNS: [u32; CORDIC_STEPS] = atan_table();

const fn atan_f64(x: f64) -> f64 {
    // atan(1) = pi/4; for x <= 1/2 the series converges as 4^-k.
    if x == 1.0 {
        return core::f64::consts::FRAC_PI_4;
    }
    let x2 = x * x;
    let mut power = x;
    let mut sum = x;
    let mut k = 1;
    while k < 40 {
        power = -power * x2;
        sum += power / ((2 * k + 1) as f64);
        k += 1;
    }
    sum
}

const fn atan_table() -> [u32; CORDIC_STEPS] {
    let mut t = [0u32; CORDIC_STEPS];
    let mut i = 0;
    let mut x = 1.0;
    while i < CORDIC_STEPS {
        let turns = atan_f64(x) / (2.0 * core::f64::consts::PI);
        t[i] = (turns * 4_294_967_296.0 + 0.5) as u32;
        x *= 0.5;
        i += 1;
    }
    t
}

/// CORDIC's gain after [`CORDIC_STEPS`] steps, `prod sqrt(1 + 4^-i)`, in 2.30.
pub(crate) const CORDIC_GAIN_Q30: i64 = 1_768_195_363; // 1.646760258... * 2^30

/// CORDIC vectoring of `(x, y)`, both `|x|, |y| < 2^29`: the angle of the
/// vector (turns, 2^32 per turn) and its length times the CORDIC gain.
#[inline]
fn cordic_vector(mut x: i32, mut y: i32) -> (u32, i32) {
    let mut z: u32 = 0;
    // Rotate into the right half plane.
    if x < 0 {
        x = -x;
        y = -y;
        z = 0x8000_0000;
    }
    let mut i = 0;
    while i < CORDIC_STEPS {
        let (dx, dy) = (y >> i, x >> i);
        let a = ATAN_TURNS[i];
        if y > 0 {
            x += dx;
            y -= dy;
            z = z.wrapping_add(a);
        } else {
            x -= dx;
            y += dy;
            z = z.wrapping_sub(a);
        }
        i += 1;
    }
    (z, x)
}

/// Shift that brings `m` (an absolute value, not 0) to `[2^27, 2^28)`.
#[inline(always)]
fn normalize_shift(m: u32) -> i32 {
    m.leading_zeros() as i32 - 4
}

#[inline(always)]
fn shift(v: i32, sh: i32) -> i32 {
    if sh >= 0 { v << sh } else { v >> -sh }
}

/// `atan2(y, x)` as a fraction of a full turn, mod 1 (so `(-pi, pi]` maps to
/// `[0, 1)`, negative angles to the upper half). Any `i32` inputs; the
/// vector is normalised first, so the error (under 1e-4 rad, about 3e-5
/// measured) does not depend on its length. `atan2(0, 0) = 0`.
///
/// ```
/// use fixel::material::trig::atan2;
/// assert!(atan2(0, 5).to_num::<f64>() < 1e-5);
/// assert!((atan2(-1000, 0).to_num::<f64>() - 0.75).abs() < 1e-5); // -pi/2
/// ```
#[inline]
pub fn atan2(y: i32, x: i32) -> Turns {
    let m = x.unsigned_abs() | y.unsigned_abs();
    if m == 0 {
        return Turns::ZERO;
    }
    let sh = normalize_shift(m);
    Turns::from_bits(cordic_vector(shift(x, sh), shift(y, sh)).0)
}

/// Integer square root of a `u64`, rounded down (bit by bit, no division).
fn isqrt(v: u64) -> u64 {
    let mut rem = v;
    let mut root = 0u64;
    let mut bit = 1u64 << 62;
    while bit > rem {
        bit >>= 2;
    }
    while bit != 0 {
        if rem >= root + bit {
            rem -= root + bit;
            root = (root >> 1) + bit;
        } else {
            root >>= 1;
        }
        bit >>= 2;
    }
    root
}

/// `acos(c) / (2 pi)`, in `[0, 1/2]` turns: `atan2(sqrt(1 - c^2), c)`.
/// Inputs past `[-1, 1]` are clamped. Error under 1e-4 rad (about 3e-5
/// measured over the whole range).
///
/// ```
/// use fixel::material::trig::{acos, Cosine};
/// let a = acos(Cosine::from_num(0.5)); // pi / 3 = 1/6 turn
/// assert!((a.to_num::<f64>() - 1.0 / 6.0).abs() < 1e-5);
/// ```
pub fn acos(c: Cosine) -> Turns {
    const ONE: i64 = 1 << 30;
    let c = i64::from(c.to_bits()).clamp(-ONE, ONE);
    // sin in 2.30: sqrt((1 - c)(1 + c)) of a 4.60 value.
    let s = isqrt(((ONE - c) * (ONE + c)) as u64) as i32;
    // Both in [0, 2^30]: bring to < 2^29 for CORDIC.
    Turns::from_bits(cordic_vector((c >> 2) as i32, s >> 2).0)
}

/// The angles of a point on a sphere (conventions §8), per pixel:
/// `theta = atan2(z, x)` and `phi = acos(y / |p|) = atan2(|(x, z)|, y)`, as
/// `(theta / 2 pi mod 1, phi / pi)`, i.e. the sphere map's `(u, v)`, `u` in
/// turns (2^32 per turn) and `v` in 1.31 (2^31 for `v = 1`). No division or
/// square root: the length `|(x, z)|` is CORDIC's by-product. On the y axis
/// `u = 0`; at the origin `(0, 0)`.
#[inline]
pub(crate) fn sphere_angles(x: i32, y: i32, z: i32) -> (u32, u32) {
    let m = x.unsigned_abs() | y.unsigned_abs() | z.unsigned_abs();
    if m == 0 {
        return (0, 0);
    }
    let sh = normalize_shift(m);
    let (x, y, z) = (shift(x, sh), shift(y, sh), shift(z, sh));
    let (theta, r_gain) = cordic_vector(x, z);
    if (x | z) == 0 {
        // On the axis: atan2(0, 0) = 0 as in f64, and the pole exactly.
        return (0, if y >= 0 { 0 } else { 0x8000_0000 });
    }
    // y with the same gain as r: |y| < 2^28, gain < 1.65, so < 2^29.
    let y_gain = ((i64::from(y) * CORDIC_GAIN_Q30) >> 30) as i32;
    // r_gain < 1.65 * sqrt(2) * 2^28 < 2^30: halve both for CORDIC's headroom.
    let (phi, _) = cordic_vector(y_gain >> 1, r_gain >> 1);
    // phi in [0, 1/2] turn = v / 2; CORDIC may overshoot a pole by a few
    // units (r = 0): a result just below 0 is 0, one just past 1/2 is 1/2.
    let phi = if phi > 0xC000_0000 {
        0
    } else {
        phi.min(0x8000_0000)
    };
    (theta, phi)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::f64::consts::PI;

    fn turn_err(got: u32, want_turns: f64) -> f64 {
        // Difference mod 1 turn, in radians.
        let d = got as f64 / 4_294_967_296.0 - want_turns;
        let d = d - d.round();
        (d * 2.0 * PI).abs()
    }

    #[test]
    fn sine_error_exhaustive() {
        // Every phase mod 2 (the function only sees the low 17 bits).
        let mut worst: f64 = 0.0;
        for p in 0..(1i32 << 17) {
            let want = (PI * p as f64 / 65536.0).sin();
            let got = sin_pi(HalfTurns::from_bits(p)).to_num::<f64>();
            worst = worst.max((got - want).abs());
        }
        std::println!("sin_pi max abs error {worst:e}");
        assert!(worst <= 1.0 / 16384.0, "{worst}");
        // Large arguments: the reduction is exact.
        for k in [-32768i32, -12345, 1, 32767] {
            let x = HalfTurns::from_bits((k << 16) + 12345);
            let r = HalfTurns::from_bits(12345 + if k % 2 != 0 { 1 << 16 } else { 0 });
            assert_eq!(sin_pi(x), sin_pi(r));
        }
    }

    #[test]
    fn atan_table_and_gain() {
        let mut g = 1.0f64;
        for i in 0..CORDIC_STEPS {
            g *= (1.0 + 0.25f64.powi(i as i32)).sqrt();
            let want = (0.5f64.powi(i as i32)).atan() / (2.0 * PI) * 4_294_967_296.0;
            assert!((ATAN_TURNS[i] as f64 - want).abs() <= 0.5 + 1e-6);
        }
        assert!((g * (1u64 << 30) as f64 - CORDIC_GAIN_Q30 as f64).abs() < 1.0);
    }

    #[test]
    fn atan2_dense() {
        let mut worst: f64 = 0.0;
        // Every direction at 1/8192 of a turn, several lengths.
        for len in [1.0f64, 3.0, 100.0, 65_536.0, 1.0e6, 2.0e9] {
            for k in 0..8192 {
                let a = 2.0 * PI * (k as f64 + 0.37) / 8192.0;
                let (x, y) = ((len * a.cos()).round(), (len * a.sin()).round());
                if x == 0.0 && y == 0.0 {
                    continue;
                }
                let want = y.atan2(x) / (2.0 * PI);
                worst = worst.max(turn_err(atan2(y as i32, x as i32).to_bits(), want));
            }
        }
        // Extremes.
        for (y, x) in [
            (i32::MIN, i32::MIN),
            (i32::MAX, i32::MIN),
            (0, i32::MIN),
            (i32::MIN, 0),
            (1, -1),
        ] {
            let want = (y as f64).atan2(x as f64) / (2.0 * PI);
            worst = worst.max(turn_err(atan2(y, x).to_bits(), want));
        }
        std::println!("atan2 max error {worst:e} rad");
        assert!(worst < 1e-4, "{worst}");
    }

    #[test]
    fn acos_dense() {
        let mut worst: f64 = 0.0;
        for k in -65536..=65536 {
            let c = k as f64 / 65536.0;
            let cq = Cosine::from_num(c);
            let want = cq.to_num::<f64>().acos() / (2.0 * PI);
            worst = worst.max(turn_err(acos(cq).to_bits(), want));
        }
        std::println!("acos max error {worst:e} rad");
        assert!(worst < 1e-4, "{worst}");
        assert!(turn_err(acos(Cosine::MAX).to_bits(), 0.0) < 1e-4);
        assert!(turn_err(acos(Cosine::MIN).to_bits(), 0.5) < 1e-4);
    }

    #[test]
    fn sphere_angles_dense() {
        let mut worst_u: f64 = 0.0;
        let mut worst_v: f64 = 0.0;
        for j in 0..=256 {
            let phi = PI * j as f64 / 256.0;
            for i in 0..512 {
                let theta = 2.0 * PI * (i as f64 + 0.5) / 512.0 - PI;
                for r in [1.0e3, 3.0e8] {
                    let p = [
                        r * phi.sin() * theta.cos(),
                        r * phi.cos(),
                        r * phi.sin() * theta.sin(),
                    ];
                    let q = p.map(|c| c.round() as i32);
                    let (u, v) = sphere_angles(q[0], q[1], q[2]);
                    let qf = q.map(f64::from);
                    let n = (qf[0] * qf[0] + qf[1] * qf[1] + qf[2] * qf[2]).sqrt();
                    let want_v = (qf[1] / n).acos() / PI;
                    worst_v = worst_v.max((v as f64 / 2_147_483_648.0 - want_v).abs() * PI);
                    if (qf[0], qf[2]) != (0.0, 0.0) {
                        let want_u = qf[2].atan2(qf[0]) / (2.0 * PI);
                        worst_u = worst_u.max(turn_err(u, want_u));
                    }
                }
            }
        }
        std::println!("sphere theta max error {worst_u:e} rad, phi {worst_v:e} rad");
        assert!(worst_u < 1e-4 && worst_v < 1e-4, "{worst_u} {worst_v}");
    }
}

//! Wraps of a texel index per axis (conventions §5): the [`Wrap`] modes
//! and the per-axis maths that reduce an index or a triangle's varyings.

use super::texture::TEXEL_FRAC_BITS;
use crate::formats::mul_wrapping;

/// What happens to a texel index outside `0..n` on one axis (conventions §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Wrap {
    /// `i mod n`: the notes' "use the fractional parts" (tiles the plane).
    #[default]
    Repeat,
    /// `min(max(i, 0), n - 1)`: clamp to the edge texel.
    Clamp,
    /// GL's mirrored repeat: period `2n`, every other tile reversed.
    Mirror,
}

impl Wrap {
    /// The period of the wrap in texture units (`u`), 0 if none.
    #[inline]
    fn period_log2(self) -> Option<u32> {
        match self {
            Wrap::Repeat => Some(0),
            Wrap::Mirror => Some(1),
            Wrap::Clamp => None,
        }
    }
}

/// How one axis reduces an index to `0..n`, decided once per sampler.
#[derive(Debug, Clone, Copy)]
enum AxisMode {
    /// Power-of-two repeat: a mask.
    RepeatMask,
    /// Power-of-two mirror: a mask and a conditional complement.
    MirrorMask,
    /// Repeat, any size: a reciprocal multiply.
    Repeat,
    /// Mirror, any size.
    Mirror,
    /// Clamp to edge.
    Clamp,
}

/// One axis of a table: its size and wrap, with the constants the wrap needs.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Axis {
    n: u32,
    mode: AxisMode,
    /// The wrap's period in texels (`n` or `2n`); for masks, `period - 1`.
    period: u32,
    /// `floor(2^32 / period)`.
    recip: u32,
    /// A multiple of `period` at least `2^20`: makes every index positive.
    bias: u32,
    pub(crate) wrap: Wrap,
}

impl Axis {
    pub(crate) fn new(n: u32, wrap: Wrap) -> Self {
        let n = n.max(1);
        let period = if wrap == Wrap::Mirror { 2 * n } else { n };
        let pow2 = n.is_power_of_two();
        let mode = match wrap {
            Wrap::Repeat if pow2 => AxisMode::RepeatMask,
            Wrap::Mirror if pow2 => AxisMode::MirrorMask,
            Wrap::Repeat => AxisMode::Repeat,
            Wrap::Mirror => AxisMode::Mirror,
            Wrap::Clamp => AxisMode::Clamp,
        };
        let recip = ((1u64 << 32) / u64::from(period)).min(u64::from(u32::MAX)) as u32;
        let bias = (1u32 << 20).div_ceil(period) * period;
        Axis {
            n,
            mode,
            period,
            recip,
            bias,
            wrap,
        }
    }

    /// `i mod period` for `|i| <= 2^20` (every index a [`TexelCoord`] can hold).
    #[inline(always)]
    fn reduce(&self, i: i32) -> u32 {
        let ii = (i as u32).wrapping_add(self.bias);
        // floor(ii / period) or one less: the remainder is in [0, 2 period).
        let q = ((u64::from(ii) * u64::from(self.recip)) >> 32) as u32;
        let r = ii.wrapping_sub(q.wrapping_mul(self.period));
        if r >= self.period { r - self.period } else { r }
    }

    /// Wrapped index, always `< n`.
    #[inline(always)]
    pub(crate) fn wrap(&self, i: i32) -> u32 {
        let n = self.n;
        match self.mode {
            AxisMode::RepeatMask => i as u32 & (n - 1),
            AxisMode::MirrorMask => {
                let m = i as u32 & (self.period - 1);
                if m >= n { m ^ (self.period - 1) } else { m }
            }
            // max then min, not clamp: clamp has a panic path for min > max.
            AxisMode::Clamp => i.min(n as i32 - 1).max(0) as u32,
            AxisMode::Repeat => self.reduce(i),
            AxisMode::Mirror => {
                let m = self.reduce(i);
                if m >= n { self.period - 1 - m } else { m }
            }
        }
    }

    /// Texel-space varyings (20.12) of three coordinates in table units,
    /// given as 32.32 fixed point: reduced by a common multiple of the wrap's
    /// period (exactly, in integers), scaled by `n`, floored, then `shift`
    /// (in 2^-12 texel) subtracted. Saturates past the `i32` range. Out of
    /// line: once per axis and triangle.
    #[inline(never)]
    pub(crate) fn varyings(&self, q: [i64; 3], shift: i64) -> [i32; 3] {
        let k = self.period_base(q[0].min(q[1]).min(q[2]));
        // |s| <= 2^43 and |shift| < 2^12: the difference cannot wrap.
        let fit = |p: i64| {
            let s = (p >> (32 - TEXEL_FRAC_BITS)).wrapping_sub(shift);
            // Saturated to `i32`: the low word where it is the value (the
            // 64-bit clamp's value; M4 nearest span16 70.2 -> 69.8
            // insns/px, ARMv6-M 215.8 -> 215.6).
            let lo = s as i32;
            if i64::from(lo) == s {
                lo
            } else if s < 0 {
                i32::MIN
            } else {
                i32::MAX
            }
        };
        // Each in [-2^46, 2^46): its high word in [-2^14, 2^14).
        let small = |x: &i64| ((x >> 32) as i32).wrapping_add(1 << 14) as u32 >> 15 == 0;
        if q.iter().all(small) && self.n <= 1 << 14 {
            // Every coordinate of a real mesh: `x - k` is in [0, 2^47)
            // (`k` is at most 2^33 below `min`), so neither the difference
            // nor its product with n <= 2^14 can overflow, and the wrapping
            // forms give the saturating ones' values without their checks
            // (on ARMv6-M a 64 x 64-bit library call): M4 nearest span16
            // 72.1 -> 71.7 insns/px, ARMv6-M 218.0 -> 216.4.
            let n = self.n as i32;
            return q.map(|x| fit(mul_wrapping(x.wrapping_sub(k), n)));
        }
        let n = i64::from(self.n);
        q.map(|x| fit(x.saturating_sub(k).saturating_mul(n)))
    }

    /// The multiple of the wrap's period (in table units, 32.32) that
    /// [`varyings`](Self::varyings) takes from coordinates whose least is
    /// `min`: `floor(min / 2^(32 + p)) 2^(32 + p)` for a period of `2^p`
    /// tables, 0 for wraps without one.
    #[inline(always)]
    fn period_base(&self, min: i64) -> i64 {
        match self.wrap.period_log2() {
            // min's high word with its low p bits cleared (p is 0 or 1),
            // its low word 0.
            Some(p) => i64::from(((min >> 32) as i32) & (!0i32 << (p & 31))) << 32,
            None => 0,
        }
    }
}

/// A coordinate in table units as 32.32 fixed point, rounded down (exact
/// for `|x| < 2^30`; saturates past that, NaN is 0): `floor_fixed(x, 32)`.
/// Where floats are native (not on ARMv6-M), `|x| < 2^30` from exact
/// float operations: the whole part by truncation, the fraction `|x| -
/// whole` (exact: `whole <= |x| < 2 whole`, or `whole = 0`) times 2^32,
/// truncated; a negative `x` is the magnitude negated, one less where it
/// has bits below 2^-32 (a test compares the two on every `f32` of
/// exponent 96 to 157 and on random bits).
#[inline(never)]
pub(crate) fn to_q32(x: f32) -> i64 {
    let y = x.abs();
    if cfg!(fixel_mul16) || !(y < 1_073_741_824.0) {
        return crate::fmath::floor_fixed(x, 32);
    }
    let whole = y as u32;
    let f = (y - whole as f32) * 4_294_967_296.0;
    let frac = f as u32;
    let mag = ((u64::from(whole) << 32) | u64::from(frac)) as i64;
    if x < 0.0 {
        // (If f is not whole it is under 2^23, so frac converts exactly.)
        -mag - i64::from(f != frac as f32)
    } else {
        mag
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::{Axis, Wrap, to_q32};
    use crate::fmath::floor_fixed;
    use crate::formats::TEXEL_FRAC_BITS;

    /// `Axis::varyings` (whose common case takes wrapping products) equals
    /// its definition in 128-bit arithmetic: `(x - k) n` (`x - k >= 0`, `k`
    /// the period's multiple, `Axis::period_base`)
    /// saturated to the `i64` range, shifted to 20.12, `shift` subtracted,
    /// saturated to `i32`; on coordinates about the fast case's bounds
    /// (2^46 in 32.32, either side), huge ones and every wrap.
    #[test]
    fn varyings_equal_their_wide_definition() {
        let mut r = crate::tests::Rng(0x7a51_2026);
        let mut fast = 0;
        for i in 0..300_000 {
            let n = match r.next() % 4 {
                0 => 1 + (r.next() % (1 << 14)) as u32,
                1 => 1 << (r.next() % 15),
                2 => 1 << 14,
                _ => 3,
            };
            let wrap = [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror][(r.next() % 3) as usize];
            let axis = Axis::new(n, wrap);
            let mut coord = || {
                let e = r.next() % 64;
                let x = (r.next() as i64) >> e;
                match r.next() % 4 {
                    0 => x,
                    1 => (1i64 << 46) - 4 + (x & 7),
                    2 => -(1i64 << 46) - 4 + (x & 7),
                    _ => x >> 17,
                }
            };
            let q = [coord(), coord(), coord()];
            let shift = (r.next() % (1 << 12)) as i64;
            let k = axis.period_base(q[0].min(q[1]).min(q[2]));
            let want = q.map(|x| {
                let p = (i128::from(x) - i128::from(k)) * i128::from(axis.n);
                let p = p.min(i128::from(i64::MAX));
                ((p >> (32 - TEXEL_FRAC_BITS)) - i128::from(shift))
                    .clamp(i128::from(i32::MIN), i128::from(i32::MAX)) as i32
            });
            assert_eq!(axis.varyings(q, shift), want, "{i}: {q:?} n {n} {wrap:?}");
            fast += usize::from(q.iter().all(|x| (-(1 << 46)..1 << 46).contains(x)));
        }
        // Both cases were compared.
        assert!(fast > 50_000 && fast < 250_000, "{fast}");
    }

    #[test]
    fn to_q32_is_floor_fixed() {
        let mut r = crate::tests::Rng(0x7051_3200);
        // Every f32 of biased exponent 96..=157 (|x| from 2^-31 to 2^31,
        // past the saturation at 2^30,
        // both signs) with a 1-in-64 stride through the mantissas, and
        // the ends of every exponent.
        let mut bits: std::vec::Vec<u32> = (96u32..=157)
            .flat_map(|e| {
                (0..1u32 << 17)
                    .map(move |m| (e << 23) | (m << 6) | (m % 64))
                    .chain([e << 23, (e << 23) | 0x7F_FFFF])
            })
            .flat_map(|b| [b, b | 1 << 31])
            .collect();
        bits.extend((0..1_000_000).map(|_| r.next() as u32));
        bits.extend([
            0,
            1 << 31,
            1,
            (1 << 31) | 1,
            0x7F80_0000,
            0xFF80_0000,
            0x7FC0_0000,
        ]);
        for b in bits {
            let x = f32::from_bits(b);
            assert_eq!(to_q32(x), floor_fixed(x, 32), "{x:e} ({b:#x})");
        }
    }

    /// Every `f32` (about 30 s in release: `cargo test --release -p fixel
    /// --lib -- --ignored to_q32`; CI runs it).
    #[test]
    #[ignore = "2^32 inputs: run in release (CI does)"]
    fn to_q32_is_floor_fixed_for_every_f32() {
        for b in 0..=u32::MAX {
            let x = f32::from_bits(b);
            assert_eq!(to_q32(x), floor_fixed(x, 32), "{x:e} ({b:#x})");
        }
    }
}

//! The number formats of the pipeline, named by what they mean, and the
//! reciprocal that needs no hardware divider.
//!
//! | name | format | meaning |
//! |---|---|---|
//! | [`Subpixel`] | `i32`, 24.8 | a window coordinate snapped to 1/256 pixel (coverage) |
//! | [`AttrCoord`] | `i32`, 16.16 | an unsnapped window coordinate (attributes) |
//! | [`Bary`] | `i64`, 2.30 | a screen-space barycentric weight, `1 << 30` is one |
//! | [`DepthQ`] | `i32`, 16.8 | depth in units of the `u16` buffer, 8 fractional bits |
//! | [`DepthFine`] | `u32`, 16.16 | a pixel's depth as the spans step it |
//! | [`PerspWeight`] | `u32`, 0.24 | `1/h` of a corner over the largest `1/h` of its triangle |
//!
//! Varyings have the formats their shader gives them (see [`crate::Shader`]).

/// A window coordinate in 1/256 pixel (24.8), as Direct3D 11 snaps.
pub type Subpixel = i32;
/// Fractional bits of [`Subpixel`].
pub const SUBPIXEL_BITS: u32 = 8;
/// One pixel in [`Subpixel`] units.
pub const SUBPIXEL_ONE: i32 = 1 << SUBPIXEL_BITS;

/// An unsnapped window coordinate in 1/65536 pixel (16.16): attributes are
/// interpolated over these, coverage over the snapped [`Subpixel`] ones.
pub type AttrCoord = i32;
/// Fractional bits of [`AttrCoord`].
pub const ATTR_BITS: u32 = 16;
/// One pixel in [`AttrCoord`] units.
pub const ATTR_ONE: i32 = 1 << ATTR_BITS;

/// A screen-space barycentric weight in 2.30: `1 << BARY_BITS` is one.
pub type Bary = i64;
/// Fractional bits of [`Bary`].
pub const BARY_BITS: u32 = 30;

/// Depth in `u16` buffer units with [`DEPTH_FRAC_BITS`] fractional bits.
pub type DepthQ = i32;
/// Fractional bits of [`DepthQ`].
pub const DEPTH_FRAC_BITS: u32 = 8;

/// Depth of a pixel in `u16` buffer units with [`DEPTH_FINE_BITS`]
/// fractional bits, as the span stage steps it (`z >> 16` is the stored depth).
pub type DepthFine = u32;
/// Fractional bits of [`DepthFine`].
pub const DEPTH_FINE_BITS: u32 = 16;

/// `1/h` of a corner relative to the largest `1/h` of its triangle, 0.24.
pub type PerspWeight = u32;
/// Fractional bits of [`PerspWeight`].
pub const PERSP_BITS: u32 = 24;

/// A per-pixel step of a varying in 32.32 fixed point (whole units in the
/// high word, a fraction in the low word), added pixel to pixel so linear
/// interpolation stays within half a unit over any number of pixels.
pub type Step = i64;

/// The [`Step`] of `v` units per pixel given with `bits` fractional bits
/// (`bits <= 32`), its whole part saturated to the `i32` range.
///
/// ```
/// assert_eq!(fixel::formats::step_from_fixed(3 << 15, 16), 3 << 31);
/// ```
pub fn step_from_fixed(v: i64, bits: u32) -> Step {
    let whole = (v >> bits).clamp(i64::from(i32::MIN), i64::from(i32::MAX));
    (whole << 32) | ((v << (32 - bits)) & 0xFFFF_FFFF)
}

/// First guesses of `2^31 / (1 + (i + 0.5) / 128)` for the 128 intervals of [1, 2).
const RECIP_SEED: [u32; 128] = {
    let mut t = [0u32; 128];
    let mut i = 0;
    while i < 128 {
        // x = (256 + 2 i + 1) / 256 is the interval's midpoint; 2^31 / x.
        t[i] = ((1u64 << 39) / (256 + 2 * i as u64 + 1)) as u32;
        i += 1;
    }
    t
};

/// `floor(2^63 / x)`-ish for `x` in `[2^31, 2^32)`: a 7-bit table seed and
/// two Newton steps in integer arithmetic, so no divide instruction is used.
/// The result is within 4 units of the exact quotient (which lies in
/// `(2^31, 2^32]`; the result saturates below `2^32`).
///
/// ```
/// let x = 3_000_000_000u32;
/// let r = fixel::formats::recip_norm(x) as u64;
/// let exact = (1u64 << 63) / x as u64;
/// assert!(r.abs_diff(exact) <= 4);
/// ```
#[inline]
pub fn recip_norm(x: u32) -> u32 {
    let x = x | 0x8000_0000;
    // y approximates 2^63 / x as 2.30 of 1/(x/2^32): y = 2^30 * 2^32 / x.
    let mut y = RECIP_SEED[((x >> 24) & 0x7f) as usize];
    for _ in 0..2 {
        // e = 2 - x y (x in 0.32, y in 2.30 -> x y in 2.30 after >> 32);
        // 32 x 32 -> 64-bit products only (one `umull` each on Cortex-M3+).
        let xy = ((u64::from(x) * u64::from(y)) >> 32) as u32;
        let e = (1u32 << 31).wrapping_sub(xy);
        y = ((u64::from(y) * u64::from(e)) >> 30).min(u64::from(u32::MAX)) as u32;
    }
    // y ~ 2^62 / x; one more bit for 2^63 / x.
    (u64::from(y) << 1).min(u64::from(u32::MAX)) as u32
}

/// A reciprocal `1/x` of a positive integer, kept as a normalised mantissa
/// and a shift so that `a / x ~ (a * mant) >> shift`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Recip {
    /// `~ 2^63 / x'` with `x' = x << (shift - 63)` normalised into `[2^31, 2^32)`.
    pub mant: u32,
    /// Total right shift to apply after multiplying.
    pub shift: u32,
}

impl Recip {
    /// `1 / x` for `x >= 1`.
    #[inline]
    pub fn new(x: u64) -> Recip {
        let x = x.max(1);
        let bits = 64 - x.leading_zeros(); // 1..=64
        // x' = x 2^k with k = 32 - bits (may be negative), r = 2^63 / x':
        // a / x = a 2^k / x' = (a r) >> (63 - k) = (a r) >> (31 + bits).
        let xn = if bits > 32 {
            (x >> (bits - 32)) as u32
        } else {
            (x << (32 - bits)) as u32
        };
        Recip {
            mant: recip_norm(xn),
            shift: 31 + bits,
        }
    }

    /// `a / x` for `a < 2^32`, rounded toward zero (within a few units of
    /// the last place when the quotient is large).
    #[inline]
    pub fn apply(self, a: u32) -> u64 {
        let p = u64::from(a) * u64::from(self.mant);
        if self.shift >= 64 { 0 } else { p >> self.shift }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recip_norm_is_within_4_units_everywhere() {
        let mut x: u64 = 1 << 31;
        let mut worst = 0u64;
        while x < 1 << 32 {
            let r = u64::from(recip_norm(x as u32));
            let exact = ((1u64 << 63) / x).min(u64::from(u32::MAX));
            worst = worst.max(r.abs_diff(exact));
            x += 9973;
        }
        assert!(worst <= 4, "worst {worst}");
        let last = u64::from(recip_norm(u32::MAX));
        assert!(last.abs_diff((1u64 << 63) / u64::from(u32::MAX)) <= 4);
    }

    #[test]
    fn recip_divides_small_and_large() {
        for x in [
            1u64,
            2,
            3,
            7,
            255,
            256,
            1000,
            65_535,
            1 << 20,
            123_456_789,
            1 << 40,
            u64::MAX,
        ] {
            let r = Recip::new(x);
            for a in [0u32, 1, 17, 65_536, 1 << 30, u32::MAX] {
                let got = r.apply(a);
                let exact = u64::from(a) / x;
                let tol = 1 + exact / (1 << 28);
                assert!(got.abs_diff(exact) <= tol, "{a}/{x}: {got} vs {exact}");
            }
        }
    }
}

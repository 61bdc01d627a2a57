//! Every number format of fixel, named by what it means, in one place, and
//! the exact products and the reciprocal that need no hardware divider.
//!
//! | name | format | meaning |
//! |---|---|---|
//! | [`Subpixel`] | `i32`, 24.8 | a window coordinate snapped to 1/256 pixel (coverage) |
//! | [`AttrCoord`] | `i32`, 16.16 | an unsnapped window coordinate (attributes) |
//! | [`Bary`] | `i32`, 2.30 | a weight of the perspective mean `P_k / Q` at a knot, or a barycentric weight's change per pixel (set-up), `1 << 30` is one |
//! | [`DepthQ`] | `i32`, 16.8 | depth in units of the `u16` buffer, 8 fractional bits |
//! | [`DepthFine`] | `u32`, 16.16 | a pixel's depth as the spans step it |
//! | [`PerspWeight`] | `u32`, 0.24 | `1/h` of a corner over the largest `1/h` of its triangle |
//! | [`PerspKey`] | `u32` | a vertex's `1/h` as its vertex path keeps it (`f32` bits, or `h` in clip units) |
//! | `IntTransform` | `i32` 2^-a, `i64` | the integer vertex path's matrix, positions in `i32` 2^-s, clip coordinates in `i32` (one scale per draw) |
//! | [`Step`] | `i64`, 32.32 | a varying's change per pixel along a span |
//! | [`TexelCoord`] | `I20F12` | a texel-space coordinate `s = u W`, the texture varyings |
//! | [`FilterWeight`] | `u32`, 0.12 | a bilinear or Hermite weight, `0..=4096` |
//! | [`FILTERED_FRAC_BITS`] | `u32`, 8.8 | a filtered colour channel before rounding |
//! | [`MODULATION_FRAC_BITS`] | `i32`, 1.15 | a per-vertex colour as a factor, 255 is `1 << 15` |
//! | [`CHANNEL_FRAC_BITS`] | `i32`, 8.16 | a colour channel varying (Gouraud) |
//! | [`HalfTurns`] | `I16F16` | a phase in half turns, the input of `sin_pi` |
//! | [`Unit`] | `I17F15` | a value in `[-1, 1]`, the output of `sin_pi` |
//! | [`Cosine`] | `I2F30` | a cosine, the input of `acos` |
//! | [`Turns`] | `U0F32` | an angle as a fraction of a turn (binary angle) |
//!
//! Shaders give their varyings one of the formats above (see
//! [`crate::Shader`]); the `fixed` types are `fixed` 1.29's.

use fixed::types::{I2F30, I16F16, I17F15, I20F12, U0F32};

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

/// A weight in 2.30 (`1 << BARY_BITS` is one): at a knot, the perspective
/// mean's `P_k / Q`; in set-up, a barycentric weight's change per pixel.
pub type Bary = i32;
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
/// What the vertex stage hands set-up about `1/h` at a vertex: on the float
/// path the bits of the `f32` `1/h`, on the integer path `h` itself in the
/// draw's clip scale. Set-up turns three of them into [`PerspWeight`]s.
pub type PerspKey = u32;
/// Fractional bits of [`PerspWeight`].
pub const PERSP_BITS: u32 = 24;

/// A texel-space coordinate (`s = u W`): 20 integer bits (the texel index),
/// 12 fractional bits (the filter weight). The format of the texture varyings.
pub type TexelCoord = I20F12;
/// Fractional bits of [`TexelCoord`] and of filter weights.
pub const TEXEL_FRAC_BITS: u32 = 12;

/// A filter weight: `0..=4096` for `0..=1` (12 fractional bits).
pub type FilterWeight = u32;

/// Fractional bits of a filtered channel before rounding (8.8, `0..=65280`).
pub const FILTERED_FRAC_BITS: u32 = 8;

/// Fractional bits of a modulation varying: 255 (full) is `1 << 15`.
pub const MODULATION_FRAC_BITS: u32 = 15;

/// Fractional bits of a colour channel varying: 8.16 (value * 65536).
pub const CHANNEL_FRAC_BITS: u32 = 16;

/// A phase in half turns (units of pi radians), 16 fractional bits:
/// `sin_pi` takes `sin(pi x)` of it. Any value is valid; only the low 17
/// bits (the phase mod 2) matter.
pub type HalfTurns = I16F16;

/// A value in `[-1, 1]` with 15 fractional bits (the output of `sin_pi`).
pub type Unit = I17F15;

/// A cosine in `[-1, 1]` with 30 fractional bits (the input of `acos`).
pub type Cosine = I2F30;

/// An angle as a fraction of a full turn, taken mod 1 (a binary angle:
/// 2^32 units per turn, so wrapping arithmetic is arithmetic mod 2 pi).
pub type Turns = U0F32;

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

/// [`RECIP_SEED`] over 2^15, the 16-bit seed of [`recip_knot`]'s first
/// step, so that the knot loads it without a shift (256 bytes).
const RECIP_SEED16: [u16; 128] = {
    let mut t = [0u16; 128];
    let mut i = 0;
    while i < 128 {
        // (Every entry under 2^31: the narrowing keeps every bit.)
        assert!(RECIP_SEED[i] >> 15 <= u16::MAX as u32);
        t[i] = (RECIP_SEED[i] >> 15) as u16;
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
    let y = RECIP_SEED[((x >> 24) & 0x7f) as usize];
    // y ~ 2^62 / x < 2^31; one more bit for 2^63 / x.
    newton(x, newton(x, y)) << 1
}

/// One Newton step of `y ~ 2^62 / x` (`x` in `[2^31, 2^32)`, `y` in 2.30):
/// `y (2 - x y)`, with 32 x 32 -> 64-bit products only (one `umull` each
/// on Cortex-M3+). Under 2^31 after each step, for every x (checked
/// exhaustively over [2^31, 2^32): Newton's step never overshoots 2^62 / x
/// by more than its truncation), so the narrowing keeps every bit.
#[inline(always)]
fn newton(x: u32, y: u32) -> u32 {
    // e = 2 - x y (x in 0.32, y in 2.30 -> x y in 2.30 after >> 32).
    let xy = (mul_uu(x, y) >> 32) as u32;
    let e = (1u32 << 31).wrapping_sub(xy);
    (mul_uu(y, e) >> 30) as u32
}

/// [`recip_norm`] with its first Newton step in 16-bit arithmetic (two
/// 16 x 16-bit products, where ARMv6-M would build two 32 x 32 -> 64-bit
/// ones from eight): within 11 units of the exact quotient (checked for
/// every `x` in `[2^31, 2^32)` by `every_reciprocal`, which CI runs), the
/// knots' reciprocal.
///
/// ```
/// let x = 3_000_000_000u32;
/// let r = fixel::formats::recip_knot(x) as u64;
/// let exact = (1u64 << 63) / x as u64;
/// assert!(r.abs_diff(exact) <= 11);
/// ```
#[inline(always)]
pub fn recip_knot(x: u32) -> u32 {
    ((recip_knot_product(x | 0x8000_0000) >> 30) as u32) << 1
}

/// [`recip_knot`]`(x) >> 2`, as the knots take it: the same value, from
/// the last product shifted by 31 (under 2^61, as the last step's result
/// is under 2^31: [`newton`]), so no mask is left to clear the bits the
/// shifts pass over (`every_reciprocal` compares the two at every `x`).
/// For `x` in `[2^31, 2^32)`, as a knot's `4 den` is (bit 29 of `den` set,
/// bit 30 clear): the top bit is not forced, one instruction less.
#[inline(always)]
pub(crate) fn recip_knot_quarter(x: u32) -> u32 {
    (recip_knot_product(x) >> 31) as u32
}

/// [`recip_knot`]'s last step before its shift: `y1 (2 - x y1)` in 2.60,
/// `y1` the first step's result, for `x` in `[2^31, 2^32)`.
#[inline(always)]
fn recip_knot_product(x: u32) -> u64 {
    let (y1, xy) = recip_knot_first(x);
    mul_uu(y1, (1u32 << 31).wrapping_sub(xy))
}

/// [`recip_knot_quarter`] on ARMv6-M: the last product's bits 31 to 62
/// from two 32-bit products rather than a 64-bit one (four `MULS` and the
/// carries). The last step's factor `2 - x y1` is `2^30 + f` with `f =
/// 2^30 - x y1 / 2^32` in `[-31443, 48643]` (every `x` in `[2^31, 2^32)`,
/// `every_reciprocal`), so `y1 (2^30 + f) / 2^31` is `y1 / 2` plus
/// `y1 f / 2^31`, whose pieces (`y1 / 2` split at bit 15, times `f`) fit
/// an `i32`: the same value (`every_reciprocal` compares them at every
/// `x`).
#[inline(always)]
pub(crate) fn recip_knot_quarter_pieces(x: u32) -> u32 {
    let (y1, xy) = recip_knot_first(x);
    let f = (1u32 << 30).wrapping_sub(xy) as i32;
    // y1 = 2 (h 2^15 + l) + b: floor(y1 f / 2^16) = h f + floor((2 l f +
    // b f) / 2^16), and floor((2 l f + f) / 2^16) = floor((l f + floor(f /
    // 2)) / 2^15).
    let half = y1 >> 1;
    let (h, l, b) = ((half >> 15) as i32, (half & 0x7FFF) as i32, (y1 & 1) as i32);
    let s = h
        .wrapping_mul(f)
        .wrapping_add(l.wrapping_mul(f).wrapping_add((f >> 1) & b.wrapping_neg()) >> 15);
    // floor((y1 2^14 + s) / 2^15).
    half.wrapping_add(((b << 14).wrapping_add(s) >> 15) as u32)
}

/// [`recip_knot`]'s first step and the second's `x y1 / 2^32`: `(y1, x
/// y1 >> 32)` for `x` in `[2^31, 2^32)`.
#[inline(always)]
fn recip_knot_first(x: u32) -> (u32, u32) {
    // y0 ~ 2^62 / x in 2.30, within the seed's 2^-8.
    // The first step on 16-bit halves: x y0 ~ 2^31, e ~ (2 - x y0) 2^15
    // (y0's top bits from a table of their own, but on ARMv6-M, where
    // LLVM then spilled more: per pixel 511.1 -> 515.4 insns/px).
    let i = ((x >> 24) & 0x7f) as usize;
    let y16 = if cfg!(fixel_mul16) {
        RECIP_SEED[i] >> 15
    } else {
        u32::from(RECIP_SEED16[i])
    };
    let x16 = x >> 16;
    let e16 = 0u32.wrapping_sub(x16.wrapping_mul(y16)) >> 16;
    let y1 = y16.wrapping_mul(e16);
    // The second in 32 bits, as recip_norm's ([`newton`] before its shift).
    (y1, (mul_uu(x, y1) >> 32) as u32)
}

/// `a * b`, exact: one `smull` where the core has a 32 x 32 -> 64-bit
/// multiply; on ARMv6-M (`MULS` only) four 16 x 16-bit products, where the
/// compiler would otherwise call a 64 x 64-bit library routine.
///
/// ```
/// assert_eq!(fixel::formats::mul_ii(-7, i32::MIN), 7 * (1i64 << 31));
/// ```
#[inline(always)]
pub fn mul_ii(a: i32, b: i32) -> i64 {
    if cfg!(fixel_mul16) {
        mul_ii_halves(a, b)
    } else {
        i64::from(a) * i64::from(b)
    }
}

/// `a * b` for a signed and an unsigned factor, exact (see [`mul_ii`]).
///
/// ```
/// assert_eq!(fixel::formats::mul_iu(-3, u32::MAX), -3 * i64::from(u32::MAX));
/// ```
#[inline(always)]
pub fn mul_iu(a: i32, b: u32) -> i64 {
    if cfg!(fixel_mul16) {
        mul_iu_halves(a, b)
    } else {
        i64::from(a) * i64::from(b)
    }
}

/// `a * b` for unsigned factors, exact (see [`mul_ii`]).
///
/// ```
/// assert_eq!(fixel::formats::mul_uu(u32::MAX, u32::MAX), u64::from(u32::MAX) * u64::from(u32::MAX));
/// ```
#[inline(always)]
pub fn mul_uu(a: u32, b: u32) -> u64 {
    if cfg!(fixel_mul16) {
        mul_uu_halves(a, b)
    } else {
        u64::from(a) * u64::from(b)
    }
}

/// `a.wrapping_mul(b)` for an `i64` and a small factor: on ARMv6-M from
/// 32-bit pieces (see [`mul_ii`]), elsewhere (and when fixel is built for
/// size) the native multiply.
///
/// ```
/// assert_eq!(fixel::formats::mul_wrapping(-5_000_000_000, -7), 35_000_000_000);
/// assert_eq!(fixel::formats::mul_wrapping(i64::MAX, 3), i64::MAX.wrapping_mul(3));
/// ```
#[inline(always)]
pub fn mul_wrapping(a: i64, b: i32) -> i64 {
    if cfg!(all(fixel_mul16, not(fixel_small))) {
        mul_wrapping_pieces(a, b)
    } else {
        a.wrapping_mul(i64::from(b))
    }
}

#[inline(always)]
fn mul_wrapping_pieces(a: i64, b: i32) -> i64 {
    // a = hi 2^32 + lo, lo unsigned: a b = lo b + (hi b mod 2^32) 2^32 (mod 2^64).
    let (lo, hi) = (a as u32, (a >> 32) as i32);
    mul_iu(b, lo).wrapping_add(i64::from(hi.wrapping_mul(b)) << 32)
}

/// `a.wrapping_mul(b)` for an `i64` and an unsigned 16-bit factor (a
/// pixel offset on the screen, never negative): on ARMv6-M three
/// 16 x 16-bit products (two fewer than [`mul_wrapping`]'s), elsewhere the
/// native multiply by a zero-extended factor (on Cortex-M4 two
/// instructions, `UMULL` and `MLA`).
///
/// ```
/// assert_eq!(fixel::formats::mul_wrapping_short(-5_000_000_000, 7), -35_000_000_000);
/// assert_eq!(fixel::formats::mul_wrapping_short(i64::MIN + 5, u16::MAX), (i64::MIN + 5).wrapping_mul(65535));
/// ```
#[inline(always)]
pub fn mul_wrapping_short(a: i64, b: u16) -> i64 {
    if cfg!(all(fixel_mul16, not(fixel_small))) {
        mul_wrapping_short_pieces(a, b)
    } else {
        a.wrapping_mul(i64::from(b))
    }
}

/// `c + a b` (wrapping) for a small unsigned `b`: on 32-bit cores with a
/// widening multiply (the M4: `UMLAL` and `MLA`) the low half's product
/// accumulated into `c` and the high half's into its top word, where a
/// product and a 64-bit add take four; elsewhere [`mul_wrapping_short`]
/// added (on 64-bit hosts the halves' form took the nearest 16-px frames
/// from 46.68 M to 47.42 M instructions; on ARMv6-M it spilled more,
/// 220.6 -> 225.1 insns/px).
#[inline(always)]
pub(crate) fn mul_add_short(c: i64, a: i64, b: u16) -> i64 {
    if cfg!(any(fixel_mul16, target_pointer_width = "64")) {
        c.wrapping_add(mul_wrapping_short(a, b))
    } else {
        mul_add_short_halves(c, a, b)
    }
}

/// [`mul_add_short`] from `a`'s halves: `c + lo b`, then `hi b` added to
/// the top word.
#[inline(always)]
fn mul_add_short_halves(c: i64, a: i64, b: u16) -> i64 {
    let b = u32::from(b);
    let r = (c as u64).wrapping_add(u64::from(a as u32) * u64::from(b));
    let hi = ((a >> 32) as u32).wrapping_mul(b);
    r.wrapping_add(u64::from(hi) << 32) as i64
}

#[inline(always)]
fn mul_wrapping_short_pieces(a: i64, b: u16) -> i64 {
    // a = hi 2^32 + mid 2^16 + low (mid, low unsigned 16-bit): mid b and
    // low b are under 2^32, so each product is one `MULS`.
    let b = u32::from(b);
    let (lo, hi) = (a as u32, (a >> 32) as i32);
    let (mid, low) = (lo >> 16, lo & 0xFFFF);
    (i64::from(mid * b) << 16)
        .wrapping_add(i64::from(low * b))
        .wrapping_add(i64::from(hi.wrapping_mul(b as i32)) << 32)
}

/// `(x >> s) as i32` for `s < 64`: on ARMv6-M from the two 32-bit halves
/// (a 64-bit shift by a variable amount is a library call there), unless
/// fixel is built for size.
///
/// ```
/// assert_eq!(fixel::formats::shr_low32(-1 << 40, 38), -4);
/// assert_eq!(fixel::formats::shr_low32(0x1234_5678_9abc_def0, 4), 0x89ab_cdef_u32 as i32);
/// ```
#[inline(always)]
pub fn shr_low32(x: i64, s: u32) -> i32 {
    if cfg!(all(fixel_mul16, not(fixel_small))) {
        shr_low32_halves(x, s)
    } else {
        (x >> s) as i32
    }
}

#[inline(always)]
fn shr_low32_halves(x: i64, s: u32) -> i32 {
    let (lo, hi) = (x as u32, (x >> 32) as i32);
    if s >= 32 {
        hi >> ((s - 32) & 31)
    } else if s == 0 {
        lo as i32
    } else {
        ((lo >> s) | ((hi as u32) << (32 - s))) as i32
    }
}

/// `x >> s` (arithmetic) for `s < 64`: on ARMv6-M from the two 32-bit
/// halves (a 64-bit shift by a variable amount is a library call there),
/// unless fixel is built for size. Set-up and the per-pixel runs.
#[inline(always)]
pub(crate) fn sar64(x: i64, s: u32) -> i64 {
    if cfg!(all(fixel_mul16, not(fixel_small))) {
        sar64_halves(x, s)
    } else {
        x >> (s & 63)
    }
}

/// `x << s` (wrapping) for `s < 64`, as [`sar64`].
#[inline(always)]
pub(crate) fn shl64(x: i64, s: u32) -> i64 {
    if cfg!(all(fixel_mul16, not(fixel_small))) {
        shl64_halves(x, s)
    } else {
        x << (s & 63)
    }
}

#[inline(always)]
fn sar64_halves(x: i64, s: u32) -> i64 {
    let (lo, hi) = (x as u32, (x >> 32) as i32);
    let s = s & 63;
    let (lo, hi) = if s >= 32 {
        ((hi >> (s - 32)) as u32, hi >> 31)
    } else if s == 0 {
        (lo, hi)
    } else {
        ((lo >> s) | ((hi as u32) << (32 - s)), hi >> s)
    };
    (i64::from(hi) << 32) | i64::from(lo)
}

#[inline(always)]
fn shl64_halves(x: i64, s: u32) -> i64 {
    let (lo, hi) = (x as u32, (x >> 32) as u32);
    let s = s & 63;
    let (lo, hi) = if s >= 32 {
        (0, lo << (s - 32))
    } else if s == 0 {
        (lo, hi)
    } else {
        (lo << s, (hi << s) | (lo >> (32 - s)))
    };
    ((u64::from(hi) << 32) | u64::from(lo)) as i64
}

/// `(x >> s) as i32` for `s < 32`: on 32-bit targets from the two 32-bit
/// halves, four instructions on Cortex-M3 and up, where a 64-bit shift by
/// a variable amount takes seven; on 64-bit hosts the one native shift
/// (the halves took the host's nearest 16-px frames from 45.10 M to
/// 46.68 M instructions).
///
/// ```
/// assert_eq!(fixel::formats::shr_low32_short(-1 << 40, 31), -512);
/// assert_eq!(fixel::formats::shr_low32_short(0x1234_5678_9abc_def0, 0), 0x9abc_def0_u32 as i32);
/// ```
#[inline(always)]
pub fn shr_low32_short(x: i64, s: u32) -> i32 {
    if cfg!(target_pointer_width = "64") {
        (x >> (s & 31)) as i32
    } else {
        shr_low32_short_halves(x, s)
    }
}

#[inline(always)]
fn shr_low32_short_halves(x: i64, s: u32) -> i32 {
    let (lo, hi) = (x as u32, (x >> 32) as u32);
    let s = s & 31;
    ((lo >> s) | ((hi << 1) << (31 - s))) as i32
}

/// `a * b` for a 16-bit `b`, exact: on ARMv6-M two 16 x 16-bit products
/// (half of [`mul_ii`]'s), elsewhere the native multiply.
///
/// ```
/// assert_eq!(fixel::formats::mul_short(-123_456_789, 40_000), -123_456_789 * 40_000);
/// assert_eq!(fixel::formats::mul_short(i32::MIN, u16::MAX), i64::from(i32::MIN) * 65_535);
/// ```
#[inline(always)]
pub fn mul_short(a: i32, b: u16) -> i64 {
    if cfg!(fixel_mul16) {
        mul_short_halves(a, b)
    } else {
        i64::from(a) * i64::from(b)
    }
}

/// `floor((l_1 d_1 + l_2 d_2) / 2^30)` for `d_k` in `(-2^15, 2^15)`, exact
/// (the sum is under 2^47 in magnitude, so the quotient fits an `i32`):
/// the varyings' weighted sum at a knot for a triangle whose corners'
/// varyings differ by less than 2^15 units. From 16-bit halves of the
/// weights: four 32-bit products where two [`mul_ii`]s take eight on
/// ARMv6-M. The same value as the 64-bit sum on every target.
///
/// ```
/// use fixel::formats::mix_short;
/// let (l, d) = ([i32::MIN, 1 << 30], [-32_767, 32_767]);
/// let exact = (-(1i64 << 31) * -32_767 + (1i64 << 30) * 32_767) >> 30;
/// assert_eq!(i64::from(mix_short(l, d)), exact);
/// ```
#[inline(always)]
pub fn mix_short(l: [i32; 2], d: [i32; 2]) -> i32 {
    // l_k = h_k 2^16 + o_k (o_k unsigned): |h_k d_k| < 2^30, |o_k d_k| < 2^31.
    let (h, o) = (l.map(|l| l >> 16), l.map(|l| l & 0xFFFF));
    let b = [o[0].wrapping_mul(d[0]), o[1].wrapping_mul(d[1])];
    // The sum is m 2^16 + r with 0 <= r < 2^16, m = sum h_k d_k + sum
    // floor(b_k / 2^16) + the carry of the b_k's low halves; |m| < 2^31,
    // so its wrapping sum is exact, and floor(sum / 2^30) = floor(m / 2^14).
    let carry = ((b[0] & 0xFFFF) + (b[1] & 0xFFFF)) >> 16;
    let m = h[0]
        .wrapping_mul(d[0])
        .wrapping_add(h[1].wrapping_mul(d[1]))
        .wrapping_add(b[0] >> 16)
        .wrapping_add(b[1] >> 16)
        .wrapping_add(carry);
    m >> 14
}

/// `floor((l_1 d_1 + l_2 d_2) / 2^30)` for convex weights (`l_k >= 0`,
/// `l_1 + l_2 <= 2^30`: a pixel inside the attribute triangle) and `d_k`
/// in `(-2^29, 2^29)`, exact: the varyings' weighted sum at a knot inside
/// the triangle. From 15-bit pieces of both factors, so that every partial
/// sum fits an `i32`: eight 32-bit products where two [`mul_ii`]s take
/// eight and the 64-bit carries on ARMv6-M. The same value as the 64-bit
/// sum on every target.
///
/// ```
/// use fixel::formats::mix_convex;
/// let (l, d) = ([(1 << 30) - 5, 5], [(1 << 29) - 1, -(1 << 29) + 1]);
/// let exact = (i64::from(l[0]) * i64::from(d[0]) + i64::from(l[1]) * i64::from(d[1])) >> 30;
/// assert_eq!(i64::from(mix_convex(l, d)), exact);
/// ```
#[inline(always)]
pub fn mix_convex(l: [i32; 2], d: [i32; 2]) -> i32 {
    // x = h 2^15 + o (o in [0, 2^15)), so l_k d_k = lh dh 2^30 + (lh do +
    // lo dh) 2^15 + lo do, and floor(sum / 2^30) = s + floor((m +
    // floor(r / 2^15)) / 2^15) with s = sum lh dh, m = sum (lh do + lo dh),
    // r = sum lo do. With lh_1 + lh_2 <= 2^15 and |dh| <= 2^14: the lh do
    // sum is under 2^30, each lo dh under 2^29 in magnitude, r under 2^31,
    // and m + r / 2^15 under 2 (2^15 - 1)^2 + 2^16 < 2^31: no partial sum
    // leaves the i32 range (s itself is under 2^30 in magnitude).
    let (lh, lo) = (l.map(|l| l >> 15), l.map(|l| l & 0x7FFF));
    let (dh, dl) = (d.map(|d| d >> 15), d.map(|d| d & 0x7FFF));
    let s = lh[0]
        .wrapping_mul(dh[0])
        .wrapping_add(lh[1].wrapping_mul(dh[1]));
    let m = (lh[0].wrapping_mul(dl[0]))
        .wrapping_add(lo[0].wrapping_mul(dh[0]))
        .wrapping_add(lh[1].wrapping_mul(dl[1]))
        .wrapping_add(lo[1].wrapping_mul(dh[1]));
    let r = (lo[0].wrapping_mul(dl[0]) as u32).wrapping_add(lo[1].wrapping_mul(dl[1]) as u32);
    s.wrapping_add(m.wrapping_add((r >> 15) as i32) >> 15)
}

/// `floor(p r / 2^29)` modulo 2^32 for `p` in `[0, 2^30)` and `r` in
/// `[0, 2^31)`, exact: a knot's weight for a pixel near the triangle, from
/// 15-bit pieces of both factors, four 32-bit products where [`mul_ii`]
/// takes four and the 64-bit carries on ARMv6-M. The same value as the
/// 64-bit product's bits 29 to 60 on every target.
///
/// ```
/// use fixel::formats::weight_near;
/// let (p, r) = ((1 << 30) - 1, (1 << 30) + 3);
/// assert_eq!(weight_near(p, r), ((i64::from(p) * i64::from(r)) >> 29) as u32);
/// ```
#[inline(always)]
pub fn weight_near(p: u32, r: u32) -> u32 {
    // x = h 2^15 + o (o in [0, 2^15)): p r = ph rh 2^30 + (ph ro + po rh)
    // 2^15 + po ro, so floor(p r / 2^29) = 2 ph rh + floor((m + floor(po ro
    // / 2^15)) / 2^14) with m = ph ro + po rh: ph < 2^15 and rh < 2^16, so
    // m < 2^30 + 2^31 and the sum fits a u32.
    let (ph, po) = (p >> 15, p & 0x7FFF);
    let (rh, ro) = (r >> 15, r & 0x7FFF);
    // (Wrapping operations: for any inputs the function returns, never
    // panics; the bounds above make them exact.)
    let m = ph.wrapping_mul(ro).wrapping_add(po.wrapping_mul(rh));
    let s = ph.wrapping_mul(rh) << 1;
    s.wrapping_add(m.wrapping_add(po.wrapping_mul(ro) >> 15) >> 14)
}

#[inline(always)]
fn mul_short_halves(a: i32, b: u16) -> i64 {
    // a = ah 2^16 + al with al unsigned: |ah b| < 2^31, al b < 2^32.
    let (ah, al, b) = (a >> 16, a as u32 & 0xFFFF, u32::from(b));
    (i64::from(ah * b as i32) << 16) + i64::from(al * b)
}

/// `a * b` for `|a| < 2^47` and a 16-bit `b`, exact (see [`mul_short`]).
///
/// ```
/// assert_eq!(fixel::formats::mul_wide_short(-(1 << 46) + 12_345, 65_535), (-(1i64 << 46) + 12_345) * 65_535);
/// ```
#[inline(always)]
pub fn mul_wide_short(a: i64, b: u16) -> i64 {
    if cfg!(fixel_mul16) {
        mul_wide_short_halves(a, b)
    } else {
        a.wrapping_mul(i64::from(b))
    }
}

#[inline(always)]
fn mul_wide_short_halves(a: i64, b: u16) -> i64 {
    let (ah, al) = ((a >> 16) as i32, (a as u32 & 0xFFFF) * u32::from(b));
    (mul_short_halves(ah, b) << 16) + i64::from(al)
}

/// `x >> s` for `s < 32` (arithmetic): on ARMv6-M from the two 32-bit
/// halves, unless fixel is built for size.
///
/// ```
/// assert_eq!(fixel::formats::shr_short(-1 << 40, 31), -512);
/// assert_eq!(fixel::formats::shr_short(0x1234_5678_9abc_def0, 4), 0x0123_4567_89ab_cdef);
/// assert_eq!(fixel::formats::shr_short(-5, 0), -5);
/// ```
#[inline(always)]
pub fn shr_short(x: i64, s: u32) -> i64 {
    if cfg!(all(fixel_mul16, not(fixel_small))) {
        shr_short_halves(x, s)
    } else {
        x >> (s & 31)
    }
}

#[inline(always)]
fn shr_short_halves(x: i64, s: u32) -> i64 {
    let s = s & 31;
    let hi = ((x >> 32) as i32) >> s;
    let lo = shr_low32_short(x, s) as u32;
    (i64::from(hi) << 32) | i64::from(lo)
}

/// `x.leading_zeros()`: on ARMv6-M (no `CLZ`) a five-step binary search
/// instead of a library call, unless fixel is built for size.
///
/// ```
/// assert_eq!((fixel::formats::clz(0), fixel::formats::clz(1), fixel::formats::clz(u32::MAX)), (32, 31, 0));
/// ```
#[inline(always)]
pub fn clz(x: u32) -> u32 {
    if cfg!(all(fixel_mul16, not(fixel_small))) {
        clz_search(x)
    } else {
        x.leading_zeros()
    }
}

/// `x.leading_zeros()` for a `u64`, from [`clz`] of its halves.
///
/// ```
/// assert_eq!((fixel::formats::clz64(0), fixel::formats::clz64(1 << 40), fixel::formats::clz64(3)), (64, 23, 62));
/// ```
#[inline(always)]
pub fn clz64(x: u64) -> u32 {
    if cfg!(all(fixel_mul16, not(fixel_small))) {
        clz64_halves(x)
    } else {
        x.leading_zeros()
    }
}

#[inline(always)]
fn clz64_halves(x: u64) -> u32 {
    let hi = (x >> 32) as u32;
    if hi != 0 {
        clz_search(hi)
    } else {
        32 + clz_search(x as u32)
    }
}

/// The leading zeros of each byte value (8 for 0).
const CLZ8: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut i = 0;
    while i < 256 {
        t[i] = (i as u8).leading_zeros() as u8;
        i += 1;
    }
    t
};

/// `x.leading_zeros()` without a CLZ instruction (ARMv6-M has none): two
/// halving steps, then a table of the top byte's (zero gives 32: 16 + 8 +
/// 8).
#[inline(always)]
fn clz_search(x: u32) -> u32 {
    let (mut x, mut n) = (x, 0);
    if x >> 16 == 0 {
        n += 16;
        x <<= 16;
    }
    if x >> 24 == 0 {
        n += 8;
        x <<= 8;
    }
    n + u32::from(CLZ8[(x >> 24) as usize])
}

// a = ah 2^16 + al with al in [0, 2^16) and ah the arithmetic shift (signed),
// so that every partial product below fits 32 bits. Inlined, unless fixel
// is built for size.
#[cfg_attr(fixel_small, inline(never))]
#[cfg_attr(not(fixel_small), inline(always))]
fn mul_ii_halves(a: i32, b: i32) -> i64 {
    let (al, ah) = ((a & 0xFFFF) as u32, a >> 16);
    let (bl, bh) = ((b & 0xFFFF) as u32, b >> 16);
    let ll = al * bl; // < 2^32
    let mid = i64::from(al as i32 * bh) + i64::from(ah * bl as i32); // each |.| < 2^31
    (i64::from(ah * bh) << 32) + (mid << 16) + i64::from(ll)
}

#[cfg_attr(fixel_small, inline(never))]
#[cfg_attr(not(fixel_small), inline(always))]
fn mul_iu_halves(a: i32, b: u32) -> i64 {
    let (al, ah) = ((a & 0xFFFF) as u32, a >> 16);
    let (bl, bh) = (b & 0xFFFF, b >> 16);
    let ll = al * bl; // < 2^32
    let mid = i64::from(al * bh) + i64::from(ah * bl as i32); // < 2^32, |.| < 2^31
    (i64::from(ah * bh as i32) << 32) + (mid << 16) + i64::from(ll)
}

#[cfg_attr(fixel_small, inline(never))]
#[cfg_attr(not(fixel_small), inline(always))]
fn mul_uu_halves(a: u32, b: u32) -> u64 {
    let (al, ah) = (a & 0xFFFF, a >> 16);
    let (bl, bh) = (b & 0xFFFF, b >> 16);
    let mid = u64::from(al * bh) + u64::from(ah * bl);
    (u64::from(ah * bh) << 32) + (mid << 16) + u64::from(al * bl)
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
        let bits = 64 - clz64(x); // 1..=64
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

    /// [`Recip::new`] of a 32-bit `x >= 1` (the same value), in 32-bit
    /// operations.
    ///
    /// ```
    /// use fixel::formats::Recip;
    /// assert_eq!(Recip::new32(12_345), Recip::new(12_345));
    /// ```
    #[inline]
    pub fn new32(x: u32) -> Recip {
        let x = x.max(1);
        let bits = 32 - clz(x); // 1..=32
        Recip {
            mant: recip_norm(x << (32 - bits)),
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
    extern crate std;
    use super::*;

    #[test]
    fn products_from_halves_are_exact() {
        let edge = [
            0,
            1,
            -1,
            2,
            0xFFFF,
            0x1_0000,
            -0x1_0000,
            0x7FFF,
            -0x8000,
            i32::MAX,
            i32::MIN,
            i32::MIN + 1,
        ];
        let mut x = 0x2545_F491_u32;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x as i32
        };
        let mut pairs: std::vec::Vec<(i32, i32)> = std::vec::Vec::new();
        for &a in &edge {
            for &b in &edge {
                pairs.push((a, b));
            }
        }
        for _ in 0..100_000 {
            pairs.push((next(), next()));
        }
        for (a, b) in pairs {
            let wide = (i64::from(a) << 32) ^ i64::from(b).wrapping_mul(0x9E37_79B9);
            assert_eq!(
                mul_wrapping_pieces(wide, b),
                wide.wrapping_mul(i64::from(b))
            );
            assert_eq!(
                mul_wrapping_short_pieces(wide, b as u16),
                wide.wrapping_mul(i64::from(b as u16))
            );
            for s in [0, 1, 5, 31, 32, 33, 47, 62, 63] {
                assert_eq!(
                    shr_low32_halves(wide, s),
                    (wide >> s) as i32,
                    "{wide} >> {s}"
                );
            }
            for s in [0, 1, 5, 17, 30, 31] {
                assert_eq!(shr_low32_short(wide, s), (wide >> s) as i32);
                assert_eq!(shr_low32_short_halves(wide, s), (wide >> s) as i32);
            }
            assert_eq!(clz_search(a as u32), (a as u32).leading_zeros());
            assert_eq!(clz64_halves(wide as u64), (wide as u64).leading_zeros());
            assert_eq!(
                clz64_halves(a as u32 as u64),
                u64::from(a as u32).leading_zeros()
            );
            assert_eq!(mul_ii_halves(a, b), i64::from(a) * i64::from(b), "{a} {b}");
            assert_eq!(
                mul_iu_halves(a, b as u32),
                i64::from(a) * i64::from(b as u32),
                "{a} {b}"
            );
            assert_eq!(
                mul_uu_halves(a as u32, b as u32),
                u64::from(a as u32) * u64::from(b as u32)
            );
        }
    }

    /// The leading-zero counts without CLZ, at every count: each bit
    /// length, with the bits below it all clear, all set and mixed.
    #[test]
    fn leading_zeros_at_every_bit_length() {
        for k in 0..=64u32 {
            let top = if k == 0 { 0 } else { 1u64 << (k - 1) };
            let below = top.wrapping_sub(1) & !top;
            for x in [top, top | below, top | (below & 0x5555_5555_5555_5555)] {
                assert_eq!(clz64_halves(x), x.leading_zeros(), "{x:#x}");
                if k <= 32 {
                    assert_eq!(clz_search(x as u32), (x as u32).leading_zeros(), "{x:#x}");
                }
            }
        }
    }

    #[test]
    fn short_products_and_shifts_from_halves_are_exact() {
        let mut r = crate::tests::Rng(0x1234_5678_9abc_def1);
        let mut cases: std::vec::Vec<(i64, u16)> = std::vec::Vec::new();
        for a in [0, 1, -1, i32::MAX, i32::MIN, 0xFFFF, -0x1_0000, 0x7FFF_0000] {
            for b in [0u16, 1, 0x7FFF, 0x8000, u16::MAX] {
                cases.push((i64::from(a), b));
            }
        }
        for _ in 0..100_000 {
            cases.push((r.next() as i64 >> (r.next() % 40), r.next() as u16));
        }
        for (a, b) in cases {
            let a32 = a as i32;
            assert_eq!(mul_short_halves(a32, b), i64::from(a32) * i64::from(b));
            let a47 = a >> 17; // |a| < 2^47
            assert_eq!(mul_wide_short_halves(a47, b), a47 * i64::from(b));
            for s in [0, 1, 7, 16, 29, 31] {
                assert_eq!(shr_short_halves(a, s), a >> s);
            }
        }
    }

    /// Every input of the knots' reciprocal and of the one it shortens:
    /// `cargo test --release -p fixel -- --ignored every_reciprocal` (about
    /// 10 s): recip_norm within 4 units of `2^63 / x`, recip_knot within 11.
    #[test]
    #[ignore = "2^31 inputs: run in release (CI does)"]
    fn every_reciprocal() {
        for x in (1u64 << 31..1 << 32).map(|x| x as u32) {
            let exact = (1u64 << 63) / u64::from(x);
            assert!(u64::from(recip_norm(x)).abs_diff(exact) <= 4, "{x:#x}");
            assert!(u64::from(recip_knot(x)).abs_diff(exact) <= 11, "{x:#x}");
            assert_eq!(recip_knot_quarter(x), recip_knot(x) >> 2, "{x:#x}");
            assert_eq!(recip_knot_quarter_pieces(x), recip_knot(x) >> 2, "{x:#x}");
            let f = (1u32 << 30).wrapping_sub(recip_knot_first(x).1) as i32;
            assert!((-31_443..=48_643).contains(&f), "{x:#x}");
        }
    }

    /// The ARMv6-M's form of the knots' reciprocal on a sample (every `x`
    /// in `every_reciprocal`).
    #[test]
    fn recip_knot_quarter_pieces_is_the_quarter() {
        let mut r = crate::tests::Rng(0x51c0_77e3);
        for i in 0..1_000_000u32 {
            let x = match i % 3 {
                0 => (r.next() as u32) | 1 << 31,
                1 => (1 << 31) + i,
                _ => u32::MAX - i,
            };
            assert_eq!(recip_knot_quarter_pieces(x), recip_knot(x) >> 2, "{x:#x}");
        }
    }

    #[test]
    fn mix_convex_is_the_64_bit_sum() {
        let mut r = crate::tests::Rng(0x3c1d_05e2);
        let one = 1i32 << 30;
        let l_ends = [
            [0, 0],
            [one, 0],
            [0, one],
            [one - 1, 1],
            [1 << 29, 1 << 29],
            [(1 << 29) - 1, (1 << 29) + 1],
            [0x7FFF, 0x8000],
            [one - 0x7FFF, 0x7FFF],
            [1, 0],
        ];
        let top = (1 << 29) - 1;
        let d_ends = [0, 1, -1, top, -top, 0x7FFF, -0x8000, 0x8000, -0x7FFF];
        let mut cases = std::vec::Vec::new();
        for &l in &l_ends {
            for &d1 in &d_ends {
                for &d2 in &d_ends {
                    cases.push((l, [d1, d2]));
                }
            }
        }
        let d = |r: &mut crate::tests::Rng| (r.next() as i32) % (1 << 29);
        cases.extend((0..400_000).map(|_| {
            let l1 = (r.next() % (one as u64 + 1)) as i32;
            let l2 = (r.next() % ((one - l1) as u64 + 1)) as i32;
            ([l1, l2], [d(&mut r), d(&mut r)])
        }));
        for (l, dd) in cases {
            let exact =
                (i64::from(l[0]) * i64::from(dd[0]) + i64::from(l[1]) * i64::from(dd[1])) >> 30;
            assert_eq!(i64::from(mix_convex(l, dd)), exact, "{l:?} {dd:?}");
        }
    }

    /// `mul_add_short` is the wrapping `c + a b` for any `a`, `c` and
    /// 16-bit `b`, and so is its form from `a`'s halves (the M4's, tested
    /// here directly) and, under `fixel_mul16`, from 16-bit pieces.
    #[test]
    fn mul_add_short_is_the_wrapping_sum() {
        let mut r = crate::tests::Rng(0x6d61_6464);
        let ends = [
            0i64,
            1,
            -1,
            i64::MAX,
            i64::MIN,
            1 << 32,
            -(1 << 32),
            u32::MAX as i64,
        ];
        let mut cases = std::vec::Vec::new();
        for &a in &ends {
            for &c in &ends {
                for b in [0u16, 1, 2, 0x7FFF, 0x8000, u16::MAX] {
                    cases.push((c, a, b));
                }
            }
        }
        cases.extend((0..400_000).map(|_| (r.next() as i64, r.next() as i64, r.next() as u16)));
        for (c, a, b) in cases {
            let want = c.wrapping_add(a.wrapping_mul(i64::from(b)));
            assert_eq!(super::mul_add_short(c, a, b), want, "{c} + {a} * {b}");
            assert_eq!(
                super::mul_add_short_halves(c, a, b),
                want,
                "{c} + {a} * {b}"
            );
        }
    }

    #[test]
    fn weight_near_is_the_64_bit_product() {
        let mut r = crate::tests::Rng(0x3c1d_05e3);
        let p_ends = [
            0u32,
            1,
            0x7FFF,
            0x8000,
            (1 << 29) - 1,
            1 << 29,
            (1 << 30) - 1,
        ];
        let r_ends = [
            0u32,
            1,
            0x7FFF,
            0x8000,
            1 << 29,
            (1 << 29) + 1,
            1 << 30,
            (1 << 30) + 3,
            (1 << 31) - 1,
        ];
        let mut cases = std::vec::Vec::new();
        for &p in &p_ends {
            for &q in &r_ends {
                cases.push((p, q));
            }
        }
        cases.extend((0..400_000).map(|_| {
            let p = (r.next() >> 34) as u32; // [0, 2^30)
            let q = (r.next() >> 33) as u32; // [0, 2^31)
            (p, q)
        }));
        for (p, q) in cases {
            let exact = ((u64::from(p) * u64::from(q)) >> 29) as u32;
            assert_eq!(weight_near(p, q), exact, "{p:#x} {q:#x}");
        }
    }

    #[test]
    fn mix_short_is_the_64_bit_sum() {
        let mut r = crate::tests::Rng(0x3c1d_05e1);
        let ends = [
            0,
            1,
            -1,
            i32::MIN,
            i32::MAX,
            1 << 30,
            -(1 << 30),
            0xFFFF,
            0x1_0000,
        ];
        let d_ends = [0, 1, -1, 32_767, -32_767, 0x7F00, -0x100];
        let mut cases = std::vec::Vec::new();
        for &l1 in &ends {
            for &l2 in &ends {
                for &d1 in &d_ends {
                    for &d2 in &d_ends {
                        cases.push(([l1, l2], [d1, d2]));
                    }
                }
            }
        }
        let d = |r: &mut crate::tests::Rng| (r.next() as i32) % 32_768;
        cases.extend(
            (0..200_000).map(|_| ([r.next() as i32, r.next() as i32], [d(&mut r), d(&mut r)])),
        );
        for (l, dd) in cases {
            let exact =
                (i64::from(l[0]) * i64::from(dd[0]) + i64::from(l[1]) * i64::from(dd[1])) >> 30;
            assert_eq!(i64::from(mix_short(l, dd)), exact, "{l:?} {dd:?}");
        }
    }

    #[test]
    fn shifts_from_halves_are_the_64_bit_shifts() {
        let mut r = crate::tests::Rng(0x5417_f7ed);
        let xs: std::vec::Vec<i64> = [0, 1, -1, i64::MIN, i64::MAX, 1 << 31, -(1 << 31), 1 << 32]
            .into_iter()
            .chain((0..2000).map(|_| r.next() as i64))
            .collect();
        for x in xs {
            for s in 0..64 {
                assert_eq!(sar64_halves(x, s), x >> s, "{x:#x} >> {s}");
                assert_eq!(shl64_halves(x, s), x << s, "{x:#x} << {s}");
            }
        }
    }

    #[test]
    fn recip_knot_is_within_11_units() {
        // (Every x in `every_reciprocal`, ignored; here every 2048th, the
        // ends and the seed table's interval ends.)
        let mut xs: std::vec::Vec<u32> = (0..1u32 << 20).map(|i| (1 << 31) | (i << 11)).collect();
        xs.extend([u32::MAX, 1 << 31, (1 << 31) + 1]);
        xs.extend((0..128u32).flat_map(|i| {
            let b = (1u32 << 31) | (i << 24);
            [b, b.wrapping_sub(1) | (1 << 31), b | 0xFF_FFFF]
        }));
        for x in xs {
            let exact = (1u64 << 63) / u64::from(x);
            let r = u64::from(recip_knot(x));
            assert!(r.abs_diff(exact) <= 11, "{x:#x}: {r} vs {exact}");
        }
    }

    #[test]
    fn recip_of_32_bits_equals_the_64_bit_one() {
        let mut r = crate::tests::Rng(99);
        for x in [
            1u32,
            2,
            3,
            255,
            1 << 16,
            (1 << 29) + 7,
            (1 << 30) - 1,
            u32::MAX,
        ]
        .into_iter()
        .chain((0..100_000).map(|_| (r.next() >> (r.next() % 32)) as u32))
        {
            assert_eq!(Recip::new32(x), Recip::new(u64::from(x)), "{x}");
        }
    }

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
        // The steps' narrowing is exact: no result reaches 2^32 - 1, which
        // a clamp would have produced.
        assert!(recip_norm(1 << 31) < u32::MAX && recip_norm(u32::MAX) > (1 << 31) - 8);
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

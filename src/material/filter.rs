//! Texture filters (conventions §5): [`Nearest`], [`Bilinear`] and
//! [`Hermite`] as types, their weights and the weighted mean.

use super::texture::{FilterWeight, ONE};

/// A filter: how texels around a point are weighted.
///
/// Implemented by [`Nearest`], [`Bilinear`] and [`Hermite`]; shaders take
/// the filter as a type parameter, so the per-pixel code is specialised.
pub trait Filter: Copy + Default + core::fmt::Debug {
    /// False for nearest (one texel), true for the four-texel filters.
    const INTERPOLATES: bool;
    /// The weight of the far texel for a fraction `f` (both 0..=4096).
    fn weight(f: FilterWeight) -> FilterWeight;
}

/// Nearest texel: the notes' constant colour per tile, `(floor(s), floor(t))`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Nearest;

/// Bilinear interpolation of the four nearest texels.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Bilinear;

/// Hermite interpolation: bilinear with weights `3f^2 - 2f^3` (the notes'
/// `u''`), C1 across texel boundaries, so no Mach bands.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Hermite;

impl Filter for Nearest {
    const INTERPOLATES: bool = false;
    #[inline(always)]
    fn weight(_: FilterWeight) -> FilterWeight {
        0
    }
}

impl Filter for Bilinear {
    const INTERPOLATES: bool = true;
    #[inline(always)]
    fn weight(f: FilterWeight) -> FilterWeight {
        f
    }
}

/// `3f^2 - 2f^3`, rounded: `f^2` in 0.18 times `3 - 2f` in 2.12 fits `u32`.
const fn hermite(f: FilterWeight) -> FilterWeight {
    let f2 = (f * f) >> 6; // 0.18
    (f2 * (3 * ONE - 2 * f) + (1 << 17)) >> 18
}

/// [`hermite`] of every fraction `0..=ONE` (8 KB, linked only where the
/// filter is used): one load per weight in the span loops.
static HERMITE: [u16; ONE as usize + 1] = {
    let mut t = [0u16; ONE as usize + 1];
    let mut f = 0;
    while f <= ONE {
        t[f as usize] = hermite(f) as u16;
        f += 1;
    }
    t
};

impl Filter for Hermite {
    const INTERPOLATES: bool = true;
    /// `3f^2 - 2f^3`, rounded, from a table of every fraction.
    #[inline(always)]
    fn weight(f: FilterWeight) -> FilterWeight {
        FilterWeight::from(HERMITE[f.min(ONE) as usize])
    }
}

/// `a (1 - w) + b w` with `w` in 0..=4096: the result has 12 more fractional bits.
#[inline(always)]
pub(crate) fn lerp(a: u32, b: u32, w: FilterWeight) -> u32 {
    a * (ONE - w) + b * w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table is the formula, at every fraction (and past 1, clamped).
    #[test]
    fn hermite_table_is_the_formula() {
        for f in 0..=ONE + 16 {
            assert_eq!(Hermite::weight(f), hermite(f.min(ONE)), "{f}");
        }
        assert_eq!(
            (
                Hermite::weight(0),
                Hermite::weight(ONE / 2),
                Hermite::weight(ONE)
            ),
            (0, 2048, 4096)
        );
    }
}

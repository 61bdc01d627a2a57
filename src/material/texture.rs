//! 2-D texture tables (notes 11.1 "3D texture arrays" in 2-D, 11.2), their
//! filters and wraps, and the texture shaders (conventions §5).
//!
//! * [`Texture`] borrows a row-major table of [`Texel`]s (Rgb565, Rgb888 or
//!   Gray8), so it can sit in flash as `const` data.
//! * [`Sampler`] adds a wrap per axis ([`Wrap`]) and an [`Origin`].
//! * Filters are types: [`Nearest`], [`Bilinear`], [`Hermite`].
//! * Shaders: [`Textured`] (filtered, any output colour), [`Unfiltered`]
//!   (nearest, the texel itself, no conversion), [`Modulated`] (filtered,
//!   times the interpolated per-vertex colour or irradiance).
//!
//! Varyings are texel-space coordinates `s = u W`, `t = v H` in
//! [`TexelCoord`] (20.12). [`Shader::triangle`](crate::Shader::triangle)
//! reduces them by a common period of the wrap (1 for repeat, 2 for mirror,
//! in `u`) computed exactly in integers, so repeat stays exact for any
//! `|u| < 2^31`; a triangle may then span `2^19` texels per axis (values
//! past that saturate).

//!
//! ```
//! use embedded_graphics_core::pixelcolor::{Rgb565, Rgb888, RgbColor};
//! use fixel::material::{Bilinear, Sampler, Texture, Textured, Wrap};
//! const CHECKER: [Rgb565; 4] = [Rgb565::BLACK, Rgb565::WHITE, Rgb565::WHITE, Rgb565::BLACK];
//! let tex = Texture::new(&CHECKER, 2, 2).unwrap();
//! let sampler = Sampler::new(tex).wrap(Wrap::Repeat, Wrap::Clamp);
//! let shader = Textured::bilinear(sampler); // output colour inferred where it is drawn
//! # let _: &Textured<'_, Rgb565, Bilinear, Rgb888> = &shader;
//! // Half way between the texel centres of a row: the mean of black and white.
//! assert_eq!(sampler.sample::<Bilinear>([0.5, 0.25]), Rgb888::new(128, 128, 128));
//! ```

use crate::Error;
use embedded_graphics_core::pixelcolor::raw::RawU16;
use embedded_graphics_core::pixelcolor::{
    Gray8, GrayColor, IntoStorage, PixelColor, Rgb565, Rgb888, RgbColor,
};

// The texel formats and the table are here; the wraps, filters, sampler and
// shaders are in private sibling modules, re-exported here at their paths.
pub use super::filter::{Bilinear, Filter, Hermite, Nearest};
pub use super::sampler::{Origin, Sampler};
pub use super::textured::{Filtered, Modulated, Textured, Unfiltered};
pub use super::wrap::Wrap;
pub use crate::formats::MODULATION_FRAC_BITS;

pub use crate::formats::{FILTERED_FRAC_BITS, FilterWeight, TEXEL_FRAC_BITS, TexelCoord};
pub(super) const ONE: u32 = 1 << TEXEL_FRAC_BITS;
pub(super) const FRAC_MASK: i32 = ONE as i32 - 1;
pub(super) const HALF_TEXEL: i64 = 1 << (TEXEL_FRAC_BITS - 1);

/// Largest width or height of a [`Texture`].
pub const MAX_TEXTURE_SIZE: usize = 1 << 14;

/// A texel format that can be filtered: its 8-bit channels (conventions §5:
/// Rgb565 widened by embedded-graphics' `Rgb888::from`, Gray8 as `(l, l, l)`),
/// and the weighted mean of four texels in its own channel depth.
pub trait Texel: PixelColor {
    /// The texel as 8-bit red, green, blue.
    fn rgb(self) -> [u8; 3];

    /// The mean of four texels with weights `w` (0.12, summing to 4096),
    /// channel by channel in the format's own depth, rounded to nearest
    /// (the [`Filtered`] shader's filter).
    ///
    /// ```
    /// use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
    /// use fixel::material::Texel;
    /// let c = [Rgb565::BLACK, Rgb565::WHITE, Rgb565::BLACK, Rgb565::WHITE];
    /// assert_eq!(Rgb565::mean4(c, [1024; 4]), Rgb565::new(16, 32, 16));
    /// ```
    fn mean4(c: [Self; 4], w: [u32; 4]) -> Self;
}

/// `sum w_k c_k / 4096`, rounded to nearest (channels under 2^8: no overflow).
#[inline(always)]
fn mean4_channel(c: [u8; 4], w: [u32; 4]) -> u8 {
    // (Wrapping: weights that do not sum to 4096 give a wrong colour, not a panic.)
    let s = (0..4).fold(ONE / 2, |s, k| {
        s.wrapping_add(w[k].wrapping_mul(u32::from(c[k])))
    });
    (s >> TEXEL_FRAC_BITS) as u8
}

/// [`mean4_channel`] of the three channels of four raw Rgb565 texels at
/// once: each texel spread over a `u64` with blue at bit 0, green at 21
/// and red at 43 (`c | c << 16 | c << 32`, masked), so one product per
/// texel weights all three. Each channel's sum `2048 + sum w_k c_k` is
/// under `4096 * 63 + 2048 < 2^18` when the weights sum to 4096, so no
/// field reaches the next (gaps of 21 and 22 bits) nor past bit 63: the
/// channels are exactly [`mean4_channel`]'s. (Other weights give another
/// wrong colour, and no panic.)
#[inline(always)]
fn mean4_565_spread(c: [u16; 4], w: [u32; 4]) -> u16 {
    const FIELDS: u64 = 0x1F | 0x7E0 << 16 | 0xF800 << 32;
    const HALF: u64 = (ONE as u64 / 2) * (1 | 1 << 21 | 1 << 43);
    let spread = |c: u16| {
        let c = u64::from(c);
        (c | c << 16 | c << 32) & FIELDS
    };
    let s = (0..4).fold(HALF, |s, k| {
        s.wrapping_add(u64::from(w[k]).wrapping_mul(spread(c[k])))
    });
    let (b, g, r) = ((s >> 12) & 0x1F, (s >> 33) & 0x3F, (s >> 55) & 0x1F);
    (r << 11 | g << 5 | b) as u16
}

impl Texel for Rgb888 {
    #[inline(always)]
    fn rgb(self) -> [u8; 3] {
        [self.r(), self.g(), self.b()]
    }
    #[inline(always)]
    fn mean4(c: [Self; 4], w: [u32; 4]) -> Self {
        let m = |f: fn(&Rgb888) -> u8| mean4_channel(c.each_ref().map(f), w);
        Rgb888::new(m(Rgb888::r), m(Rgb888::g), m(Rgb888::b))
    }
}

impl Texel for Rgb565 {
    #[inline(always)]
    fn rgb(self) -> [u8; 3] {
        Rgb888::from(self).rgb()
    }
    /// In 5, 6 and 5 bits. On 64-bit targets the three channels are
    /// weighted together (in one `u64` per texel: the same bits for weights
    /// summing to 4096; on a host 16 % fewer instructions per bilinear
    /// frame). On 32-bit cores channel by channel, which there is cheaper
    /// (Cortex-M4: 166 against 187 insns/px).
    #[inline(always)]
    fn mean4(c: [Self; 4], w: [u32; 4]) -> Self {
        if cfg!(not(target_pointer_width = "64")) {
            let m = |f: fn(&Rgb565) -> u8| mean4_channel(c.each_ref().map(f), w);
            Rgb565::new(m(Rgb565::r), m(Rgb565::g), m(Rgb565::b))
        } else {
            Rgb565::from(RawU16::new(mean4_565_spread(
                c.map(|c| c.into_storage()),
                w,
            )))
        }
    }
}

impl Texel for Gray8 {
    #[inline(always)]
    fn rgb(self) -> [u8; 3] {
        let l = self.luma();
        [l, l, l]
    }
    #[inline(always)]
    fn mean4(c: [Self; 4], w: [u32; 4]) -> Self {
        Gray8::new(mean4_channel(c.map(|c| c.luma()), w))
    }
}

/// A borrowed, row-major `width x height` table of texels (row 0 first),
/// any size from 1x1 to [`MAX_TEXTURE_SIZE`] per axis.
///
/// ```
/// use embedded_graphics_core::pixelcolor::Gray8;
/// use fixel::{Error, material::Texture};
/// const T: [Gray8; 6] = [Gray8::new(0); 6];
/// assert!(Texture::new(&T, 3, 2).is_ok());
/// assert_eq!(Texture::new(&T, 4, 2).unwrap_err(), Error::SliceTooShort { len: 6, needed: 8 });
/// assert_eq!(Texture::new(&T, 0, 2).unwrap_err(), Error::ZeroSize);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Texture<'a, C> {
    pub(super) texels: &'a [C],
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) fallback: C,
}

/// Checks a table size; `Ok(width * ... )` texels needed.
pub(crate) fn check_size(dims: &[usize], max: usize, len: usize) -> Result<usize, Error> {
    if dims.contains(&0) {
        return Err(Error::ZeroSize);
    }
    if dims.iter().any(|&d| d > max) {
        return Err(Error::TooLarge { max });
    }
    // Checked: 4096^3 texels do not fit a 32-bit usize, and a wrapped
    // product would accept a slice far too short.
    let needed = dims
        .iter()
        .try_fold(1usize, |n, &d| n.checked_mul(d))
        .ok_or(Error::SliceTooShort {
            len,
            needed: usize::MAX,
        })?;
    if len < needed {
        return Err(Error::SliceTooShort { len, needed });
    }
    Ok(needed)
}

impl<'a, C: Copy> Texture<'a, C> {
    /// A `width x height` table of the first `width * height` texels of `texels`.
    ///
    /// Fails with [`Error::ZeroSize`], [`Error::TooLarge`] or
    /// [`Error::SliceTooShort`].
    pub fn new(texels: &'a [C], width: usize, height: usize) -> Result<Self, Error> {
        check_size(&[width, height], MAX_TEXTURE_SIZE, texels.len())?;
        let fallback = *texels.first().ok_or(Error::ZeroSize)?;
        Ok(Texture {
            texels,
            width: width as u32,
            height: height as u32,
            fallback,
        })
    }

    /// Width in texels.
    pub fn width(&self) -> usize {
        self.width as usize
    }

    /// Height in texels.
    pub fn height(&self) -> usize {
        self.height as usize
    }

    /// True if both sizes are powers of two (wraps use masks).
    pub fn is_pow2(&self) -> bool {
        self.width.is_power_of_two() && self.height.is_power_of_two()
    }

    /// Texel `(x, y)`, or `None` outside the table.
    pub fn texel(&self, x: usize, y: usize) -> Option<C> {
        if x >= self.width() || y >= self.height() {
            return None;
        }
        self.texels.get(y * self.width() + x).copied()
    }

    /// Texel at table index `i` (row-major), the fallback texel past the end.
    #[inline(always)]
    pub(super) fn at_index(&self, i: usize) -> C {
        self.texels.get(i).copied().unwrap_or(self.fallback)
    }
}

/// An 8.8 channel rounded to 8 bits.
#[inline(always)]
pub(crate) fn round8(c: u32) -> u8 {
    ((c + (1 << (FILTERED_FRAC_BITS - 1))) >> FILTERED_FRAC_BITS).min(255) as u8
}

/// Three 8.8 channels as a rounded `Rgb888`.
#[inline(always)]
pub(crate) fn rgb888(c: [u32; 3]) -> Rgb888 {
    Rgb888::new(round8(c[0]), round8(c[1]), round8(c[2]))
}

#[cfg(test)]
#[path = "texture_tests.rs"]
mod tests;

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
//! [`TexelCoord`] (20.12). [`Shader::triangle`] reduces them by a common
//! period of the wrap (1 for repeat, 2 for mirror, in `u`) computed exactly
//! in integers, so repeat stays exact for any `|u| < 2^31`; a triangle may
//! then span `2^19` texels per axis (values past that saturate).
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

use core::marker::PhantomData;

use embedded_graphics_core::pixelcolor::{Gray8, GrayColor, PixelColor, Rgb565, Rgb888, RgbColor};
use fixed::types::I20F12;

use crate::formats::{DEPTH_FINE_BITS, DepthFine, Step};
use crate::{Corner, Error, Shader};

/// A texel-space coordinate (`s = u W`): 20 integer bits (the texel index),
/// 12 fractional bits (the filter weight). The format of the texture varyings.
pub type TexelCoord = I20F12;

/// Fractional bits of [`TexelCoord`] and of filter weights.
pub const TEXEL_FRAC_BITS: u32 = 12;
const ONE: u32 = 1 << TEXEL_FRAC_BITS;
const FRAC_MASK: i32 = ONE as i32 - 1;
const HALF_TEXEL: i64 = 1 << (TEXEL_FRAC_BITS - 1);

/// A filter weight: `0..=4096` for `0..=1` (12 fractional bits).
pub type FilterWeight = u32;

/// Fractional bits of a filtered channel before rounding (8.8, `0..=65280`).
pub const FILTERED_FRAC_BITS: u32 = 8;

/// Largest width or height of a [`Texture`].
pub const MAX_TEXTURE_SIZE: usize = 1 << 14;

/// A texel format that can be filtered: its 8-bit channels (conventions §5:
/// Rgb565 widened by embedded-graphics' `Rgb888::from`, Gray8 as `(l, l, l)`).
pub trait Texel: PixelColor {
    /// The texel as 8-bit red, green, blue.
    fn rgb(self) -> [u8; 3];
}

impl Texel for Rgb888 {
    #[inline(always)]
    fn rgb(self) -> [u8; 3] {
        [self.r(), self.g(), self.b()]
    }
}

impl Texel for Rgb565 {
    #[inline(always)]
    fn rgb(self) -> [u8; 3] {
        Rgb888::from(self).rgb()
    }
}

impl Texel for Gray8 {
    #[inline(always)]
    fn rgb(self) -> [u8; 3] {
        let l = self.luma();
        [l, l, l]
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
    texels: &'a [C],
    width: u32,
    height: u32,
    fallback: C,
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
    fn at_index(&self, i: usize) -> C {
        self.texels.get(i).copied().unwrap_or(self.fallback)
    }
}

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

/// Where the bilinear and Hermite filters put their samples (conventions §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Origin {
    /// Samples at texel centres, `s' = s - 1/2` (Direct3D, OpenGL). The
    /// default. A texel then shows its own colour at its centre.
    #[default]
    Centre,
    /// Samples at texel corners, `s' = s` (the notes' formula as written):
    /// the same image shifted by half a texel up and left.
    Corner,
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
        let min = q[0].min(q[1]).min(q[2]);
        let k = match self.wrap.period_log2() {
            Some(p) => (min >> (32 + p)) << (32 + p),
            None => 0,
        };
        let n = i64::from(self.n);
        q.map(|x| {
            let s = x.saturating_sub(k).saturating_mul(n) >> (32 - TEXEL_FRAC_BITS);
            s.saturating_sub(shift)
                .clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32
        })
    }
}

/// A coordinate in table units as 32.32 fixed point, rounded down (exact
/// for `|x| < 2^31`; saturates past that, NaN is 0).
#[inline(never)]
pub(crate) fn to_q32(x: f32) -> i64 {
    crate::fmath::floor_fixed(x, 32)
}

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

impl Filter for Hermite {
    const INTERPOLATES: bool = true;
    /// `3f^2 - 2f^3`, rounded: `f^2` in 0.18 times `3 - 2f` in 2.12 fits `u32`.
    #[inline(always)]
    fn weight(f: FilterWeight) -> FilterWeight {
        let f = f.min(ONE);
        let f2 = (f * f) >> 6; // 0.18
        (f2 * (3 * ONE - 2 * f) + (1 << 17)) >> 18
    }
}

/// `a (1 - w) + b w` with `w` in 0..=4096: the result has 12 more fractional bits.
#[inline(always)]
pub(crate) fn lerp(a: u32, b: u32, w: FilterWeight) -> u32 {
    a * (ONE - w) + b * w
}

/// A texture with a wrap per axis and a sample origin: everything a filter
/// needs to turn texel-space coordinates into a colour.
///
/// ```
/// use embedded_graphics_core::pixelcolor::{Gray8, Rgb888};
/// use fixel::material::{Hermite, Nearest, Origin, Sampler, Texture, Wrap};
/// const T: [Gray8; 3] = [Gray8::new(0), Gray8::new(30), Gray8::new(90)];
/// let s = Sampler::new(Texture::new(&T, 3, 1).unwrap()).wrap(Wrap::Clamp, Wrap::Repeat);
/// assert_eq!(s.sample::<Nearest>([0.5, 0.0]), Rgb888::new(30, 30, 30));
/// // Hermite at a texel centre is that texel.
/// assert_eq!(s.sample::<Hermite>([2.5 / 3.0, 0.5]), Rgb888::new(90, 90, 90));
/// // With the corner origin, samples sit at texel corners.
/// let c = s.origin(Origin::Corner);
/// assert_eq!(c.sample::<Hermite>([2.0 / 3.0, 0.5]), Rgb888::new(90, 90, 90));
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Sampler<'a, C> {
    texture: Texture<'a, C>,
    u: Axis,
    v: Axis,
    origin: Origin,
    /// Power-of-two table with repeat on both axes: `(log2 width, log2 height)`.
    /// Decided when the sampler is made; the per-pixel code then masks and
    /// shifts instead of dispatching on the wrap mode.
    pow2_repeat: Option<(u32, u32)>,
}

impl<'a, C: Texel> Sampler<'a, C> {
    /// `texture` with repeat on both axes and the centre origin.
    pub fn new(texture: Texture<'a, C>) -> Self {
        Sampler {
            texture,
            u: Axis::new(texture.width, Wrap::Repeat),
            v: Axis::new(texture.height, Wrap::Repeat),
            origin: Origin::Centre,
            pow2_repeat: None,
        }
        .wrap(Wrap::Repeat, Wrap::Repeat)
    }

    /// The same with wraps `u` (horizontal) and `v` (vertical).
    pub fn wrap(self, u: Wrap, v: Wrap) -> Self {
        let t = self.texture;
        let pow2_repeat = (u == Wrap::Repeat && v == Wrap::Repeat && t.is_pow2())
            .then(|| (t.width.trailing_zeros(), t.height.trailing_zeros()));
        Sampler {
            u: Axis::new(t.width, u),
            v: Axis::new(t.height, v),
            pow2_repeat,
            ..self
        }
    }

    /// Table index of texel `(i, j)` (any integers), wrapped.
    #[inline(always)]
    fn index(&self, i: i32, j: i32) -> usize {
        match self.pow2_repeat {
            Some((lw, lh)) => {
                let x = i as u32 & ((1 << lw) - 1);
                let y = j as u32 & ((1 << lh) - 1);
                ((y << lw) | x) as usize
            }
            None => self.v.wrap(j) as usize * self.texture.width as usize + self.u.wrap(i) as usize,
        }
    }

    /// The same with sample origin `origin` (bilinear and Hermite only).
    pub fn origin(self, origin: Origin) -> Self {
        Sampler { origin, ..self }
    }

    /// The texture.
    pub fn texture(&self) -> Texture<'a, C> {
        self.texture
    }

    /// Offset subtracted from texel coordinates before filter `F` (2^-12 texel).
    #[inline(always)]
    fn shift<F: Filter>(&self) -> i64 {
        if F::INTERPOLATES && self.origin == Origin::Centre {
            HALF_TEXEL
        } else {
            0
        }
    }

    /// The varyings `(s', t')` of three corners' uv for filter `F`, in
    /// [`TexelCoord`] bits, origin shift included.
    pub fn varyings<F: Filter>(&self, uv: [[f32; 2]; 3]) -> [[i32; 2]; 3] {
        let sh = self.shift::<F>();
        let s = self.u.varyings(uv.map(|c| to_q32(c[0])), sh);
        let t = self.v.varyings(uv.map(|c| to_q32(c[1])), sh);
        [[s[0], t[0]], [s[1], t[1]], [s[2], t[2]]]
    }

    /// Varyings from texel-space coordinates already in [`TexelCoord`] bits
    /// (the sphere map computes them per pixel): the origin shift only.
    #[inline(always)]
    pub(crate) fn shift_coords<F: Filter>(&self, s: i32, t: i32) -> (i32, i32) {
        let sh = self.shift::<F>() as i32;
        (s.wrapping_sub(sh), t.wrapping_sub(sh))
    }

    /// The texel under `(s, t)` (nearest, no origin shift).
    #[inline(always)]
    pub fn nearest(&self, s: TexelCoord, t: TexelCoord) -> C {
        let (s, t) = (s.to_bits(), t.to_bits());
        self.texture
            .at_index(self.index(s >> TEXEL_FRAC_BITS, t >> TEXEL_FRAC_BITS))
    }

    /// Filter `F` at varyings `(s', t')`: 8.8 channels (`0..=65280`).
    #[inline(always)]
    pub fn filter<F: Filter>(&self, s: TexelCoord, t: TexelCoord) -> [u32; 3] {
        if !F::INTERPOLATES {
            return self
                .nearest(s, t)
                .rgb()
                .map(|c| u32::from(c) << FILTERED_FRAC_BITS);
        }
        let (s, t) = (s.to_bits(), t.to_bits());
        let (i, j) = (s >> TEXEL_FRAC_BITS, t >> TEXEL_FRAC_BITS);
        let fw = F::weight((s & FRAC_MASK) as u32);
        let gw = F::weight((t & FRAC_MASK) as u32);
        let tex = &self.texture;
        let (c00, c10, c01, c11) = match self.pow2_repeat {
            Some((lw, lh)) => {
                let (mw, mh) = ((1u32 << lw) - 1, (1u32 << lh) - 1);
                let (y0, y1) = ((j as u32 & mh) << lw, ((j + 1) as u32 & mh) << lw);
                let (x0, x1) = (i as u32 & mw, (i + 1) as u32 & mw);
                // The table is 2^(lw + lh) texels: indices masked with its
                // last one (a no-op) are in bounds, with no check per texel.
                let n = 1usize << (lw + lh);
                match tex.texels.get(..n) {
                    Some(table) => {
                        let at = |i: u32| {
                            let i = i as usize & (n - 1);
                            table.get(i).copied().unwrap_or(tex.fallback).rgb()
                        };
                        (at(y0 + x0), at(y0 + x1), at(y1 + x0), at(y1 + x1))
                    }
                    None => {
                        let at = |i: u32| tex.at_index(i as usize).rgb();
                        (at(y0 + x0), at(y0 + x1), at(y1 + x0), at(y1 + x1))
                    }
                }
            }
            None => {
                // The four indices: rows y0, y1 and columns x0, x1, wrapped once each.
                let w = self.texture.width;
                let (x0, x1) = (self.u.wrap(i), self.u.wrap(i + 1));
                let (y0, y1) = (self.v.wrap(j) * w, self.v.wrap(j + 1) * w);
                let at = |i: u32| tex.at_index(i as usize).rgb();
                (at(y0 + x0), at(y0 + x1), at(y1 + x0), at(y1 + x1))
            }
        };
        core::array::from_fn(|k| {
            let top = lerp(c00[k].into(), c10[k].into(), fw);
            let bottom = lerp(c01[k].into(), c11[k].into(), fw);
            (lerp(top, bottom, gw) + (1 << 15)) >> 16
        })
    }

    /// Filter `F` at texture coordinates `uv`, through the same varyings
    /// path as the shaders (handy for tests and previews).
    pub fn sample<F: Filter>(&self, uv: [f32; 2]) -> Rgb888 {
        let v = self.varyings::<F>([uv; 3])[0];
        rgb888(self.filter::<F>(TexelCoord::from_bits(v[0]), TexelCoord::from_bits(v[1])))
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

/// A filtered texture at the interpolated uv, in any output colour `O`.
/// Varyings: `[s', t']` in [`TexelCoord`].
///
/// Made with [`Textured::nearest`], [`Textured::bilinear`] or
/// [`Textured::hermite`], which fix the filter and leave the output colour
/// to be inferred from where the shader is used: drawn into a
/// `Framebuffer<Rgb565>`, it writes Rgb565, with no type to spell out.
///
/// ```
/// use fixel::pixelcolor::{Rgb565, RgbColor};
/// use fixel::material::{Texture, Textured};
/// use fixel::{Corner, Shader};
/// const T: [Rgb565; 1] = [Rgb565::CYAN];
/// let shader = Textured::hermite(Texture::new(&T, 1, 1).unwrap().into());
/// let c = Corner { position: [0.0; 3], uv: [0.3, 0.7], color: [255; 3] };
/// let v = shader.triangle(&[c; 3]);
/// let out: Rgb565 = shader.shade(&v[0]);
/// assert_eq!(out, Rgb565::CYAN);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Textured<'a, C, F = Bilinear, O = Rgb888> {
    sampler: Sampler<'a, C>,
    _m: PhantomData<(F, O)>,
}

impl<'a, C: Texel, F: Filter, O> Textured<'a, C, F, O> {
    /// The shader with filter `F` and output colour `O` (as the type says;
    /// see [`Textured::bilinear`] and its siblings to have them inferred).
    pub fn new(sampler: Sampler<'a, C>) -> Self {
        Textured {
            sampler,
            _m: PhantomData,
        }
    }
}

impl<'a, C: Texel, O> Textured<'a, C, Nearest, O> {
    /// The shader with the [`Nearest`] filter; the output colour `O` is
    /// inferred from where the shader is used (the framebuffer it draws
    /// into). For the texel itself with no conversion, [`Unfiltered`] is
    /// faster.
    ///
    /// ```
    /// use fixel::pixelcolor::{Gray8, GrayColor, Rgb888};
    /// use fixel::material::{Texture, Textured};
    /// use fixel::{Corner, Shader};
    /// const T: [Rgb888; 2] = [Rgb888::new(0, 0, 0), Rgb888::new(200, 200, 200)];
    /// let shader = Textured::nearest(Texture::new(&T, 2, 1).unwrap().into());
    /// let c = Corner { position: [0.0; 3], uv: [0.75, 0.0], color: [255; 3] };
    /// let out: Gray8 = shader.shade(&shader.triangle(&[c; 3])[0]);
    /// assert_eq!(out.luma(), 200);
    /// ```
    pub fn nearest(sampler: Sampler<'a, C>) -> Self {
        Textured::new(sampler)
    }
}

impl<'a, C: Texel, O> Textured<'a, C, Bilinear, O> {
    /// The shader with the [`Bilinear`] filter; the output colour `O` is
    /// inferred from where the shader is used (the framebuffer it draws
    /// into).
    ///
    /// ```
    /// use fixel::pixelcolor::{Rgb565, RgbColor};
    /// use fixel::material::{Texture, Textured};
    /// use fixel::{Camera, DrawOptions, Framebuffer, MeshBuf, draw};
    ///
    /// # fn main() -> Result<(), fixel::Error> {
    /// static TEXELS: [Rgb565; 4] = [Rgb565::RED, Rgb565::GREEN, Rgb565::BLUE, Rgb565::WHITE];
    /// let shader = Textured::bilinear(Texture::new(&TEXELS, 2, 2)?.into());
    /// let cube = MeshBuf::<24, 12>::cube()?;
    /// let camera = Camera::look_at_perspective(
    ///     [2.0, 2.0, 4.0], [0.0; 3], [0.0, 1.0, 0.0], 60.0, 1.0, 0.5, 50.0,
    /// )?;
    /// let mut pixels = [Rgb565::BLACK; 64 * 64];
    /// let mut fb = Framebuffer::new(&mut pixels, 64, 64, 64)?;
    /// // The shader writes Rgb565 because `fb` holds Rgb565.
    /// let stats = draw(&mut fb, &cube.mesh()?, &camera.view_projection(), &shader, &DrawOptions::default());
    /// assert!(stats.pixels > 500);
    /// # Ok(())
    /// # }
    /// ```
    pub fn bilinear(sampler: Sampler<'a, C>) -> Self {
        Textured::new(sampler)
    }
}

impl<'a, C: Texel, O> Textured<'a, C, Hermite, O> {
    /// The shader with the [`Hermite`] filter; the output colour `O` is
    /// inferred from where the shader is used (the framebuffer it draws
    /// into). See [`Textured`] for an example.
    pub fn hermite(sampler: Sampler<'a, C>) -> Self {
        Textured::new(sampler)
    }
}

impl<'a, C: Texel> From<Texture<'a, C>> for Sampler<'a, C> {
    fn from(t: Texture<'a, C>) -> Self {
        Sampler::new(t)
    }
}

impl<C: Texel, F: Filter, O: PixelColor + From<Rgb888>> Shader<2> for Textured<'_, C, F, O> {
    type Color = O;
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; 2]; 3] {
        self.sampler.varyings::<F>(corners.each_ref().map(|c| c.uv))
    }
    #[inline(always)]
    fn shade(&self, v: &[i32; 2]) -> O {
        let [s, t] = v.map(TexelCoord::from_bits);
        O::from(rgb888(self.sampler.filter::<F>(s, t)))
    }
}

/// The nearest texel itself, written without conversion (output colour =
/// texel type): the fastest texture shader. Varyings: `[s, t]` in [`TexelCoord`].
///
/// ```
/// use embedded_graphics_core::pixelcolor::Gray8;
/// use fixel::material::{Texture, Unfiltered};
/// use fixel::{Corner, Shader};
/// const T: [Gray8; 2] = [Gray8::new(10), Gray8::new(20)];
/// let shader = Unfiltered::new(Texture::new(&T, 2, 1).unwrap().into());
/// let c = Corner { position: [0.0; 3], uv: [-0.25, 0.0], color: [255; 3] };
/// assert_eq!(shader.shade(&shader.triangle(&[c; 3])[0]), Gray8::new(20));
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Unfiltered<'a, C> {
    sampler: Sampler<'a, C>,
}

impl<'a, C: Texel> Unfiltered<'a, C> {
    /// The shader.
    pub fn new(sampler: Sampler<'a, C>) -> Self {
        Unfiltered { sampler }
    }
}

impl<C: Texel> Shader<2> for Unfiltered<'_, C> {
    type Color = C;
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; 2]; 3] {
        self.sampler
            .varyings::<Nearest>(corners.each_ref().map(|c| c.uv))
    }
    #[inline(always)]
    fn shade(&self, v: &[i32; 2]) -> C {
        self.sampler
            .nearest(TexelCoord::from_bits(v[0]), TexelCoord::from_bits(v[1]))
    }

    /// Power-of-two tables with repeat: the texel address steps in 16.16
    /// texels, wrapping (exact modulo 2^16 texels, a multiple of the
    /// period), masked per pixel; the step keeps 16 of the 32.32 step's
    /// fraction bits, so over 32 pixels the sample point moves less than
    /// 2^-11 texel from the provided loop's. Other tables use that loop.
    #[inline(always)]
    fn shade_span<const DEPTH: bool>(
        &self,
        pixels: &mut [C],
        depth: &mut [u16],
        var: [i32; 2],
        step: [Step; 2],
        z: DepthFine,
        dz: i32,
    ) {
        let t = &self.sampler.texture;
        let (Some((lw, lh)), Some(table)) = (
            self.sampler.pow2_repeat,
            t.texels.get(..(t.width as usize) * (t.height as usize)),
        ) else {
            return nearest_span_general::<C, DEPTH>(self, pixels, depth, var, step, z, dz);
        };
        // The table has 2^(lw + lh) texels, so the row and column masks
        // together are `last`: masking with it again costs one `and` and
        // lets the compiler drop the bounds check.
        let Some(last) = table.len().checked_sub(1) else {
            return nearest_span_general::<C, DEPTH>(self, pixels, depth, var, step, z, dz);
        };
        let mw = (1u32 << lw) - 1;
        let _ = lh;
        // 20.12 -> 16.16 (wrapping), half a 2^-12 unit up as the provided loop rounds.
        let texel_frac = 16 - TEXEL_FRAC_BITS;
        let start = |v: i32| ((v as u32) << texel_frac).wrapping_add(1 << (texel_frac - 1));
        let (mut u, mut v) = (start(var[0]), start(var[1]));
        let (du, dv) = ((step[0] >> 28) as u32, (step[1] >> 28) as u32);
        let fallback = t.fallback;
        let texel = |u: u32, v: u32| {
            let i = (((v >> 16) << lw) | ((u >> 16) & mw)) as usize & last;
            table.get(i).copied().unwrap_or(fallback)
        };
        if DEPTH {
            let mut z = z;
            for (p, d) in pixels.iter_mut().zip(depth.iter_mut()) {
                let zz = (z >> DEPTH_FINE_BITS) as u16;
                if zz < *d {
                    *d = zz;
                    *p = texel(u, v);
                }
                u = u.wrapping_add(du);
                v = v.wrapping_add(dv);
                z = z.wrapping_add(dz as u32);
            }
        } else {
            for p in pixels.iter_mut() {
                *p = texel(u, v);
                u = u.wrapping_add(du);
                v = v.wrapping_add(dv);
            }
        }
    }
}

/// The provided span loop of [`Shader::shade_span`] for [`Unfiltered`]
/// (tables that are not power-of-two repeats), out of line so that it does
/// not crowd the fast loop's registers.
#[inline(never)]
fn nearest_span_general<C: Texel, const DEPTH: bool>(
    shader: &Unfiltered<'_, C>,
    pixels: &mut [C],
    depth: &mut [u16],
    var: [i32; 2],
    step: [Step; 2],
    z: DepthFine,
    dz: i32,
) {
    crate::shader::shade_span_each::<_, 2, DEPTH>(shader, pixels, depth, var, step, z, dz);
}

/// Fractional bits of a modulation varying: 255 (full) is `1 << 15`.
pub const MODULATION_FRAC_BITS: u32 = 15;

/// A per-vertex colour channel as a modulation varying: `round(c / 255 * 2^15)`.
#[inline]
pub(crate) fn modulation_varying(c: u8) -> i32 {
    ((u32::from(c) << MODULATION_FRAC_BITS) + 127) as i32 / 255
}

/// `round(tex * k)` per channel, `tex` 8.8 (the filtered colour before
/// rounding), `k` in 1.15 (clamped to 0..=1): one rounding (conventions §5).
#[inline(always)]
pub(crate) fn modulate(tex: [u32; 3], k: [i32; 3]) -> Rgb888 {
    let m = |c: u32, k: i32| {
        let k = k.clamp(0, 1 << MODULATION_FRAC_BITS) as u32;
        let shift = FILTERED_FRAC_BITS + MODULATION_FRAC_BITS;
        // c <= 255 * 256, k <= 2^15: the product fits in u32.
        ((c * k + (1 << (shift - 1))) >> shift).min(255) as u8
    };
    Rgb888::new(m(tex[0], k[0]), m(tex[1], k[1]), m(tex[2], k[2]))
}

/// A filtered texture times the interpolated per-vertex colour or
/// irradiance `k` (conventions §5: `round(tex * k / 255)` per channel, `tex`
/// the filtered colour before rounding).
/// Varyings: `[s', t', kr, kg, kb]`, `s', t'` in [`TexelCoord`], `k` with
/// [`MODULATION_FRAC_BITS`] (255 is 1.0).
///
/// ```
/// use embedded_graphics_core::pixelcolor::{Rgb888, RgbColor};
/// use fixel::material::{Modulated, Nearest, Texture};
/// use fixel::{Corner, Shader};
/// const T: [Rgb888; 1] = [Rgb888::new(200, 100, 50)];
/// let shader = Modulated::<_, Nearest, Rgb888>::new(Texture::new(&T, 1, 1).unwrap().into());
/// let c = Corner { position: [0.0; 3], uv: [0.0; 2], color: [255, 128, 0] };
/// assert_eq!(shader.shade(&shader.triangle(&[c; 3])[0]), Rgb888::new(200, 50, 0));
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Modulated<'a, C, F = Bilinear, O = Rgb888> {
    sampler: Sampler<'a, C>,
    _m: PhantomData<(F, O)>,
}

impl<'a, C: Texel, F: Filter, O> Modulated<'a, C, F, O> {
    /// The shader.
    pub fn new(sampler: Sampler<'a, C>) -> Self {
        Modulated {
            sampler,
            _m: PhantomData,
        }
    }
}

impl<C: Texel, F: Filter, O: PixelColor + From<Rgb888>> Shader<5> for Modulated<'_, C, F, O> {
    type Color = O;
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; 5]; 3] {
        let st = self.sampler.varyings::<F>(corners.each_ref().map(|c| c.uv));
        core::array::from_fn(|i| {
            let k = corners[i].color.map(modulation_varying);
            [st[i][0], st[i][1], k[0], k[1], k[2]]
        })
    }
    #[inline(always)]
    fn shade(&self, v: &[i32; 5]) -> O {
        let tex = self
            .sampler
            .filter::<F>(TexelCoord::from_bits(v[0]), TexelCoord::from_bits(v[1]));
        O::from(modulate(tex, [v[2], v[3], v[4]]))
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec::Vec;

    /// xorshift32: deterministic test data.
    pub(crate) struct Rng(pub u32);
    impl Rng {
        pub fn next(&mut self) -> u32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 17;
            self.0 ^= self.0 << 5;
            self.0
        }
        pub fn unit(&mut self) -> f64 {
            self.next() as f64 / 4_294_967_296.0
        }
    }

    fn random_texels(n: usize, seed: u32) -> Vec<Rgb888> {
        let mut r = Rng(seed);
        (0..n)
            .map(|_| {
                let x = r.next();
                Rgb888::new(x as u8, (x >> 8) as u8, (x >> 16) as u8)
            })
            .collect()
    }

    fn corner(uv: [f32; 2]) -> Corner {
        Corner {
            position: [0.0; 3],
            uv,
            color: [255; 3],
        }
    }

    /// Conventions §5 wrap, on an integer index.
    fn wrap_ref(i: i64, n: i64, w: Wrap) -> i64 {
        match w {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Clamp => i.clamp(0, n - 1),
            Wrap::Mirror => {
                let m = i.rem_euclid(2 * n);
                if m >= n { 2 * n - 1 - m } else { m }
            }
        }
    }

    /// Conventions §5 in f64: filter at (u, v); `hermite` picks the weights.
    fn filter_ref(
        t: &[Rgb888],
        n: [i64; 2],
        wr: [Wrap; 2],
        uv: [f64; 2],
        hermite: bool,
        centre: bool,
    ) -> [f64; 3] {
        let sh = if centre { 0.5 } else { 0.0 };
        let s = uv[0] * n[0] as f64 - sh;
        let tt = uv[1] * n[1] as f64 - sh;
        let (i, j) = (s.floor(), tt.floor());
        let (mut f, mut g) = (s - i, tt - j);
        if hermite {
            f = 3.0 * f * f - 2.0 * f * f * f;
            g = 3.0 * g * g - 2.0 * g * g * g;
        }
        let at = |di: i64, dj: i64| {
            let x = wrap_ref(i as i64 + di, n[0], wr[0]);
            let y = wrap_ref(j as i64 + dj, n[1], wr[1]);
            t[(y * n[0] + x) as usize].rgb().map(f64::from)
        };
        let (c00, c10, c01, c11) = (at(0, 0), at(1, 0), at(0, 1), at(1, 1));
        core::array::from_fn(|k| {
            (1.0 - f) * (1.0 - g) * c00[k]
                + f * (1.0 - g) * c10[k]
                + (1.0 - f) * g * c01[k]
                + f * g * c11[k]
        })
    }

    #[test]
    fn wraps_match_reference() {
        for n in [1u32, 2, 3, 5, 8, 100, 256, 1000, 4096, 16384] {
            for w in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
                let a = Axis::new(n, w);
                let mut r = Rng(n + 7);
                let check = |i: i32| {
                    assert_eq!(
                        i64::from(a.wrap(i)),
                        wrap_ref(i.into(), n.into(), w),
                        "n {n} {w:?} i {i}"
                    );
                };
                for i in -70000..70000 {
                    check(i);
                }
                for _ in 0..20000 {
                    check((r.next() as i32) >> 12);
                }
                check(-(1 << 20));
                check((1 << 20) - 1);
            }
        }
    }

    #[test]
    fn size_errors() {
        let t = [Gray8::new(1); 12];
        assert_eq!(Texture::new(&t, 0, 1).unwrap_err(), Error::ZeroSize);
        assert_eq!(Texture::new(&t, 1, 0).unwrap_err(), Error::ZeroSize);
        assert_eq!(
            Texture::new(&t, 4, 4).unwrap_err(),
            Error::SliceTooShort {
                len: 12,
                needed: 16
            }
        );
        assert_eq!(
            Texture::new(&t, MAX_TEXTURE_SIZE + 1, 1).unwrap_err(),
            Error::TooLarge {
                max: MAX_TEXTURE_SIZE
            }
        );
        assert!(Texture::new(&t, 3, 4).is_ok());
        assert!(Texture::<Gray8>::new(&[], 1, 1).is_err());
        assert!(Texture::new(&t, 3, 4).unwrap().texel(3, 0).is_none());
    }

    #[test]
    fn nearest_is_one_texel() {
        // Every texel distinct: the result is exactly the texel named by the
        // reference index, for every wrap, at many positions incl. |u| ~ 2^15.
        for (w, h) in [(8usize, 4usize), (5, 3), (1, 1), (7, 16)] {
            let tex = random_texels(w * h, 99);
            let t: Vec<Rgb888> = (0..w * h)
                .map(|i| Rgb888::new(i as u8, (i >> 8) as u8, 7))
                .collect();
            let _ = tex;
            for wr in [
                [Wrap::Repeat, Wrap::Mirror],
                [Wrap::Clamp, Wrap::Repeat],
                [Wrap::Mirror, Wrap::Clamp],
            ] {
                let s = Sampler::new(Texture::new(&t, w, h).unwrap()).wrap(wr[0], wr[1]);
                let shader = Unfiltered::new(s);
                let mut r = Rng(5);
                for k in 0..4000 {
                    let scale = if k % 2 == 0 { 4.0 } else { 65536.0 };
                    let uv = [
                        ((r.unit() - 0.5) * scale) as f32,
                        ((r.unit() - 0.5) * scale) as f32,
                    ];
                    let v = shader.triangle(&[corner(uv); 3]);
                    let got = shader.shade(&v[0]);
                    let x = wrap_ref((uv[0] as f64 * w as f64).floor() as i64, w as i64, wr[0]);
                    let y = wrap_ref((uv[1] as f64 * h as f64).floor() as i64, h as i64, wr[1]);
                    assert_eq!(got, t[(y * w as i64 + x) as usize], "uv {uv:?}");
                    let f = Textured::<_, Nearest, Rgb888>::new(s);
                    assert_eq!(f.shade(&f.triangle(&[corner(uv); 3])[0]), got);
                }
            }
        }
    }

    fn accuracy<F: Filter>(hermite: bool) -> f64 {
        let mut worst: f64 = 0.0;
        for (w, h, seed) in [
            (16usize, 8usize, 1u32),
            (5, 7, 2),
            (64, 64, 3),
            (3, 1, 4),
            (1000, 3, 5),
        ] {
            let t = random_texels(w * h, seed);
            for wr in [
                [Wrap::Repeat, Wrap::Repeat],
                [Wrap::Clamp, Wrap::Mirror],
                [Wrap::Mirror, Wrap::Repeat],
            ] {
                for origin in [Origin::Centre, Origin::Corner] {
                    let s = Sampler::new(Texture::new(&t, w, h).unwrap())
                        .wrap(wr[0], wr[1])
                        .origin(origin);
                    let shader = Textured::<_, F, Rgb888>::new(s);
                    let mut r = Rng(seed * 31 + 1);
                    for k in 0..3000 {
                        let scale = if k % 3 == 0 { 65536.0 } else { 3.0 };
                        let uv = [
                            ((r.unit() - 0.5) * scale) as f32,
                            ((r.unit() - 0.5) * scale) as f32,
                        ];
                        let got = shader.shade(&shader.triangle(&[corner(uv); 3])[0]).rgb();
                        let want = filter_ref(
                            &t,
                            [w as i64, h as i64],
                            wr,
                            [uv[0] as f64, uv[1] as f64],
                            hermite,
                            origin == Origin::Centre,
                        );
                        for c in 0..3 {
                            worst = worst.max((f64::from(got[c]) - want[c]).abs());
                        }
                    }
                }
            }
        }
        worst
    }

    #[test]
    fn bilinear_within_one_lsb_of_f64() {
        let e = accuracy::<Bilinear>(false);
        std::println!("bilinear max |fixed - f64| = {e:.4} LSB");
        assert!(e <= 1.0, "{e}");
    }

    #[test]
    fn hermite_within_one_lsb_of_f64() {
        let e = accuracy::<Hermite>(true);
        std::println!("hermite max |fixed - f64| = {e:.4} LSB");
        assert!(e <= 1.0, "{e}");
    }

    fn within_used_texels<F: Filter>() {
        let (w, h) = (7usize, 5usize);
        let t = random_texels(w * h, 77);
        let s = Sampler::new(Texture::new(&t, w, h).unwrap()).wrap(Wrap::Mirror, Wrap::Repeat);
        let mut r = Rng(3);
        for _ in 0..20000 {
            let (sv, tv) = ((r.next() as i32) >> 8, (r.next() as i32) >> 8);
            let got =
                rgb888(s.filter::<F>(TexelCoord::from_bits(sv), TexelCoord::from_bits(tv))).rgb();
            let (i, j) = (sv >> 12, tv >> 12);
            let used = [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)]
                .map(|(x, y)| t[(s.v.wrap(y) as usize) * w + s.u.wrap(x) as usize].rgb());
            for c in 0..3 {
                let lo = used.iter().map(|u| u[c]).min().unwrap();
                let hi = used.iter().map(|u| u[c]).max().unwrap();
                assert!((lo..=hi).contains(&got[c]));
            }
        }
        // A constant texture gives that constant.
        let k = [Rgb888::new(3, 250, 129); 12];
        let s = Sampler::new(Texture::new(&k, 4, 3).unwrap());
        for _ in 0..5000 {
            let uv = [
                (r.unit() * 100.0 - 50.0) as f32,
                (r.unit() * 100.0 - 50.0) as f32,
            ];
            assert_eq!(s.sample::<F>(uv), k[0]);
        }
    }

    #[test]
    fn bilinear_within_min_max() {
        within_used_texels::<Bilinear>();
    }

    #[test]
    fn hermite_within_min_max() {
        within_used_texels::<Hermite>();
    }

    #[test]
    fn hermite_weight_shape() {
        assert_eq!(Hermite::weight(0), 0);
        assert_eq!(Hermite::weight(ONE), ONE);
        assert_eq!(Hermite::weight(ONE / 2), ONE / 2);
        let mut worst: f64 = 0.0;
        for f in 0..=ONE {
            let x = f as f64 / ONE as f64;
            let want = 3.0 * x * x - 2.0 * x * x * x;
            worst = worst.max((Hermite::weight(f) as f64 / ONE as f64 - want).abs());
            if f > 0 {
                assert!(Hermite::weight(f) >= Hermite::weight(f - 1));
            }
        }
        assert!(worst <= 1.0 / 8192.0 + 1.0 / 65536.0, "{worst}");
    }

    #[test]
    fn hermite_at_centre_and_c1() {
        let t: Vec<Gray8> = [0u8, 255, 40, 200, 90]
            .iter()
            .map(|&l| Gray8::new(l))
            .collect();
        let s = Sampler::new(Texture::new(&t, 5, 1).unwrap());
        // At every texel centre: that texel, exactly.
        for i in 0..5 {
            let uv = [(i as f32 + 0.5) / 5.0, 0.5];
            assert_eq!(s.sample::<Hermite>(uv), Rgb888::from(t[i]));
        }
        // Slopes (8.8 units per 2^-12 texel) just left and right of each
        // cell boundary (the texel centres, f = 0): Hermite's match (C1),
        // bilinear's jump by the difference of neighbouring texels.
        let value = |sv: i32, hermite: bool| {
            let (a, b) = (TexelCoord::from_bits(sv), TexelCoord::from_bits(0));
            f64::from(if hermite {
                s.filter::<Hermite>(a, b)[0]
            } else {
                s.filter::<Bilinear>(a, b)[0]
            })
        };
        let d = 64; // 1/64 texel
        for i in 0..5 {
            let b = (i as i32) << 12;
            let slope = |hermite: bool| {
                let left = (value(b, hermite) - value(b - d, hermite)) / d as f64;
                let right = (value(b + d, hermite) - value(b, hermite)) / d as f64;
                (left - right).abs()
            };
            let (h, l) = (slope(true), slope(false));
            let c = |k: usize| f64::from(t[k % 5].luma());
            let jump = ((c(i + 1) - c(i)) - (c(i) - c(i + 4))).abs() * 256.0 / 4096.0;
            assert!(h < 1.5, "hermite slope jump {h} at {i}");
            assert!(
                (l - jump).abs() < 0.5,
                "bilinear slope jump {l} at {i}, expected {jump}"
            );
            // Continuity of the value itself.
            assert!((value(b, true) - value(b - 1, true)).abs() <= 2.0);
        }
    }

    #[test]
    fn repeat_exact_at_large_u() {
        let t = random_texels(16 * 4, 11);
        let s = Sampler::new(Texture::new(&t, 16, 4).unwrap());
        let mut r = Rng(8);
        for _ in 0..2000 {
            // 8 fractional bits: f + k is exact in f32 for |k| < 2^15.
            let f = (r.unit() * 256.0).floor() as f32 / 256.0;
            let v = (r.unit() * 256.0).floor() as f32 / 256.0;
            let k = (r.next() % 65536) as f32 - 32768.0;
            for filter in 0..2 {
                let (a, b) = if filter == 0 {
                    (
                        s.sample::<Bilinear>([f, v]),
                        s.sample::<Bilinear>([f + k, v - k]),
                    )
                } else {
                    (
                        s.sample::<Hermite>([f, v]),
                        s.sample::<Hermite>([f + k, v - k]),
                    )
                };
                assert_eq!(a, b, "u {f} + {k}");
            }
        }
        // A triangle spanning several periods far from 0 matches one near 0.
        let shader = Textured::<_, Bilinear, Rgb888>::new(s);
        let near = shader.triangle(&[
            corner([0.25, 0.0]),
            corner([3.25, 1.0]),
            corner([0.25, 2.0]),
        ]);
        let far = shader.triangle(&[
            corner([32000.25, 0.0]),
            corner([32003.25, 1.0]),
            corner([32000.25, 2.0]),
        ]);
        assert_eq!(near, far);
    }

    #[test]
    fn modulation() {
        let t = random_texels(6, 21);
        let s = Sampler::new(Texture::new(&t, 3, 2).unwrap());
        let m = Modulated::<_, Bilinear, Rgb888>::new(s);
        let plain = Textured::<_, Bilinear, Rgb888>::new(s);
        let mut r = Rng(2);
        let mut worst: f64 = 0.0;
        for _ in 0..5000 {
            let uv = [r.unit() as f32 * 4.0, r.unit() as f32 * 4.0];
            let k = [r.next() as u8, r.next() as u8, r.next() as u8];
            let c = Corner {
                position: [0.0; 3],
                uv,
                color: k,
            };
            let got = m.shade(&m.triangle(&[c; 3])[0]).rgb();
            let want = filter_ref(
                &t,
                [3, 2],
                [Wrap::Repeat; 2],
                [uv[0] as f64, uv[1] as f64],
                false,
                true,
            );
            for ch in 0..3 {
                worst = worst.max((f64::from(got[ch]) - want[ch] * f64::from(k[ch]) / 255.0).abs());
            }
            // White leaves the texture unchanged.
            let w = corner(uv);
            assert_eq!(
                m.shade(&m.triangle(&[w; 3])[0]),
                plain.shade(&plain.triangle(&[w; 3])[0])
            );
        }
        std::println!("modulated bilinear max |fixed - f64| = {worst:.4} LSB");
        assert!(worst <= 1.0, "{worst}");
    }

    #[test]
    fn no_panic_on_wild_input() {
        let t = random_texels(15, 1);
        for wr in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
            let s = Sampler::new(Texture::new(&t, 5, 3).unwrap()).wrap(wr, wr);
            let shader = Textured::<_, Hermite, Rgb888>::new(s);
            for x in [
                f32::NAN,
                f32::INFINITY,
                -f32::INFINITY,
                1e30,
                -1e30,
                f32::MAX,
                0.0,
            ] {
                let v = shader.triangle(&[corner([x, -x]), corner([0.0, x]), corner([x, 1.0])]);
                for c in v {
                    let _ = shader.shade(&c);
                }
            }
            for v in [i32::MIN, i32::MAX, -1, 0] {
                let _ = shader.shade(&[v, v]);
                let _ = shader.shade(&[v, i32::MIN]);
            }
        }
    }
}

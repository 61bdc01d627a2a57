//! [`Sampler`]: a texture with a wrap per axis and a sample origin, and the
//! filters' texel fetches (conventions §5).

use embedded_graphics_core::pixelcolor::Rgb888;

use super::filter::{Filter, lerp};
use super::texture::{
    FILTERED_FRAC_BITS, FRAC_MASK, FilterWeight, HALF_TEXEL, ONE, TEXEL_FRAC_BITS, Texel,
    TexelCoord, Texture, rgb888,
};
use super::wrap::{Axis, Wrap, to_q32};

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
    pub(super) texture: Texture<'a, C>,
    pub(super) u: Axis,
    pub(super) v: Axis,
    pub(super) origin: Origin,
    /// Power-of-two table with repeat on both axes. Decided when the
    /// sampler is made; the per-pixel code then masks and shifts instead of
    /// dispatching on the wrap mode.
    pub(super) pow2_repeat: Option<Pow2<'a, C>>,
    /// For a square power-of-two repeat of 32 to 256 texels a side, its
    /// table as an array of that size: the fast paths' one test of the
    /// table kind ([`square_tables!`](super::textured)), decided here.
    pub(super) square: Square<'a, C>,
    /// The same as a number: log2 of the side (5 to 8), else 0. (For the
    /// ARMv6-M filtered span loop, whose registers LLVM allocates better
    /// from it: bilinear span16 375.9 insns/px with it, 379.0 with the
    /// array.)
    pub(super) square_log2: u32,
}

/// A square power-of-two repeat's table by its side (`2^5` to `2^8`
/// texels), or none.
#[derive(Debug, Clone, Copy)]
pub(super) enum Square<'a, C> {
    /// Not a square power-of-two repeat of those sizes.
    None,
    /// 32 x 32 texels.
    L5(&'a [C; 1 << 10]),
    /// 64 x 64.
    L6(&'a [C; 1 << 12]),
    /// 128 x 128.
    L7(&'a [C; 1 << 14]),
    /// 256 x 256.
    L8(&'a [C; 1 << 16]),
}

/// A power-of-two table with repeat on both axes, as the fast paths use it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Pow2<'a, C> {
    /// The `2^(lw + lh)` texels, exactly.
    pub(super) table: &'a [C],
    /// log2 of the width.
    pub(super) lw: u32,
    /// log2 of the height.
    pub(super) lh: u32,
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
            square: Square::None,
            square_log2: 0,
        }
        .wrap(Wrap::Repeat, Wrap::Repeat)
    }

    /// The same with wraps `u` (horizontal) and `v` (vertical).
    pub fn wrap(self, u: Wrap, v: Wrap) -> Self {
        let t = self.texture;
        let (lw, lh) = (t.width.trailing_zeros(), t.height.trailing_zeros());
        let pow2_repeat = if u == Wrap::Repeat && v == Wrap::Repeat && t.is_pow2() {
            t.texels
                .get(..(t.width as usize) * (t.height as usize))
                .map(|table| Pow2 { table, lw, lh })
        } else {
            None
        };
        let square = match pow2_repeat {
            Some(Pow2 { table, lw, lh }) if lw == lh => {
                let as_square = || -> Option<Square<'a, C>> {
                    Some(match lw {
                        5 => Square::L5(table.first_chunk()?),
                        6 => Square::L6(table.first_chunk()?),
                        7 => Square::L7(table.first_chunk()?),
                        8 => Square::L8(table.first_chunk()?),
                        _ => return None,
                    })
                };
                as_square().unwrap_or(Square::None)
            }
            _ => Square::None,
        };
        let square_log2 = match square {
            Square::None => 0,
            _ => lw,
        };
        Sampler {
            u: Axis::new(t.width, u),
            v: Axis::new(t.height, v),
            pow2_repeat,
            square,
            square_log2,
            ..self
        }
    }

    /// Table index of texel `(i, j)` (any integers), wrapped.
    #[inline(always)]
    fn index(&self, i: i32, j: i32) -> usize {
        match self.pow2_repeat {
            Some(Pow2 { lw, lh, .. }) => {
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
        let (c, fw, gw) = self.quad::<F>(s, t);
        filter_rgb(c, fw, gw)
    }

    /// Filter `F` at varyings `(s', t')` in the texel's own channel depth
    /// ([`Texel::mean4`] of the four texels with the filter's weights):
    /// a texel, within half a unit of its channels of the exact filter.
    ///
    /// ```
    /// use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
    /// use fixel::material::{Bilinear, Sampler, Texture, TexelCoord};
    /// const T: [Rgb565; 2] = [Rgb565::new(0, 0, 0), Rgb565::new(31, 63, 31)];
    /// let s = Sampler::new(Texture::new(&T, 2, 1).unwrap());
    /// // A quarter of the way from texel 0 to texel 1 (varyings are 20.12).
    /// let c = s.filter_native::<Bilinear>(TexelCoord::from_bits(1024), TexelCoord::from_bits(0));
    /// assert_eq!(c, Rgb565::new(8, 16, 8));
    /// ```
    #[inline(always)]
    pub fn filter_native<F: Filter>(&self, s: TexelCoord, t: TexelCoord) -> C {
        if !F::INTERPOLATES {
            return self.nearest(s, t);
        }
        let (c, fw, gw) = self.quad::<F>(s, t);
        C::mean4(c, bilinear_weights(fw, gw))
    }

    /// The four texels around `(s', t')` (`[c00, c10, c01, c11]`, column
    /// first) and filter `F`'s weights of the far column and row (0.12).
    #[inline(always)]
    fn quad<F: Filter>(
        &self,
        s: TexelCoord,
        t: TexelCoord,
    ) -> ([C; 4], FilterWeight, FilterWeight) {
        let (s, t) = (s.to_bits(), t.to_bits());
        let (i, j) = (s >> TEXEL_FRAC_BITS, t >> TEXEL_FRAC_BITS);
        let fw = F::weight((s & FRAC_MASK) as u32);
        let gw = F::weight((t & FRAC_MASK) as u32);
        let tex = &self.texture;
        let c = match self.pow2_repeat {
            Some(Pow2 { lw, lh, .. }) => {
                let (mw, mh) = ((1u32 << lw) - 1, (1u32 << lh) - 1);
                let (y0, y1) = ((j as u32 & mh) << lw, ((j + 1) as u32 & mh) << lw);
                let (x0, x1) = (i as u32 & mw, (i + 1) as u32 & mw);
                // The table is 2^(lw + lh) texels: indices masked with its
                // last one (a no-op) are in bounds, with no check per texel
                // (slicing it here tells the compiler its length; in a span
                // loop the slicing is hoisted).
                let n = 1usize << (lw + lh);
                match tex.texels.get(..n) {
                    Some(table) => {
                        let at = |i: u32| {
                            let i = i as usize & (n - 1);
                            table.get(i).copied().unwrap_or(tex.fallback)
                        };
                        [at(y0 + x0), at(y0 + x1), at(y1 + x0), at(y1 + x1)]
                    }
                    None => {
                        let at = |i: u32| tex.at_index(i as usize);
                        [at(y0 + x0), at(y0 + x1), at(y1 + x0), at(y1 + x1)]
                    }
                }
            }
            None => {
                // The four indices: rows y0, y1 and columns x0, x1, wrapped once each.
                let w = self.texture.width;
                let (x0, x1) = (self.u.wrap(i), self.u.wrap(i + 1));
                let (y0, y1) = (self.v.wrap(j) * w, self.v.wrap(j + 1) * w);
                let at = |i: u32| tex.at_index(i as usize);
                [at(y0 + x0), at(y0 + x1), at(y1 + x0), at(y1 + x1)]
            }
        };
        (c, fw, gw)
    }

    /// Filter `F` at texture coordinates `uv`, through the same varyings
    /// path as the shaders (handy for tests and previews).
    pub fn sample<F: Filter>(&self, uv: [f32; 2]) -> Rgb888 {
        let v = self.varyings::<F>([uv; 3])[0];
        rgb888(self.filter::<F>(TexelCoord::from_bits(v[0]), TexelCoord::from_bits(v[1])))
    }
}

impl<'a, C: Texel> From<Texture<'a, C>> for Sampler<'a, C> {
    fn from(t: Texture<'a, C>) -> Self {
        Sampler::new(t)
    }
}

/// [`Sampler::filter`]'s mean of four texels `[c00, c10, c01, c11]` with
/// the far column's and row's weights: 8.8 channels.
#[inline(always)]
pub(crate) fn filter_rgb<C: Texel>(c: [C; 4], fw: FilterWeight, gw: FilterWeight) -> [u32; 3] {
    let [c00, c10, c01, c11] = c;
    let (c00, c10, c01, c11) = (c00.rgb(), c10.rgb(), c01.rgb(), c11.rgb());
    core::array::from_fn(|k| {
        let top = lerp(c00[k].into(), c10[k].into(), fw);
        let bottom = lerp(c01[k].into(), c11[k].into(), fw);
        (lerp(top, bottom, gw) + (1 << 15)) >> 16
    })
}

/// [`Sampler::quad`] for a square power-of-two repeat of side `2^L`
/// whose texels are `table` (the texture's first `2^(2 L)`): the same four
/// texels and weights, with the masks as constants (a `table` of that
/// length known to the compiler leaves no bounds check).
#[inline(always)]
pub(crate) fn square_quad<C: Copy, F: Filter, const L: u32>(
    table: &[C],
    fallback: C,
    v: &[i32; 2],
) -> ([C; 4], FilterWeight, FilterWeight) {
    let m: u32 = (1 << L) - 1;
    let (s, t) = (v[0] as u32, v[1] as u32);
    let (i, j) = (s >> TEXEL_FRAC_BITS, t >> TEXEL_FRAC_BITS);
    let (x0, x1) = (i & m, i.wrapping_add(1) & m);
    let (y0, y1) = ((j & m) << L, (j.wrapping_add(1) & m) << L);
    let at = |i: u32| table.get(i as usize).copied().unwrap_or(fallback);
    let c = [at(y0 | x0), at(y0 | x1), at(y1 | x0), at(y1 | x1)];
    let frac = |x: u32| F::weight(x & FRAC_MASK as u32);
    (c, frac(s), frac(t))
}

/// Whether the square tables' filtered paths read a row's two texels as
/// one pair ([`square_filter`]; its span loop runs backward too): on
/// 32-bit cores, and in the unit tests, which so check that path on the
/// host. On 64-bit hosts the four masked indices, forward, which the
/// `u64` mean of Rgb565 takes better (callgrind, ten frames: bilinear
/// 16-px spans 88.3 M instructions against 102.0 M, per pixel 114.5 M
/// against 132.4 M).
pub(super) const PAIRS: bool = cfg!(any(target_pointer_width = "32", test));

/// `filter` of [`square_quad`]'s four texels and weights. Where column
/// `x0` is not the last (and [`PAIRS`]), each right neighbour is the next
/// texel, so a row's two are one sub-slice of two (`first_chunk`), read
/// from one base with no mask (on the M4 one unaligned 32-bit load); at
/// the last column, `square_quad`'s masked indices. The same texels either
/// way; `filter` is inlined at both. (M4 per-pixel bilinear 211.0 -> 195.4
/// insns/px; ARMv6-M unchanged.)
#[inline(always)]
pub(crate) fn square_filter<C: Copy, F: Filter, const L: u32, R>(
    table: &[C],
    fallback: C,
    v: &[i32; 2],
    filter: impl Fn([C; 4], FilterWeight, FilterWeight) -> R,
) -> R {
    let m: u32 = (1 << L) - 1;
    let (s, t) = (v[0] as u32, v[1] as u32);
    let (i, j) = (s >> TEXEL_FRAC_BITS, t >> TEXEL_FRAC_BITS);
    let x0 = (i & m) as usize;
    if PAIRS && x0 < m as usize {
        let (y0, y1) = (
            ((j & m) << L) as usize,
            ((j.wrapping_add(1) & m) << L) as usize,
        );
        let pair = |y: usize| {
            table
                .get(y + x0..)
                .and_then(|r| r.first_chunk::<2>())
                .copied()
                .unwrap_or([fallback; 2])
        };
        let ([a, b], [c, d]) = (pair(y0), pair(y1));
        let frac = |x: u32| F::weight(x & FRAC_MASK as u32);
        return filter([a, b, c, d], frac(s), frac(t));
    }
    let (c, fw, gw) = square_quad::<C, F, L>(table, fallback, v);
    filter(c, fw, gw)
}

/// The nearest texel of a square power-of-two repeat of side `2^L` (as
/// [`square_quad`]).
#[inline(always)]
pub(crate) fn square_nearest<C: Copy, const L: u32>(table: &[C], fallback: C, v: &[i32; 2]) -> C {
    let m: u32 = (1 << L) - 1;
    let (s, t) = (v[0] >> TEXEL_FRAC_BITS, v[1] >> TEXEL_FRAC_BITS);
    let i = (t as u32 & m) << L | (s as u32 & m);
    table.get(i as usize).copied().unwrap_or(fallback)
}

/// The four texels' weights `[w00, w10, w01, w11]` (0.12, summing to
/// 4096) from the far column's and row's weights `fw`, `gw` (0..=4096):
/// `w11 = fw gw` rounded, the others what makes each row and column sum
/// exact. None is negative (each is within half a unit of its exact
/// product).
#[inline(always)]
pub(crate) fn bilinear_weights(fw: FilterWeight, gw: FilterWeight) -> [u32; 4] {
    let w11 = (fw * gw + (ONE / 2)) >> 12;
    let (w10, w01) = (fw.wrapping_sub(w11), gw.wrapping_sub(w11));
    let w00 = ONE.wrapping_sub(fw).wrapping_sub(gw).wrapping_add(w11);
    [w00, w10, w01, w11]
}

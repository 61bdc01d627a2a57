//! The 2-D texture shaders (conventions §5): [`Textured`], [`Unfiltered`],
//! [`Filtered`] and [`Modulated`], with the span loops and the modulation.

use core::marker::PhantomData;

use embedded_graphics_core::pixelcolor::{PixelColor, Rgb888};

use super::filter::{Bilinear, Filter, Hermite, Nearest};
use super::sampler::{
    PAIRS, Pow2, Sampler, bilinear_weights, filter_rgb, square_filter, square_nearest,
};
use super::texture::{FILTERED_FRAC_BITS, TEXEL_FRAC_BITS, Texel, TexelCoord, rgb888};
use crate::formats::{DEPTH_FINE_BITS, DepthFine, MODULATION_FRAC_BITS, Step};
use crate::{Corner, ShadeBody, Shader};

/// Runs `body` with `$t` the first `2^(2 L)` texels of the table as an
/// array and `L` a constant, when the sampler `$sampler` is a square
/// power-of-two repeat with `L` (log2 of its side) one of 5 to 8: the span
/// loops' masks are then constants. By default one `match` on the
/// sampler's `square`, which holds the table as an array of its size
/// (decided when the sampler is made: no length test per span; M4 nearest
/// span16 79.2 -> 78.0 insns/px, per pixel 143.1 -> 138.4). `log2`
/// matches the side's log2 (`square_log2`) and tests `$table`'s length, as
/// the ARMv6-M filtered span loop does: with the array LLVM allocates its
/// registers worse (bilinear span16 375.9 -> 379.0). `sides $lw, $lh`
/// tests the sides instead: the filtered span loop takes it except on
/// ARMv6-M (with one test LLVM allocates that loop's registers worse on
/// the M4, 165.0 -> 168.3 insns/px, and better on ARMv6-M, 389.0 -> 381.8).
macro_rules! square_tables {
    ($sampler:expr, $table:expr, $C:ty, |$t:ident, $L:ident| $body:block) => {
        square_tables!(@kinds $sampler.square, $t, $L, $body, L5 5, L6 6, L7 7, L8 8)
    };
    (@kinds $square:expr, $t:ident, $L:ident, $body:block, $($k:ident $l:literal),*) => {
        match $square {
            $(super::sampler::Square::$k($t) => {
                const $L: u32 = $l;
                $body
            })*
            super::sampler::Square::None => {}
        }
    };
    (log2 $sampler:expr, $table:expr, $C:ty, |$t:ident, $L:ident| $body:block) => {
        square_tables!(@sizes $sampler.square_log2, $table, $C, $t, $L, $body, 5, 6, 7, 8)
    };
    (sides $lw:expr, $lh:expr, $table:expr, $C:ty, |$t:ident, $L:ident| $body:block) => {
        if $lw == $lh {
            square_tables!(@sizes $lw, $table, $C, $t, $L, $body, 5, 6, 7, 8)
        }
    };
    (@sizes $kind:expr, $table:expr, $C:ty, $t:ident, $L:ident, $body:block, $($l:literal),*) => {
        match $kind {
            $($l => {
                if let Some($t) = $table.first_chunk::<{ 1 << (2 * $l) }>() {
                    const $L: u32 = $l;
                    $body
                }
            })*
            _ => {}
        }
    };
}

/// The body of [`Shader::with_shade`] for a sampler's square power-of-two
/// repeats (not in builds for size): `body` runs with `$shade`, a closure
/// that may use `$t` (the table as an array of `2^(2 L)` texels), `$L` and
/// `$fallback`; for other tables with `shade` itself.
macro_rules! with_square_shade {
    ($self:ident, $body:ident, |$t:ident, $L:ident, $fallback:ident| $shade:expr) => {{
        if !cfg!(fixel_small) {
            let $fallback = $self.sampler.texture.fallback;
            square_tables!($self.sampler, $self.sampler.texture.texels, C, |$t, $L| {
                return $body.call($shade);
            });
        }
        $body.call(move |v: &[i32; 2]| $self.shade(v))
    }};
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

    /// The common square power-of-two repeats with their masks as
    /// constants: the same texels and weights as [`shade`](Self::shade).
    #[inline(always)]
    fn with_shade<B: ShadeBody<2, O>>(&self, body: B) -> B::Out {
        with_square_shade!(self, body, |table, L, fallback| {
            move |v: &[i32; 2]| {
                let rgb = if F::INTERPOLATES {
                    square_filter::<C, F, L, _>(table, fallback, v, filter_rgb)
                } else {
                    let c = square_nearest::<C, L>(table, fallback, v).rgb();
                    c.map(|c| u32::from(c) << FILTERED_FRAC_BITS)
                };
                O::from(rgb888(rgb))
            }
        })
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
    // (Not on ARMv6-M built for size, where the loop spills either way:
    // there the one call per span is the span stage's. At opt-level 3 the
    // direct call is cheaper there too: 178.7 -> 172.3 insns/px.)
    const SPAN_LOOP_OUT_OF_LINE: bool = cfg!(not(all(fixel_mul16, fixel_small)));
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; 2]; 3] {
        self.sampler
            .varyings::<Nearest>(corners.each_ref().map(|c| c.uv))
    }
    #[inline(always)]
    fn shade(&self, v: &[i32; 2]) -> C {
        self.sampler
            .nearest(TexelCoord::from_bits(v[0]), TexelCoord::from_bits(v[1]))
    }

    /// The common square power-of-two repeats with their masks as
    /// constants (the same texel as [`shade`](Self::shade): the table is
    /// the texture's first `2^(2 L)` texels).
    #[inline(always)]
    fn with_shade<B: ShadeBody<2, C>>(&self, body: B) -> B::Out {
        with_square_shade!(self, body, |table, L, fallback| {
            move |v: &[i32; 2]| square_nearest::<C, L>(table, fallback, v)
        })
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
        let ((u, v), (du, dv)) = texel_steps(var, step);
        // The common square sizes with their masks as constants: the texel
        // is two bit-field extracts, an `or` and a load, and the loop keeps
        // everything in registers. (ARMv6-M, with no bit-field extract,
        // takes the variant below, and so do 64-bit hosts, where it is an
        // instruction less: nearest 16-px frames 44.36 M -> 43.98 M; on the
        // M4 LLVM builds the same loop from it and the row's shifts cost
        // more, 73.4 -> 74.1 insns/px.)
        if cfg!(not(any(fixel_mul16, target_pointer_width = "64"))) {
            square_tables!(self.sampler, t.texels, C, |table, L| {
                let texel = move |u: u32, v: u32| {
                    let i = ((v >> 16) & ((1 << L) - 1)) << L | ((u >> 16) & ((1 << L) - 1));
                    table.get(i as usize).copied().unwrap_or(t.fallback)
                };
                return nearest_loop::<C, DEPTH>(texel, pixels, depth, (u, v), (du, dv), z, dz);
            });
        } else if cfg!(not(fixel_small)) {
            square_tables!(self.sampler, t.texels, C, |table, L| {
                // u and v shifted left by 16 - L (exact modulo 2^32, as they
                // step): a texel's column and row are their top L bits, two
                // shifts each and no mask (which would take a register).
                let k = 16 - L;
                let texel = move |u: u32, v: u32| {
                    let i = (v >> (32 - L)) << L | (u >> (32 - L));
                    table.get(i as usize).copied().unwrap_or(t.fallback)
                };
                let (uv, duv) = ((u << k, v << k), (du << k, dv << k));
                return nearest_loop::<C, DEPTH>(texel, pixels, depth, uv, duv, z, dz);
            });
        }
        let Some(Pow2 { table, lw, lh }) = self.sampler.pow2_repeat else {
            return nearest_span_general::<C, DEPTH>(self, pixels, depth, var, step, z, dz);
        };
        // The table has 2^(lw + lh) texels, so the row and column masks
        // together are `last`: masking with it again costs one `and` and
        // lets the compiler drop the bounds check.
        let Some(last) = table.len().checked_sub(1) else {
            return nearest_span_general::<C, DEPTH>(self, pixels, depth, var, step, z, dz);
        };
        let mw = (1u32 << lw) - 1;
        if lw + lh <= 16 {
            // `v` times the width (exact modulo 2^32): the low `lh` bits of
            // its whole part are the index's row bits, in place, so a texel
            // is two masks, an `or` and a load.
            let (v, dv) = (v << lw, dv << lw);
            let texel = move |u: u32, v: u32| {
                // v's row bits with u's column bits in the low `lw`.
                let i = (v >> 16) ^ (((v >> 16) ^ (u >> 16)) & mw);
                let i = i as usize & last;
                table.get(i).copied().unwrap_or(t.fallback)
            };
            nearest_loop::<C, DEPTH>(texel, pixels, depth, (u, v), (du, dv), z, dz);
        } else {
            let texel = move |u: u32, v: u32| {
                let i = (((v >> 16) << lw) | ((u >> 16) & mw)) as usize & last;
                table.get(i).copied().unwrap_or(t.fallback)
            };
            nearest_loop::<C, DEPTH>(texel, pixels, depth, (u, v), (du, dv), z, dz);
        }
    }
}

/// A bilinear or Hermite texture written without conversion (output
/// colour = texel type): the filter is taken in the texel's own channel
/// depth ([`Texel::mean4`], e.g. 5, 6 and 5 bits for Rgb565), with one set
/// of four weights per pixel, rounded to nearest. The fast filtered shader
/// for a framebuffer of the texture's colour; [`Textured`] filters in 8-bit
/// channels for any output colour. Varyings: `[s', t']` in [`TexelCoord`].
///
/// Within 0.65 of a unit of the exact filter of the texels widened to 8
/// bits (half a unit of rounding, the weights' and the varyings' 2^-12
/// quanta, and for Rgb565 the widening's departure from a linear map;
/// 0.60 measured, `host-tests/tests/filtered.rs`), so within one unit of
/// [`Textured`]'s result converted to the texel type.
///
/// ```
/// use fixel::pixelcolor::{Rgb565, RgbColor};
/// use fixel::material::{Filtered, Texture};
/// use fixel::{Corner, Shader};
/// const T: [Rgb565; 2] = [Rgb565::BLACK, Rgb565::WHITE];
/// let shader = Filtered::bilinear(Texture::new(&T, 2, 1).unwrap().into());
/// // Half way between the two texel centres.
/// let c = Corner { position: [0.0; 3], uv: [0.5, 0.0], color: [255; 3] };
/// assert_eq!(shader.shade(&shader.triangle(&[c; 3])[0]), Rgb565::new(16, 32, 16));
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Filtered<'a, C, F = Bilinear> {
    sampler: Sampler<'a, C>,
    _m: PhantomData<F>,
}

impl<'a, C: Texel, F: Filter> Filtered<'a, C, F> {
    /// The shader with filter `F`.
    pub fn new(sampler: Sampler<'a, C>) -> Self {
        Filtered {
            sampler,
            _m: PhantomData,
        }
    }
}

impl<'a, C: Texel> Filtered<'a, C, Bilinear> {
    /// The shader with the [`Bilinear`] filter (see [`Filtered`]).
    pub fn bilinear(sampler: Sampler<'a, C>) -> Self {
        Filtered::new(sampler)
    }
}

impl<'a, C: Texel> Filtered<'a, C, Hermite> {
    /// The shader with the [`Hermite`] filter: its weights, then the same
    /// mean as [`Filtered::bilinear`].
    ///
    /// ```
    /// use fixel::pixelcolor::{Gray8, GrayColor};
    /// use fixel::material::{Filtered, Texture};
    /// use fixel::{Corner, Shader};
    /// const T: [Gray8; 2] = [Gray8::new(0), Gray8::new(200)];
    /// let shader = Filtered::hermite(Texture::new(&T, 2, 1).unwrap().into());
    /// // A quarter of a texel past texel 0's centre: 3/16 - 2/64 = 0.15625.
    /// let c = Corner { position: [0.0; 3], uv: [0.375, 0.0], color: [255; 3] };
    /// assert_eq!(shader.shade(&shader.triangle(&[c; 3])[0]).luma(), 31);
    /// ```
    pub fn hermite(sampler: Sampler<'a, C>) -> Self {
        Filtered::new(sampler)
    }
}

impl<C: Texel, F: Filter> Shader<2> for Filtered<'_, C, F> {
    type Color = C;
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; 2]; 3] {
        self.sampler.varyings::<F>(corners.each_ref().map(|c| c.uv))
    }
    #[inline(always)]
    fn shade(&self, v: &[i32; 2]) -> C {
        let [s, t] = v.map(TexelCoord::from_bits);
        self.sampler.filter_native::<F>(s, t)
    }

    /// The common square power-of-two repeats with their masks as
    /// constants: the same four texels and weights as
    /// [`shade`](Self::shade) (the table is the texture's first `2^(2 L)`
    /// texels).
    #[inline(always)]
    fn with_shade<B: ShadeBody<2, C>>(&self, body: B) -> B::Out {
        with_square_shade!(self, body, |table, L, fallback| {
            move |v: &[i32; 2]| {
                let mean = |c, fw, gw| C::mean4(c, bilinear_weights(fw, gw));
                square_filter::<C, F, L, C>(table, fallback, v, mean)
            }
        })
    }

    /// Power-of-two tables with repeat: as [`Unfiltered`]'s loop, the
    /// sample point steps in 16.16 texels (within 2^-11 texel of the
    /// provided loop's over 32 pixels), and the four texels are bit masks
    /// of it, with no check per texel. Other tables use the provided loop.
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
        let fallback = self.sampler.texture.fallback;
        let pow2 = self.sampler.pow2_repeat;
        let Some((Pow2 { table, lw, lh }, last)) =
            pow2.and_then(|p| Some((p, p.table.len().checked_sub(1)?)))
        else {
            return filtered_span_general::<C, F, DEPTH>(self, pixels, depth, var, step, z, dz);
        };
        let ((u, v), (du, dv)) = texel_steps(var, step);
        let frac = |x: u32| F::weight((x >> TEXEL16_SHIFT) & ((1 << TEXEL_FRAC_BITS) - 1));
        // The four texels of a table whose columns are the low `lw` bits of
        // an index (mask `mw`) and whose rows are the rest (mask `rows`).
        macro_rules! texel {
            ($table:expr, $lw:expr, $mw:expr, $rows:expr, $last:expr) => {
                move |u: u32, v: u32| {
                    let (x0, y0) = ((u >> 16) & $mw, ((v >> 16) << $lw) & $rows);
                    let (x1, y1) = ((x0 + 1) & $mw, y0.wrapping_add($mw + 1) & $rows);
                    let at = |i: u32| $table.get(i as usize & $last).copied().unwrap_or(fallback);
                    let c = [at(y0 | x0), at(y0 | x1), at(y1 | x0), at(y1 | x1)];
                    C::mean4(c, bilinear_weights(frac(u), frac(v)))
                }
            };
        }
        // The common square sizes with their masks as constants, which
        // frees three registers of the loop (on ARMv6-M not in builds for
        // size: four more copies of the loop).
        if cfg!(any(not(fixel_mul16), not(fixel_small))) {
            macro_rules! square_loop {
                (|$t:ident, $l:ident|) => {{
                    const MW: u32 = (1 << $l) - 1;
                    let (uv, duv) = ((u, v), (du, dv));
                    // On 64-bit hosts the four masked indices, forward
                    // (`PAIRS`).
                    if !PAIRS {
                        let texel = texel!($t, $l, MW, MW << $l, (1usize << (2 * $l)) - 1);
                        return span_loop::<C, DEPTH>(pixels, depth, uv, duv, z, dz, texel);
                    }
                    // The four texels as `square_filter` takes them: a row's
                    // two one sub-slice, except at the last column. (Written
                    // out again: shared through a helper or `square_filter`
                    // itself, LLVM allocated one loop or the other worse;
                    // README, "Tried this stop".)
                    let texel = move |u: u32, v: u32| {
                        let (x0, y0) = ((u >> 16) & MW, ((v >> 16) << $l) & (MW << $l));
                        let y1 = y0.wrapping_add(MW + 1) & (MW << $l);
                        let w = bilinear_weights(frac(u), frac(v));
                        let (x0, y0, y1) = (x0 as usize, y0 as usize, y1 as usize);
                        if x0 < MW as usize {
                            let pair = |y: usize| {
                                $t.get(y + x0..)
                                    .and_then(|r| r.first_chunk::<2>())
                                    .copied()
                                    .unwrap_or([fallback; 2])
                            };
                            let ([a, b], [c, d]) = (pair(y0), pair(y1));
                            return C::mean4([a, b, c, d], w);
                        }
                        let x1 = (x0 + 1) & MW as usize;
                        let last = (1usize << (2 * $l)) - 1;
                        let at = |i: usize| $t.get(i & last).copied().unwrap_or(fallback);
                        C::mean4([at(y0 | x0), at(y0 | x1), at(y1 | x0), at(y1 | x1)], w)
                    };
                    // Backward, as the nearest loop: one index for both
                    // buffers, where forward the M4 kept the pixel pointer
                    // in memory (bilinear 16-px spans 157.1 -> 154.4
                    // insns/px).
                    // (Its steps opaque: bilinear span16 139.8 -> 135.0
                    // insns/px on the M4, 351.9 -> 351.3 on ARMv6-M.)
                    return backward_loop::<C, DEPTH, true>(pixels, depth, uv, duv, z, dz, texel);
                }};
            }
            if cfg!(fixel_mul16) {
                square_tables!(log2 self.sampler, table, C, |table, L| {
                    square_loop!(|table, L|)
                });
            } else {
                square_tables!(sides lw, lh, table, C, |table, L| { square_loop!(|table, L|) });
            }
        }
        let mw = (1u32 << lw) - 1;
        let rows = last as u32 & !mw;
        let texel = texel!(table, lw, mw, rows, last);
        span_loop::<C, DEPTH>(pixels, depth, (u, v), (du, dv), z, dz, texel);
    }
}

/// The provided span loop for [`Filtered`] (tables that are not
/// power-of-two repeats), out of line like [`Unfiltered`]'s.
#[inline(never)]
fn filtered_span_general<C: Texel, F: Filter, const DEPTH: bool>(
    shader: &Filtered<'_, C, F>,
    pixels: &mut [C],
    depth: &mut [u16],
    var: [i32; 2],
    step: [Step; 2],
    z: DepthFine,
    dz: i32,
) {
    crate::shader::shade_span_each::<_, 2, DEPTH>(shader, pixels, depth, var, step, z, dz);
}

/// From [`TexelCoord`] (20.12) to the span loops' 16.16 texels.
const TEXEL16_SHIFT: u32 = 16 - TEXEL_FRAC_BITS;

/// The span loops' start and step in 16.16 texels (wrapping), from the
/// varyings `var` (20.12) and their 32.32 steps: the start half a 2^-12
/// unit up, as the provided loop rounds, the step keeping 16 of the 32.32
/// step's fraction bits.
#[inline(always)]
pub(super) fn texel_steps(var: [i32; 2], step: [Step; 2]) -> ((u32, u32), (u32, u32)) {
    let start = |v: i32| ((v as u32) << TEXEL16_SHIFT).wrapping_add(1 << (TEXEL16_SHIFT - 1));
    let per_pixel = |s: Step| (s >> (32 - TEXEL16_SHIFT)) as u32;
    (
        (start(var[0]), start(var[1])),
        (per_pixel(step[0]), per_pixel(step[1])),
    )
}

/// [`Unfiltered`]'s pow2 span loop ([`span_loop`]) out of line: alone it
/// keeps the texel's table, the steps and depth in registers (on ARMv6-M
/// built for size inlined into the span stage's call: see
/// `SPAN_LOOP_OUT_OF_LINE`). The texel function (the table) comes first,
/// in a register: as the last argument, on the stack, LLVM read it from
/// there at each drawn pixel (M4 nearest span16 78.0 -> 77.2 insns/px;
/// ARMv6-M 230.8 -> 231.0).
#[cfg_attr(all(fixel_mul16, fixel_small), inline(always))]
#[cfg_attr(not(all(fixel_mul16, fixel_small)), inline(never))]
fn nearest_loop<C: Texel, const DEPTH: bool>(
    texel: impl Fn(u32, u32) -> C,
    pixels: &mut [C],
    depth: &mut [u16],
    uv: (u32, u32),
    duv: (u32, u32),
    z: DepthFine,
    dz: i32,
) {
    // (Its steps opaque on ARMv6-M only, and not in builds for size: there
    // nearest span16 215.6 -> 215.3 insns/px; on the M4 69.8 -> 71.9, and
    // in ARMv6-M's minimal image, where this loop is inlined, 177.7 ->
    // 178.9.)
    const OPAQUE: bool = cfg!(all(fixel_mul16, not(fixel_small)));
    backward_loop::<C, DEPTH, OPAQUE>(pixels, depth, uv, duv, z, dz, texel);
}

/// [`span_loop`] from the span's last pixel back to its first, with one
/// index for both buffers. With `OPAQUE`, the steps are added negated
/// through [`core::hint::black_box`] (the same values): a hint to LLVM's
/// register allocation, which then keeps more of the loop in registers
/// for some loops and fewer for others (measured by each caller).
#[inline(always)]
fn backward_loop<C: Texel, const DEPTH: bool, const OPAQUE: bool>(
    pixels: &mut [C],
    depth: &mut [u16],
    uv: (u32, u32),
    duv: (u32, u32),
    z: DepthFine,
    dz: i32,
    texel: impl Fn(u32, u32) -> C,
) {
    // (On 64-bit hosts forward: no start to compute, nearest 16-px frames
    // 43.64 M -> 43.47 M instructions.)
    if !DEPTH || cfg!(target_pointer_width = "64") {
        return span_loop::<C, DEPTH>(pixels, depth, uv, duv, z, dz, texel);
    }
    // From the last pixel back to the first: pixel `i`'s `u`, `v` and
    // depth are the first's plus `i` steps, exact modulo 2^32 whichever
    // way they are stepped, so the bits are the forward loop's. Counting
    // down, one index serves both slices and the end test is the index's
    // own flag (M4: 87.6 -> 85.9 insns/px; the filtered loop for square
    // tables runs backward too).
    let n = pixels.len().min(depth.len());
    let back = |x: u32, dx: u32| x.wrapping_add(dx.wrapping_mul(n as u32));
    let (mut u, mut v, mut z) = (back(uv.0, duv.0), back(uv.1, duv.1), back(z, dz as u32));
    let neg = [duv.0, duv.1, dz as u32].map(u32::wrapping_neg);
    let neg = if OPAQUE {
        core::hint::black_box(neg)
    } else {
        neg
    };
    let mut i = n;
    while i > 0 {
        i -= 1;
        u = u.wrapping_add(neg[0]);
        v = v.wrapping_add(neg[1]);
        z = z.wrapping_add(neg[2]);
        // (The barrier of `span_loop`: no unrolling, no spills.)
        core::hint::black_box(());
        let zz = (z >> DEPTH_FINE_BITS) as u16;
        if let (Some(d), Some(p)) = (depth.get_mut(i), pixels.get_mut(i))
            && zz < *d
        {
            *d = zz;
            *p = texel(u, v);
        }
    }
}

/// The pow2 span loop of [`Unfiltered`] and [`Filtered`]: `texel(u, v)` at
/// each pixel that passes the depth test, `u`, `v` (16.16) and depth
/// stepping by constants.
#[inline(always)]
fn span_loop<C: Texel, const DEPTH: bool>(
    pixels: &mut [C],
    depth: &mut [u16],
    (mut u, mut v): (u32, u32),
    (du, dv): (u32, u32),
    mut z: DepthFine,
    dz: i32,
    texel: impl Fn(u32, u32) -> C,
) {
    if DEPTH {
        for (p, d) in pixels.iter_mut().zip(depth.iter_mut()) {
            // An empty barrier: LLVM's Cortex-M unroller leaves a loop with
            // one alone, and the loop keeps its invariants in registers
            // (unrolled 4x, it spilled them). It emits no instruction.
            core::hint::black_box(());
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

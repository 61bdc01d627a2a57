//! The shading hook: how a material tells the rasterizer what to interpolate
//! and turns interpolated values into a colour.
//!
//! A shader declares `N` *varyings*: `i32` values in formats of its own
//! choosing (a texel address in 16.16, a colour channel in 8.16, a point in
//! object space...). The rasterizer interpolates exactly those `N` values,
//! perspective-correct or affine as the draw call asks, and nothing else:
//! a flat colour (`N = 0`) costs no interpolation at all.

use crate::Corner;
use crate::formats::{DEPTH_FINE_BITS, DepthFine, Step};
use embedded_graphics_core::pixelcolor::{PixelColor, Rgb888};

/// A material as the rasterizer sees it.
///
/// * [`Shader::triangle`] runs once per triangle with its three corners and
///   gives each corner's varyings. It may reduce values by a common offset
///   (a texture's repeat period, say) so that large coordinates keep their
///   precision. The varyings of every pixel lie between those of the
///   corners (within rounding), provided the corners of one triangle differ
///   by less than 2^31 (the span modes step in 32.32).
/// * [`Shader::shade`] runs once per covered pixel.
///
/// ```
/// use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
/// use fixel::{Corner, Shader};
///
/// /// Red with the vertex colour's green channel.
/// struct Greenish;
/// impl Shader<1> for Greenish {
///     type Color = Rgb565;
///     fn triangle(&self, c: &[Corner; 3]) -> [[i32; 1]; 3] {
///         c.map(|c| [i32::from(c.color[1]) << 16])
///     }
///     fn shade(&self, v: &[i32; 1]) -> Rgb565 {
///         Rgb565::new(31, (v[0] >> 18).clamp(0, 63) as u8, 0)
///     }
/// }
/// ```
pub trait Shader<const N: usize> {
    /// The colour written to the target.
    type Color: PixelColor;

    /// The varyings of the triangle's three corners.
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; N]; 3];

    /// The colour of a covered pixel whose interpolated varyings are `v`.
    fn shade(&self, v: &[i32; N]) -> Self::Color;

    /// Shades a span between two exact knots: pixel `i` has the varyings
    /// `var + i step` (32.32 steps, each value rounded to its unit) and the
    /// depth `(z + i dz) >> 16`; with `DEPTH`, a pixel is written only where
    /// its depth is less than `depth[i]`, which then takes it.
    ///
    /// The provided loop calls [`Shader::shade`] per pixel. A material may
    /// override it with a loop of its own (the nearest-texel shader steps
    /// texel addresses in 16.16 and masks them for power-of-two tables),
    /// provided every value it uses stays within 2^-12 of its unit of the
    /// provided loop's and its results are the same on every target.
    #[inline(always)]
    fn shade_span<const DEPTH: bool>(
        &self,
        pixels: &mut [Self::Color],
        depth: &mut [u16],
        var: [i32; N],
        step: [Step; N],
        z: DepthFine,
        dz: i32,
    ) {
        shade_span_each::<Self, N, DEPTH>(self, pixels, depth, var, step, z, dz);
    }

    /// Runs `body` with a function that gives exactly [`Shader::shade`]'s
    /// colour, chosen once for a whole row of pixels (the per-pixel
    /// perspective loop runs inside `body`). The provided method passes
    /// `shade` itself; a material may pass one specialised to its data
    /// (the nearest-texel shader: the common square power-of-two tables
    /// with their masks as constants), provided it returns the same
    /// colour for every varying, on every target.
    ///
    /// ```
    /// use fixel::pixelcolor::{Rgb565, RgbColor};
    /// use fixel::{Flat, Shader, ShadeBody};
    /// /// Shades two pixels with whatever function it is given.
    /// struct Two;
    /// impl ShadeBody<0, Rgb565> for Two {
    ///     type Out = [Rgb565; 2];
    ///     fn call(self, shade: impl Fn(&[i32; 0]) -> Rgb565) -> [Rgb565; 2] {
    ///         [shade(&[]), shade(&[])]
    ///     }
    /// }
    /// assert_eq!(Flat(Rgb565::RED).with_shade(Two), [Rgb565::RED; 2]);
    /// ```
    #[inline(always)]
    fn with_shade<B: ShadeBody<N, Self::Color>>(&self, body: B) -> B::Out {
        body.call(move |v: &[i32; N]| self.shade(v))
    }

    /// Whether [`Shader::shade_span`] only picks a loop that is out of line
    /// already: the span stage then calls it in place instead of through
    /// a call of its own (one call per span, not two). A code-layout hint
    /// with no effect on the pixels; `false` suits a loop written inline.
    #[doc(hidden)]
    const SPAN_LOOP_OUT_OF_LINE: bool = false;
}

/// Code that shades pixels with a function it is given
/// ([`Shader::with_shade`]): the rasterizer's per-pixel loop, written once
/// and compiled for each function a material passes.
///
/// ```
/// use fixel::ShadeBody;
/// /// The colour at varying 7.
/// struct At7;
/// impl ShadeBody<1, u8> for At7 {
///     type Out = u8;
///     fn call(self, shade: impl Fn(&[i32; 1]) -> u8) -> u8 {
///         shade(&[7])
///     }
/// }
/// assert_eq!(At7.call(|v: &[i32; 1]| v[0] as u8 * 2), 14);
/// ```
pub trait ShadeBody<const N: usize, C> {
    /// What the body returns.
    type Out;
    /// Runs the body with `shade`.
    fn call(self, shade: impl Fn(&[i32; N]) -> C) -> Self::Out;
}

/// The provided loop of [`Shader::shade_span`]: [`Shader::shade`] per pixel.
/// A material whose own loop covers only some of its tables calls this for
/// the rest.
#[inline(always)]
pub(crate) fn shade_span_each<S: Shader<N> + ?Sized, const N: usize, const DEPTH: bool>(
    shader: &S,
    pixels: &mut [S::Color],
    depth: &mut [u16],
    var: [i32; N],
    step: [Step; N],
    z: DepthFine,
    dz: i32,
) {
    // 32.32 accumulators (an `adds`/`adc` pair per step on a 32-bit
    // core), starting half a unit up: each pixel gets the exact linear
    // value rounded.
    let mut acc = var.map(|v| (i64::from(v) << 32) + (1 << 31));
    let value = |acc: &[i64; N]| acc.map(|a| (a >> 32) as i32);
    if DEPTH {
        let mut z = z;
        for (p, d) in pixels.iter_mut().zip(depth.iter_mut()) {
            let zz = (z >> DEPTH_FINE_BITS) as u16;
            if zz < *d {
                *d = zz;
                *p = shader.shade(&value(&acc));
            }
            for k in 0..N {
                acc[k] = acc[k].wrapping_add(step[k]);
            }
            z = z.wrapping_add(dz as u32);
        }
    } else {
        for p in pixels.iter_mut() {
            *p = shader.shade(&value(&acc));
            for k in 0..N {
                acc[k] = acc[k].wrapping_add(step[k]);
            }
        }
    }
}

/// One colour everywhere: no varyings, nothing interpolated.
///
/// ```
/// use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
/// let red = fixel::Flat(Rgb565::RED);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Flat<C>(pub C);

impl<C: PixelColor> Shader<0> for Flat<C> {
    type Color = C;
    #[inline]
    fn triangle(&self, _: &[Corner; 3]) -> [[i32; 0]; 3] {
        [[]; 3]
    }
    #[inline(always)]
    fn shade(&self, _: &[i32; 0]) -> C {
        self.0
    }
}

pub use crate::formats::CHANNEL_FRAC_BITS;

/// The per-vertex colour or irradiance, interpolated across the triangle
/// (notes 11.3) and written in the target's colour type.
///
/// ```
/// use embedded_graphics_core::pixelcolor::Rgb565;
/// let shader = fixel::VertexColor::<Rgb565>::new();
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct VertexColor<C>(core::marker::PhantomData<C>);

impl<C> VertexColor<C> {
    /// The shader.
    pub const fn new() -> Self {
        VertexColor(core::marker::PhantomData)
    }
}

/// Channel varyings (8.16) of a corner's colour.
#[inline]
pub fn color_varyings(c: &Corner) -> [i32; 3] {
    c.color.map(|v| i32::from(v) << CHANNEL_FRAC_BITS)
}

/// An 8-bit channel from an 8.16 varying, rounded and clamped.
#[inline(always)]
pub fn channel(v: i32) -> u8 {
    ((v + (1 << (CHANNEL_FRAC_BITS - 1))) >> CHANNEL_FRAC_BITS).clamp(0, 255) as u8
}

impl<C: PixelColor + From<Rgb888>> Shader<3> for VertexColor<C> {
    type Color = C;
    #[inline]
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; 3]; 3] {
        corners.each_ref().map(color_varyings)
    }
    #[inline(always)]
    fn shade(&self, v: &[i32; 3]) -> C {
        C::from(Rgb888::new(channel(v[0]), channel(v[1]), channel(v[2])))
    }
}

//! What a draw call decides once for all its triangles, at run time or by
//! type: the interpolation mode, the depth test and the vertex stage's
//! arithmetic.
//!
//! [`Interp`] and [`AnyDepth`] decide at run time, so a program that draws
//! with them links every interpolation path and both depth paths. The
//! marker types here decide by type: a draw with
//! `DrawOptions { interp: Span16, depth: DepthTest, .. }` is compiled for
//! that one combination, and the code of the others is never linked. On a
//! Cortex-M that is the difference between about 33 and 15 KB of fixel code
//! (see the README's budgets). The bits drawn are the same either way.
//!
//! ```
//! use fixel::mode::{DepthTest, FloatVertices, Span16};
//! use fixel::{Cull, DrawOptions, Interp};
//!
//! // Chosen at run time (the default), and fixed by type:
//! let any = DrawOptions::new(Interp::Span16, Cull::Back);
//! let fixed = DrawOptions { interp: Span16, cull: Cull::Back, depth: DepthTest, vertices: FloatVertices };
//! assert_eq!(fixel::mode::Interpolation::get(any.interp), Interp::Span16);
//! assert_eq!(fixel::mode::Interpolation::get(fixed.interp), Interp::Span16);
//! ```

use crate::clip::{ClipPos, Planes};
use crate::formats::{PerspKey, PerspWeight};
use crate::vertex::{self, IntTransform, Viewport, WinVertex};
use crate::{Interp, Mat4, Mesh};

/// How attributes are interpolated: [`Interp`] (chosen at run time) or one
/// of the marker types of this module (fixed by type).
pub trait Interpolation: Copy {
    /// The mode.
    ///
    /// ```
    /// use fixel::mode::{Interpolation, PerPixel};
    /// assert_eq!(PerPixel.get(), fixel::Interp::Perspective);
    /// ```
    fn get(self) -> Interp;
}

impl Interpolation for Interp {
    #[inline(always)]
    fn get(self) -> Interp {
        self
    }
}

macro_rules! interp_marker {
    ($(#[$doc:meta])* $name:ident => $mode:ident) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
        pub struct $name;

        impl Interpolation for $name {
            #[inline(always)]
            fn get(self) -> Interp {
                Interp::$mode
            }
        }
    };
}

interp_marker!(
    /// [`Interp::Perspective`], fixed by type.
    PerPixel => Perspective
);
interp_marker!(
    /// [`Interp::Span8`], fixed by type.
    Span8 => Span8
);
interp_marker!(
    /// [`Interp::Span16`], fixed by type.
    Span16 => Span16
);
interp_marker!(
    /// [`Interp::Span32`], fixed by type.
    Span32 => Span32
);
interp_marker!(
    /// [`Interp::Affine`], fixed by type.
    Affine => Affine
);

/// Whether a draw tests and writes depth: [`AnyDepth`] (whenever the
/// framebuffer has a depth buffer, decided at run time), [`DepthTest`] or
/// [`NoDepth`] (fixed by type).
pub trait DepthMode: Copy {
    /// `Some(test)` when fixed by type, `None` when the framebuffer decides.
    ///
    /// ```
    /// use fixel::mode::{AnyDepth, DepthMode, DepthTest, NoDepth};
    /// assert_eq!((AnyDepth::FIXED, DepthTest::FIXED, NoDepth::FIXED), (None, Some(true), Some(false)));
    /// ```
    const FIXED: Option<bool>;
}

/// Depth is tested and written when the framebuffer has a depth buffer
/// ([`Framebuffer::with_depth`](crate::Framebuffer::with_depth)); links
/// both paths.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AnyDepth;

/// Depth is tested and written; only that path is linked. A framebuffer
/// without a depth buffer gets nothing drawn (its [`Stats`](crate::Stats)
/// say `pixels: 0`): attach one with
/// [`Framebuffer::with_depth`](crate::Framebuffer::with_depth).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DepthTest;

/// Depth is neither tested nor written, even if the framebuffer has a
/// depth buffer (painter's order); only that path is linked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NoDepth;

impl DepthMode for AnyDepth {
    const FIXED: Option<bool> = None;
}
impl DepthMode for DepthTest {
    const FIXED: Option<bool> = Some(true);
}
impl DepthMode for NoDepth {
    const FIXED: Option<bool> = Some(false);
}

/// The arithmetic of the vertex stage: [`FloatVertices`] (f32, the
/// default) or [`IntVertices`] (integers only, for cores without FPU).
///
/// Both are exact functions of their inputs, so each draws the same bits
/// on every target; they round differently, so their frames may differ from
/// each other in a few pixels. [`IntVertices`] is documented with its
/// bound against exact arithmetic in `docs/accuracy.md`.
///
/// ```
/// use fixel::mode::{FloatVertices, IntVertices, Span16, VertexPath};
/// use fixel::{Cull, DrawOptions};
/// let opts = DrawOptions { interp: Span16, cull: Cull::Back, depth: fixel::mode::AnyDepth, vertices: IntVertices };
/// assert!(IntVertices::INTEGER && !FloatVertices::INTEGER);
/// # let _ = opts;
/// ```
pub trait VertexPath: Copy + Default {
    /// True for the path without floating-point arithmetic per vertex.
    const INTEGER: bool;
    #[doc(hidden)]
    type Clip: ClipPos;
    /// Prepares the draw's transform in `xf` (kept in the caller's
    /// [`VertexCache`](crate::VertexCache), off the stack).
    #[doc(hidden)]
    fn prepare(xf: &mut IntTransform, mvp: &Mat4, mesh: &Mesh<'_>);
    #[doc(hidden)]
    fn clip_pos(mvp: &Mat4, xf: &IntTransform, p: [f32; 3]) -> Self::Clip;
    #[doc(hidden)]
    fn outcode(planes: &Planes, p: &Self::Clip) -> u8;
    #[doc(hidden)]
    fn window(p: &Self::Clip, vp: &Viewport) -> Option<WinVertex<0>>;
    #[doc(hidden)]
    fn weights(keys: [PerspKey; 3]) -> [PerspWeight; 3];
}

/// The vertex stage in `f32`: the transform, the clip tests and the divide
/// through the FPU where there is one (soft-float calls where there is
/// not), then snapped to fixed point. The default.
///
/// ```
/// use fixel::mode::FloatVertices;
/// use fixel::{Cull, DrawOptions, Interp};
/// assert_eq!(DrawOptions::new(Interp::Span16, Cull::Back).vertices, FloatVertices);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FloatVertices;

/// The vertex stage in integers: positions and the matrix converted once
/// per draw to fixed point with shared exponents (on the bits, no float
/// operation), 32 x 32 -> 64-bit products, clipping in integers and one
/// exact integer reciprocal per vertex. For cores without FPU (Cortex-M0+,
/// RP2040), where it is several times faster than [`FloatVertices`].
///
/// ```
/// use fixel::mode::IntVertices;
/// use fixel::pixelcolor::{Rgb565, RgbColor};
/// use fixel::{Camera, Cull, DrawOptions, Flat, Framebuffer, Interp, MeshBuf, draw};
/// let cube = MeshBuf::<24, 12>::cube().unwrap();
/// let mvp = Camera::look_at_perspective([2.0, 2.0, 4.0], [0.0; 3], [0.0, 1.0, 0.0], 60.0, 1.0, 0.5, 20.0)
///     .unwrap()
///     .view_projection();
/// let mut pixels = [Rgb565::BLACK; 64 * 64];
/// let mut fb = Framebuffer::new(&mut pixels, 64, 64, 64).unwrap();
/// let opts = DrawOptions::new(Interp::Span16, Cull::Back).with_vertices(IntVertices);
/// let stats = draw(&mut fb, &cube.mesh().unwrap(), &mvp, &Flat(Rgb565::RED), &opts);
/// assert!(stats.pixels > 500);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct IntVertices;

impl VertexPath for FloatVertices {
    const INTEGER: bool = false;
    type Clip = [f32; 4];
    #[inline(always)]
    fn prepare(_: &mut IntTransform, _: &Mat4, _: &Mesh<'_>) {}
    #[inline(always)]
    fn clip_pos(mvp: &Mat4, _: &IntTransform, p: [f32; 3]) -> [f32; 4] {
        mvp.transform(p)
    }
    #[inline(always)]
    fn outcode(planes: &Planes, p: &[f32; 4]) -> u8 {
        planes.outcode(p)
    }
    #[inline(always)]
    fn window(p: &[f32; 4], vp: &Viewport) -> Option<WinVertex<0>> {
        vertex::window(p, vp)
    }
    #[inline(always)]
    fn weights(keys: [PerspKey; 3]) -> [PerspWeight; 3] {
        vertex::float_weights(keys)
    }
}

impl VertexPath for IntVertices {
    const INTEGER: bool = true;
    type Clip = [i32; 4];
    #[inline(always)]
    fn prepare(xf: &mut IntTransform, mvp: &Mat4, mesh: &Mesh<'_>) {
        *xf = IntTransform::new(mvp, mesh);
    }
    #[inline(always)]
    fn clip_pos(_: &Mat4, xf: &IntTransform, p: [f32; 3]) -> [i32; 4] {
        xf.apply(p)
    }
    #[inline(always)]
    fn outcode(planes: &Planes, p: &[i32; 4]) -> u8 {
        planes.outcode_int(p)
    }
    #[inline(always)]
    fn window(p: &[i32; 4], vp: &Viewport) -> Option<WinVertex<0>> {
        vertex::window_int(p, vp)
    }
    #[inline(always)]
    fn weights(keys: [PerspKey; 3]) -> [PerspWeight; 3] {
        vertex::int_weights(keys)
    }
}

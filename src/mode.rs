//! What a draw call decides once for all its triangles, at run time or by
//! type: the interpolation mode and the depth test.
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
//! use fixel::mode::{DepthTest, Span16};
//! use fixel::{Cull, DrawOptions, Interp};
//!
//! // Chosen at run time (the default), and fixed by type:
//! let any = DrawOptions::new(Interp::Span16, Cull::Back);
//! let fixed = DrawOptions { interp: Span16, cull: Cull::Back, depth: DepthTest };
//! assert_eq!(fixel::mode::Interpolation::get(any.interp), Interp::Span16);
//! assert_eq!(fixel::mode::Interpolation::get(fixed.interp), Interp::Span16);
//! ```

use crate::Interp;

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

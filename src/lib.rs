#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `!(x >= 0.0)` is how this crate says "not a non-negative number, NaN included".
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Loops over the N varyings index several arrays in step; indices read best there.
#![allow(clippy::needless_range_loop)]
//! fixel: texture-mapped triangle meshes in fixed point, for microcontrollers.
//!
//! `no_std`, no `alloc`, `forbid(unsafe_code)`; the framebuffer, the depth buffer and
//! the mesh tables are the caller's slices. Per-pixel work is integer only,
//! with no divide instruction, and gives the same bits on every target.
//!
//! ```text
//! Mesh + Camera -> vertex  transform, outcode, divide (cached per vertex)
//!               -> clip    near/far and guard-band planes, homogeneous space
//!               -> setup   snap to 1/256 px, cull, exact edge functions,
//!                          perspective planes over the unsnapped corners
//!               -> span    exact row bounds, spans stepped (perspective per
//!                          pixel, every 8/16/32 pixels, or affine)
//!               -> material texture tables, 3-D arrays, stripes, sphere map
//!               -> target  the caller's slices; bands; DrawTarget adapter
//! ```
//!
//! ```
//! use fixel::pixelcolor::{Rgb565, RgbColor};
//! use fixel::material::{Texture, Unfiltered};
//! use fixel::{Camera, Cull, DrawOptions, Framebuffer, Interp, Mat4, MeshBuf, draw};
//!
//! # fn main() -> Result<(), fixel::Error> {
//! static TEXELS: [Rgb565; 4] = [Rgb565::RED, Rgb565::GREEN, Rgb565::BLUE, Rgb565::WHITE];
//! let cube = MeshBuf::<24, 12>::cube()?;
//! let camera = Camera::look_at_perspective(
//!     [2.0, 2.0, 4.0], [0.0; 3], [0.0, 1.0, 0.0], 60.0, 320.0 / 240.0, 0.5, 50.0,
//! )?;
//! let shader = Unfiltered::new(Texture::new(&TEXELS, 2, 2)?.into());
//!
//! let mut pixels = [Rgb565::BLACK; 320 * 240]; // your framebuffer
//! let mut depth = [0u16; 320 * 240]; // optional
//! let mut fb = Framebuffer::new(&mut pixels, 320, 240, 320)?.with_depth(&mut depth)?;
//! fb.clear(Rgb565::BLACK);
//! let opts = DrawOptions::new(Interp::Span16, Cull::Back);
//! let mvp = camera.view_projection().mul(&Mat4::rotate_y(0.5));
//! let stats = draw(&mut fb, &cube.mesh()?, &mvp, &shader, &opts);
//! assert!(stats.pixels > 10_000);
//! # Ok(())
//! # }
//! ```
//!
//! A scene pays only for what it uses: with the interpolation and the depth
//! test fixed by type ([`mode`], e.g. `DrawOptions { interp: mode::Span16,
//! cull: Cull::Back, depth: mode::DepthTest, vertices: mode::IntVertices }`)
//! only that path is compiled,
//! and [`draw_cached`] keeps the post-transform cache in storage the caller
//! owns: a textured scene links 14-15 KB of fixel code and draws in about 1.5 KB
//! of stack on a Cortex-M (the README's "Flash and RAM budgets").

pub mod material;

#[doc(hidden)]
pub mod internal;

mod bins;
mod builder;
mod camera;
mod clip;
mod error;
mod mesh;
mod render;
mod setup;
mod shader;
mod span;
mod target;
mod vertex;

#[cfg(test)]
mod tests;

pub use bins::{Bins, band_count, bin_storage_len, draw_binned, draw_binned_cached};
pub use builder::MeshBuf;
pub use camera::{Camera, Mat4, Perspective};
pub use error::Error;
pub use internal::{fmath, formats, mode};
pub use mesh::{Corner, Mesh, MeshTriangle};
pub use render::{DrawOptions, Stats, draw, draw_cached};
pub use setup::Cull;
pub use shader::{Flat, ShadeBody, Shader, VertexColor};
pub use span::Interp;
pub use target::{DEPTH_FAR, Framebuffer, MAX_SCREEN};
pub use vertex::VertexCache;

/// The colour types of `embedded-graphics-core` (`Rgb565`, `Rgb888`,
/// `Gray8`, the `RgbColor` trait, ...), re-exported so that firmware and
/// the modules `fixel-sim bake` writes need no dependency but fixel.
///
/// ```
/// use fixel::pixelcolor::{Rgb565, RgbColor};
/// assert_eq!(Rgb565::RED, embedded_graphics_core::pixelcolor::Rgb565::RED);
/// ```
pub use embedded_graphics_core::pixelcolor;

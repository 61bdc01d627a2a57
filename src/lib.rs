#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `!(x >= 0.0)` is how this crate says "not a non-negative number, NaN included".
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Loops over the N varyings index several arrays in step; indices read best there.
#![allow(clippy::needless_range_loop)]
//! fixel: texture-mapped triangle meshes in fixed point, for microcontrollers.

pub mod bins;
pub mod builder;
pub mod camera;
pub mod clip;
mod error;
pub mod fmath;
pub mod formats;
pub mod material;
pub mod mesh;
pub mod render;
pub mod setup;
pub mod shader;
pub mod span;
pub mod target;
pub mod vertex;

#[cfg(test)]
mod tests;

pub use bins::{Bins, draw_binned};
pub use builder::MeshBuf;
pub use camera::{Camera, Mat4};
pub use error::Error;
pub use mesh::{Corner, Mesh, MeshTriangle};
pub use render::{DrawOptions, Stats, draw};
pub use setup::Cull;
pub use shader::{Flat, Shader, VertexColor};
pub use span::Interp;
pub use target::Framebuffer;

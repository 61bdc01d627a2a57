//! The independent `f64` reference renderer (conventions.md implemented
//! exactly, without snapping or fixed point).
//!
//! Build a [`RefScene`] of [`DrawCall`]s (from plain data or from a
//! [`fixel::Mesh`] with [`DrawCall::from_mesh`]), then [`render`] it to a
//! [`RefImage`].

pub mod clip;
pub mod image;
pub mod material;
pub mod matrix;
pub mod raster;
pub mod scene;
pub mod shade;
pub mod solid;
pub mod texture;

pub use self::image::{EDGE_DIST_CAP, RefImage, TexInfo};
pub use material::{
    Filter, Origin, RefMaterial, RefTexture, RefVolume, StripeKind, VolumeTexels, Wrap,
};
pub use matrix::M4;
pub use raster::render;
pub use scene::{Cull, DrawCall, Interp, RefScene, RefVertex, TriId};

#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
//! fixel: texture-mapped triangle meshes in fixed point, for microcontrollers.

pub mod builder;
pub mod camera;
mod error;
pub mod fmath;
pub mod material;
pub mod mesh;
pub mod shader;

pub use builder::MeshBuf;
pub use camera::{Camera, Mat4};
pub use error::Error;
pub use mesh::{Corner, Mesh, MeshTriangle};
pub use shader::{Flat, Shader, VertexColor};

//! Materials: shaders that turn interpolated attributes into colours
//! (texture tables, 3-D arrays, solid textures, sphere mapping; notes 11.1
//! and 11.2, conventions §5-8).
//!
//! Every material is a [`Shader`](crate::Shader): its per-triangle stage
//! computes fixed-point varyings (reduced by a common period so large
//! coordinates keep their precision), its per-pixel stage is integer only.

pub mod solid;
pub mod sphere;
pub mod texture;
pub mod trig;
pub mod volume;

pub use solid::{Marble, NoiseShader, SmoothStripes, Stripes};
pub use sphere::{SphereMap, sphere_uv};
pub use texture::{
    Bilinear, Filter, Hermite, Modulated, Nearest, Origin, Sampler, Texel, TexelCoord, Texture,
    Textured, Unfiltered, Wrap,
};
pub use volume::{NOISE_16, ValueNoise, Volume, VolumeSampler, VolumeShader, noise_table};

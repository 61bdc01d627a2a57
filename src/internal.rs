//! The pipeline's stages, reachable for fixel's own tests, firmware and
//! benchmarks; hidden from the documentation and not a stable API. What a
//! user needs is re-exported at the crate root, with [`formats`], [`fmath`]
//! and [`mode`] (declared here so that the root can re-export them).

#[path = "fmath.rs"]
pub mod fmath;
#[path = "formats.rs"]
pub mod formats;
#[path = "mode.rs"]
pub mod mode;

/// Stage 7: binning triangles into bands.
pub mod bins {
    pub use crate::bins::*;
}
/// Stage 3: clipping in homogeneous space.
pub mod clip {
    pub use crate::clip::*;
}
/// Stage 4: per-triangle set-up.
pub mod setup {
    pub use crate::setup::*;
}
/// Stage 5: rows, spans and the pixel loop.
pub mod span {
    pub use crate::span::*;
}
/// Stage 2: the vertex stage.
pub mod vertex {
    pub use crate::vertex::*;
}

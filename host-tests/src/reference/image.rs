//! The reference renderer's output: the image and what it knows about each pixel.

use super::material::{Filter, Wrap};
use super::scene::TriId;
use image::{GrayImage, Rgb32FImage, RgbImage};

/// Values of [`RefImage::edge_dist`] are exact below this many pixels and
/// clamped to it above.
pub const EDGE_DIST_CAP: f64 = 2.0;

/// Size and wraps of a draw call's 2-D texture, for comparing texture
/// coordinates modulo the texture's period.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TexInfo {
    /// Width and height in texels.
    pub size: [usize; 2],
    /// Wrap along u and v.
    pub wrap: [Wrap; 2],
}

/// A rendered reference frame. Per-pixel vectors are row-major, index
/// `x + y * width` (see [`RefImage::index`]); "winning fragment" means the
/// last fragment written to the pixel (the one whose colour is shown).
#[derive(Debug, Clone)]
pub struct RefImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Colour, unrounded (0..255 per channel, no intermediate rounding);
    /// the clear colour where nothing was written.
    pub color: Rgb32FImage,
    /// Colour rounded to 8 bits at the points conventions §5 and §7 round.
    pub rgb: RgbImage,
    /// True where some fragment was written.
    pub covered: Vec<bool>,
    /// Number of fragments whose coverage test passed at the pixel (before
    /// the depth test), over all draw calls.
    pub coverage_count: Vec<u32>,
    /// The draw call and triangle of the winning fragment.
    pub tri: Vec<Option<TriId>>,
    /// Depth `d = zw * 65535` of the winning fragment (unrounded); 65535
    /// where nothing was written.
    pub depth: Vec<f64>,
    /// With a depth buffer: the second smallest depth among the clear value
    /// 65535 and all fragments at the pixel, minus the smallest (so small
    /// values flag pixels where rounding the depth may change the winner);
    /// infinity without a depth buffer or with nothing to compete.
    pub depth_gap: Vec<f64>,
    /// Interpolated uv for 2-D texture materials, the computed sphere-map
    /// uv for sphere maps; `None` otherwise.
    pub uv: Vec<Option<[f64; 2]>>,
    /// Texel-space coordinates `(u W, v H)` of `uv` (before the origin shift).
    pub texel: Vec<Option<[f64; 2]>>,
    /// For 2-D textures and volumes: distance of the texel-space sample
    /// point to the nearest texel boundary (integer), the minimum over the
    /// axes, whatever the filter. Infinity elsewhere.
    pub texel_dist: Vec<f64>,
    /// For stripes and marble: distance in radians of the sine's argument
    /// to the nearest multiple of pi (a stripe boundary). Infinity elsewhere.
    pub stripe_dist: Vec<f64>,
    /// Distance from the pixel centre to the nearest edge (segment) of any
    /// drawn triangle of the scene, in pixels, clamped to [`EDGE_DIST_CAP`].
    /// Edges are those of the clipped polygons (not the diagonals of their
    /// fans); triangles not drawn (culled or zero area) count only if
    /// thinner than 2^-6 pixel, since snapping could make the core draw them.
    pub edge_dist: Vec<f64>,
    /// Per draw call: its 2-D texture's size and wraps, if it has one.
    pub textures: Vec<Option<TexInfo>>,
    /// Per draw call: the filter its material samples a table with, if any
    /// (tri-Hermite for marble's noise).
    pub filters: Vec<Option<Filter>>,
}

impl RefImage {
    /// An empty frame of the clear colour.
    pub(crate) fn new(width: u32, height: u32, clear: [u8; 3], draws: usize) -> Self {
        let n = width as usize * height as usize;
        let c = clear.map(f32::from);
        RefImage {
            width,
            height,
            color: Rgb32FImage::from_pixel(width, height, image::Rgb(c)),
            rgb: RgbImage::from_pixel(width, height, image::Rgb(clear)),
            covered: vec![false; n],
            coverage_count: vec![0; n],
            tri: vec![None; n],
            depth: vec![65535.0; n],
            depth_gap: vec![f64::INFINITY; n],
            uv: vec![None; n],
            texel: vec![None; n],
            texel_dist: vec![f64::INFINITY; n],
            stripe_dist: vec![f64::INFINITY; n],
            edge_dist: vec![EDGE_DIST_CAP; n],
            textures: vec![None; draws],
            filters: vec![None; draws],
        }
    }

    /// Index of pixel `(x, y)` in the per-pixel vectors.
    pub fn index(&self, x: u32, y: u32) -> usize {
        x as usize + y as usize * self.width as usize
    }

    /// Number of pixels.
    pub fn len(&self) -> usize {
        self.covered.len()
    }

    /// True for a 0-pixel frame.
    pub fn is_empty(&self) -> bool {
        self.covered.is_empty()
    }

    /// Number of covered pixels.
    pub fn covered_count(&self) -> usize {
        self.covered.iter().filter(|&&c| c).count()
    }

    /// The coverage as an image: 255 covered, 0 not.
    pub fn coverage_mask(&self) -> GrayImage {
        GrayImage::from_fn(self.width, self.height, |x, y| {
            image::Luma([if self.covered[self.index(x, y)] {
                255
            } else {
                0
            }])
        })
    }

    /// The filter of the winning fragment's material at pixel `i`.
    pub fn filter(&self, i: usize) -> Option<Filter> {
        self.tri[i].and_then(|t| self.filters.get(t.draw).copied().flatten())
    }

    /// The 2-D texture of the winning fragment's draw call at pixel `i`.
    pub fn tex_info(&self, i: usize) -> Option<TexInfo> {
        self.tri[i].and_then(|t| self.textures.get(t.draw).copied().flatten())
    }
}

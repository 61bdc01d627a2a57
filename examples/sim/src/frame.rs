//! Drawing a frame the way firmware does: a small band buffer (or one the
//! size of the screen), cleared, drawn into by the core, and flushed to an
//! embedded-graphics `DrawTarget` with one `fill_contiguous` per band.

use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::pixelcolor::PixelColor;
use fixel::DEPTH_FAR;
use fixel::{Framebuffer, Stats};

use crate::error::{CliError, Result};

/// How a frame is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameSpec<C> {
    /// Screen width.
    pub width: usize,
    /// Screen height.
    pub height: usize,
    /// Rows per band (the whole screen if `>= height`).
    pub band: usize,
    /// Whether a `u16` depth buffer is used.
    pub depth: bool,
    /// Background colour.
    pub clear: C,
}

/// Draws one frame of `spec` to `display`: for each band, clears the band
/// buffer (and depth), calls `draw` on it, flushes it. Returns the
/// frame's statistics with the triangles counted once: every band is
/// handed every triangle, so `triangles` is the first band's, not a sum
/// over bands; `pixels` and `rasterized` (pieces drawn) are summed, each
/// pixel lying in one band. The skip counters (`culled`, `offscreen`, ...)
/// are the first band's (a triangle outside one band is not outside the
/// frame).
pub fn draw_frame<C, D>(
    display: &mut D,
    spec: &FrameSpec<C>,
    mut draw: impl FnMut(&mut Framebuffer<'_, C>) -> Stats,
) -> Result<Stats>
where
    C: PixelColor,
    D: DrawTarget<Color = C>,
    D::Error: std::fmt::Debug,
{
    let (w, h) = (spec.width, spec.height);
    let band = spec.band.clamp(1, h.max(1));
    let mut pixels = vec![spec.clear; w * band];
    let mut depth = vec![DEPTH_FAR; if spec.depth { w * band } else { 0 }];
    let mut stats = Stats::default();
    let core = |e: fixel::Error| CliError::new(format!("cannot make the framebuffer: {e}"));
    let mut y0 = 0;
    while y0 < h {
        let rows = band.min(h - y0);
        let mut fb = Framebuffer::band(&mut pixels[..w * rows], w, h, w, y0, rows).map_err(core)?;
        if spec.depth {
            fb = fb.with_depth(&mut depth[..w * rows]).map_err(core)?;
        }
        fb.clear(spec.clear);
        let s = draw(&mut fb);
        if y0 == 0 {
            stats = s;
        } else {
            stats.pixels += s.pixels;
            stats.rasterized += s.rasterized;
        }
        fb.flush_to(display)
            .map_err(|e| CliError::new(format!("display error: {e:?}")))?;
        y0 += rows;
    }
    Ok(stats)
}

//! Draw calls: a mesh, a transform and a shader into a framebuffer, through
//! the stages in order — vertex, clip, set-up, span, shade, target.

use crate::clip::{ClipVertex, Clipped, clip_coded};
use crate::setup::{Cull, Skip, bounds_unchecked, setup_unchecked};
use crate::span::{Interp, raster};
use crate::vertex::{VertexStage, Viewport, WinVertex, to_window};
use crate::{Framebuffer, Mat4, Mesh, Shader};

/// Options of a draw call, fixed for all its triangles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DrawOptions {
    /// How attributes are interpolated.
    pub interp: Interp,
    /// Which faces to skip.
    pub cull: Cull,
}

/// What a draw call did, for callers who want to know. Counters are `u64`
/// and sums of `Stats` saturate: 4096 x 4096 pixels per triangle times any
/// number of triangles cannot wrap them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Triangles submitted.
    pub triangles: u64,
    /// Triangles (or pieces after clipping) that reached the span stage.
    pub rasterized: u64,
    /// Culled as back faces.
    pub culled: u64,
    /// Entirely outside the near, far or guard planes, or not finite.
    pub clipped_away: u64,
    /// Zero area after snapping.
    pub degenerate: u64,
    /// Outside the screen or the band.
    pub offscreen: u64,
    /// Pixels rasterized: covered by a drawn triangle, before the depth test.
    pub pixels: u64,
}

impl Stats {
    fn count(&mut self, skip: Skip) {
        match skip {
            Skip::Culled => self.culled += 1,
            Skip::Degenerate => self.degenerate += 1,
            Skip::Offscreen => self.offscreen += 1,
        }
    }
}

impl core::ops::AddAssign for Stats {
    fn add_assign(&mut self, o: Stats) {
        self.triangles = self.triangles.saturating_add(o.triangles);
        self.rasterized = self.rasterized.saturating_add(o.rasterized);
        self.culled = self.culled.saturating_add(o.culled);
        self.clipped_away = self.clipped_away.saturating_add(o.clipped_away);
        self.degenerate = self.degenerate.saturating_add(o.degenerate);
        self.offscreen = self.offscreen.saturating_add(o.offscreen);
        self.pixels = self.pixels.saturating_add(o.pixels);
    }
}

/// Draws `mesh` transformed by `mvp` (projection * view * model) with
/// `shader` into `fb`. Cannot fail: input that cannot be drawn is skipped
/// and counted in the returned [`Stats`].
///
/// ```
/// use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
/// use fixel::{Camera, DrawOptions, Flat, Framebuffer, Mat4, Mesh, draw};
///
/// const POS: [[f32; 3]; 3] = [[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]];
/// let mesh = Mesh::new(&POS, &[[0, 1, 2]]).unwrap();
/// let cam = Camera::look_at_perspective(
///     [0.0, 0.0, 3.0], [0.0; 3], [0.0, 1.0, 0.0], 60.0, 1.0, 0.1, 10.0,
/// ).unwrap();
/// let mut pixels = [Rgb565::BLACK; 32 * 32];
/// let mut fb = Framebuffer::new(&mut pixels, 32, 32, 32).unwrap();
/// let stats = draw(&mut fb, &mesh, &cam.view_projection(), &Flat(Rgb565::RED), &DrawOptions::default());
/// assert!(stats.pixels > 100);
/// assert_eq!(fb.pixel(16, 16), Some(Rgb565::RED));
/// ```
pub fn draw<S, const N: usize>(
    fb: &mut Framebuffer<'_, S::Color>,
    mesh: &Mesh<'_>,
    mvp: &Mat4,
    shader: &S,
    opts: &DrawOptions,
) -> Stats
where
    S: Shader<N>,
{
    draw_triangles(fb, mesh, mvp, shader, opts, 0..mesh.len())
}

/// Draws the listed triangles of `mesh`, in order.
pub(crate) fn draw_triangles<S: Shader<N>, const N: usize>(
    fb: &mut Framebuffer<'_, S::Color>,
    mesh: &Mesh<'_>,
    mvp: &Mat4,
    shader: &S,
    opts: &DrawOptions,
    triangles: impl Iterator<Item = usize>,
) -> Stats {
    if fb.has_depth() {
        draw_mesh::<S, N, true>(fb, mesh, mvp, shader, opts, triangles)
    } else {
        draw_mesh::<S, N, false>(fb, mesh, mvp, shader, opts, triangles)
    }
}

fn draw_mesh<S: Shader<N>, const N: usize, const DEPTH: bool>(
    fb: &mut Framebuffer<'_, S::Color>,
    mesh: &Mesh<'_>,
    mvp: &Mat4,
    shader: &S,
    opts: &DrawOptions,
    triangles: impl Iterator<Item = usize>,
) -> Stats {
    let mut stage = VertexStage::new(mesh, mvp, fb.width(), fb.screen_height());
    let vp = *stage.viewport();
    let planes = *stage.planes();
    let mut stats = Stats::default();
    for ti in triangles {
        let Some(t) = mesh.triangle(ti) else { continue };
        stats.triangles += 1;
        let tv = t.indices().map(|i| stage.get(i));
        let codes = tv.map(|v| v.code);
        if codes[0] & codes[1] & codes[2] != 0 {
            stats.clipped_away += 1;
            continue;
        }
        let all_inside = tv.map(|v| v.win);
        if let [Some(a), Some(b), Some(c)] = all_inside {
            // Skip culled, empty and off-band triangles before any varying is made.
            let band = (fb.y0() as i32, (fb.y0() + fb.rows()) as i32 - 1);
            if let Err(skip) =
                bounds_unchecked([(a.x, a.y), (b.x, b.y), (c.x, c.y)], opts.cull, &vp, band)
            {
                stats.count(skip);
                continue;
            }
        }
        let var = if N == 0 {
            [[0; N]; 3]
        } else {
            shader.triangle(&t.corners())
        };
        if let [Some(a), Some(b), Some(c)] = all_inside {
            let with = |v: WinVertex<0>, var: [i32; N]| WinVertex {
                x: v.x,
                y: v.y,
                fx: v.fx,
                fy: v.fy,
                z: v.z,
                inv_h: v.inv_h,
                var,
            };
            let (a, b, c) = (with(a, var[0]), with(b, var[1]), with(c, var[2]));
            piece::<S, N, DEPTH>(fb, [&a, &b, &c], &vp, shader, opts, &mut stats);
            continue;
        }
        let clip = [0, 1, 2].map(|k| ClipVertex {
            pos: tv[k].pos,
            var: var[k],
        });
        match clip_coded(&planes, &clip, codes) {
            Clipped::Outside => stats.clipped_away += 1,
            Clipped::Inside => stats.clipped_away += 1, // inside but not divisible: h is 0 or huge
            Clipped::Polygon(poly) => {
                let mut win: heapless::Vec<WinVertex<N>, 9> = heapless::Vec::new();
                for v in &poly {
                    match to_window(v, &vp) {
                        Some(wv) => {
                            let _ = win.push(wv);
                        }
                        None => break,
                    }
                }
                if win.len() != poly.len() {
                    stats.clipped_away += 1;
                    continue;
                }
                // A fan from the first corner (windows(2) keeps it free of index checks).
                if let Some((first, rest)) = win.split_first() {
                    for pair in rest.windows(2) {
                        if let [b, c] = pair {
                            piece::<S, N, DEPTH>(fb, [first, b, c], &vp, shader, opts, &mut stats);
                        }
                    }
                }
            }
        }
    }
    stats
}

/// Sets up and rasterizes one triangle (or one piece of a clipped one).
fn piece<S: Shader<N>, const N: usize, const DEPTH: bool>(
    fb: &mut Framebuffer<'_, S::Color>,
    v: [&WinVertex<N>; 3],
    vp: &Viewport,
    shader: &S,
    opts: &DrawOptions,
    stats: &mut Stats,
) {
    let band = (fb.y0() as i32, (fb.y0() + fb.rows()) as i32 - 1);
    match setup_unchecked(v, opts.cull, opts.interp != Interp::Affine, vp, band) {
        Ok(tri) => {
            stats.rasterized += 1;
            // One piece covers at most 4096 x 4096 pixels: its u32 count is exact.
            let covered = raster::<S, N, DEPTH>(fb, &tri, shader, opts.interp);
            stats.pixels = stats.pixels.saturating_add(u64::from(covered));
        }
        Err(skip) => stats.count(skip),
    }
}

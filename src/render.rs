//! Draw calls: a mesh, a transform and a shader into a framebuffer, through
//! the stages in order — vertex, clip, set-up, span, shade, target.

use crate::clip::Polygon;
use crate::formats::PerspWeight;
use crate::mode::{AnyDepth, DepthMode, FloatVertices, Interpolation, VertexPath};
use crate::setup::{Bounds, Cull, Skip, bounds_inline, bounds_unchecked, setup_unchecked, weights};
use crate::span::{Interp, raster};
use crate::vertex::{
    CACHE, CacheView, Corners, VertexCache, VertexStage, Viewport, WinVertex, fan,
};
use crate::{Framebuffer, Mat4, Mesh, Shader};

/// Options of a draw call, fixed for all its triangles. `I` and `D` choose
/// the interpolation and the depth test at run time ([`Interp`],
/// [`AnyDepth`], the default) or by type ([`crate::mode`]'s markers, so that
/// only the chosen path is linked); `V` the vertex stage's arithmetic
/// ([`FloatVertices`], the default, or [`IntVertices`](crate::mode::IntVertices)
/// for cores without FPU).
///
/// ```
/// use fixel::mode::{DepthTest, IntVertices, Span16};
/// use fixel::{Cull, DrawOptions, Interp};
/// let runtime = DrawOptions::new(Interp::Span16, Cull::Back);
/// let fixed = DrawOptions { interp: Span16, cull: Cull::Back, depth: DepthTest, vertices: IntVertices };
/// assert_eq!(runtime.cull, fixed.cull);
/// assert_eq!(runtime.with_vertices(IntVertices).vertices, IntVertices);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DrawOptions<I = Interp, D = AnyDepth, V = FloatVertices> {
    /// How attributes are interpolated.
    pub interp: I,
    /// Which faces to skip.
    pub cull: Cull,
    /// Whether depth is tested and written.
    pub depth: D,
    /// The vertex stage's arithmetic.
    pub vertices: V,
}

/// Per-pixel perspective, no culling, depth whenever there is a buffer.
impl Default for DrawOptions {
    fn default() -> Self {
        DrawOptions::new(Interp::Perspective, Cull::None)
    }
}

impl DrawOptions {
    /// Options chosen at run time: `interp`, `cull`, and the depth test
    /// whenever the framebuffer has a depth buffer.
    pub const fn new(interp: Interp, cull: Cull) -> Self {
        DrawOptions {
            interp,
            cull,
            depth: AnyDepth,
            vertices: FloatVertices,
        }
    }
}

impl<I, D, V> DrawOptions<I, D, V> {
    /// The same options with the vertex stage's arithmetic `vertices`.
    ///
    /// ```
    /// use fixel::mode::IntVertices;
    /// use fixel::{Cull, DrawOptions, Interp};
    /// let opts = DrawOptions::new(Interp::Span16, Cull::Back).with_vertices(IntVertices);
    /// assert_eq!(opts.interp, Interp::Span16);
    /// ```
    pub fn with_vertices<W: VertexPath>(self, vertices: W) -> DrawOptions<I, D, W> {
        DrawOptions {
            interp: self.interp,
            cull: self.cull,
            depth: self.depth,
            vertices,
        }
    }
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
/// and counted in the returned [`Stats`]. Keeps a post-transform cache of
/// [`CACHE`] entries on its stack (2,600 bytes); [`draw_cached`] takes one
/// the caller owns instead.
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
pub fn draw<S, const N: usize, I: Interpolation, D: DepthMode, V: VertexPath>(
    fb: &mut Framebuffer<'_, S::Color>,
    mesh: &Mesh<'_>,
    mvp: &Mat4,
    shader: &S,
    opts: &DrawOptions<I, D, V>,
) -> Stats
where
    S: Shader<N>,
{
    let mut cache = VertexCache::<CACHE>::new();
    draw_triangles(fb, cache.view(), mesh, mvp, shader, opts, 0..mesh.len(), 0)
}

/// [`draw`] with the caller's post-transform cache, for small stacks: the
/// cache can live in a `static` or in the caller's state, and its size
/// `K` is the caller's choice (fewer entries transform shared vertices
/// more than once; the bits drawn are the same).
///
/// ```
/// use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
/// use fixel::mode::{DepthTest, FloatVertices, Span16};
/// use fixel::VertexCache;
/// use fixel::{Camera, Cull, DrawOptions, Flat, Framebuffer, MeshBuf, draw_cached};
///
/// let cube = MeshBuf::<24, 12>::cube().unwrap();
/// let mvp = Camera::look_at_perspective([2.0, 2.0, 4.0], [0.0; 3], [0.0, 1.0, 0.0], 60.0, 1.0, 0.5, 20.0)
///     .unwrap()
///     .view_projection();
/// let mut pixels = [Rgb565::BLACK; 64 * 64];
/// let mut depth = [0u16; 64 * 64];
/// let mut fb = Framebuffer::new(&mut pixels, 64, 64, 64).unwrap().with_depth(&mut depth).unwrap();
/// fb.clear(Rgb565::BLACK);
/// let mut cache = VertexCache::<32>::new();
/// // Depth on and 16-pixel spans, fixed by type: no other path is linked.
/// let opts = DrawOptions { interp: Span16, cull: Cull::Back, depth: DepthTest, vertices: FloatVertices };
/// let stats = draw_cached(&mut fb, &mut cache, &cube.mesh().unwrap(), &mvp, &Flat(Rgb565::RED), &opts);
/// assert!(stats.pixels > 500);
/// ```
pub fn draw_cached<
    S,
    const N: usize,
    I: Interpolation,
    D: DepthMode,
    V: VertexPath,
    const K: usize,
>(
    fb: &mut Framebuffer<'_, S::Color>,
    cache: &mut VertexCache<K>,
    mesh: &Mesh<'_>,
    mvp: &Mat4,
    shader: &S,
    opts: &DrawOptions<I, D, V>,
) -> Stats
where
    S: Shader<N>,
{
    draw_triangles(fb, cache.view(), mesh, mvp, shader, opts, 0..mesh.len(), 0)
}

/// Draws the listed triangles of `mesh`, in order; `frame` is the number
/// of the binning pass whose vertices `cache` may hold (0: none, so it is
/// emptied). Out of line, so that a caller's code holds a call, not the
/// pipeline's entry.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn draw_triangles<S, const N: usize, I, D, V>(
    fb: &mut Framebuffer<'_, S::Color>,
    cache: CacheView<'_>,
    mesh: &Mesh<'_>,
    mvp: &Mat4,
    shader: &S,
    opts: &DrawOptions<I, D, V>,
    triangles: impl Iterator<Item = usize>,
    frame: u32,
) -> Stats
where
    S: Shader<N>,
    I: Interpolation,
    D: DepthMode,
    V: VertexPath,
{
    let opts = DrawOptions {
        interp: opts.interp,
        cull: opts.cull,
        depth: (),
        vertices: opts.vertices,
    };
    match D::FIXED {
        Some(true) if !fb.has_depth() => Stats::default(),
        Some(true) => {
            draw_mesh::<S, N, I, V, true>(fb, cache, mesh, mvp, shader, &opts, triangles, frame)
        }
        Some(false) => {
            draw_mesh::<S, N, I, V, false>(fb, cache, mesh, mvp, shader, &opts, triangles, frame)
        }
        None if fb.has_depth() => {
            draw_mesh::<S, N, I, V, true>(fb, cache, mesh, mvp, shader, &opts, triangles, frame)
        }
        None => {
            draw_mesh::<S, N, I, V, false>(fb, cache, mesh, mvp, shader, &opts, triangles, frame)
        }
    }
}

/// The band's rows, as set-up wants them.
fn band_of<C: embedded_graphics_core::pixelcolor::PixelColor>(
    fb: &Framebuffer<'_, C>,
) -> (i32, i32) {
    (fb.y0() as i32, (fb.y0() + fb.rows()) as i32 - 1)
}

/// The per-triangle loop. Out of line: its code is shared by every caller
/// of one shader and mode, and its frame stays small.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn draw_mesh<S, const N: usize, I, V, const DEPTH: bool>(
    fb: &mut Framebuffer<'_, S::Color>,
    cache: CacheView<'_>,
    mesh: &Mesh<'_>,
    mvp: &Mat4,
    shader: &S,
    opts: &DrawOptions<I, (), V>,
    triangles: impl Iterator<Item = usize>,
    frame: u32,
) -> Stats
where
    S: Shader<N>,
    I: Interpolation,
    V: VertexPath,
{
    let (w, h) = (fb.width(), fb.screen_height());
    let mut stage = VertexStage::<V>::resume(mesh, mvp, w, h, cache, frame);
    let vp = *stage.viewport();
    let band = band_of(fb);
    let mut stats = Stats::default();
    for ti in triangles {
        let Some(idx) = mesh.indices_of(ti) else {
            continue;
        };
        stats.triangles += 1;
        let [a, b, c] = match stage.corners(idx) {
            Corners::Outside => {
                stats.clipped_away += 1;
                continue;
            }
            Corners::Clip(codes) => {
                clipped::<S, N, I, V, DEPTH>(
                    fb, &stage, mesh, idx, codes, shader, opts, &mut stats,
                );
                continue;
            }
            Corners::Window(w) => w,
        };
        // Skip culled, empty and off-band triangles before any varying is made.
        // (Inlined: the test reads the corners where the vertex cache put
        // them, M4 -0.9 insns/px; out of line in builds for size.)
        let p = [(a.x, a.y), (b.x, b.y), (c.x, c.y)];
        let bounds = if cfg!(fixel_small) {
            bounds_unchecked(p, opts.cull, &vp, band)
        } else {
            bounds_inline(p, opts.cull, &vp, band)
        };
        let bounds = match bounds {
            Ok(bounds) => bounds,
            Err(skip) => {
                stats.count(skip);
                continue;
            }
        };
        let var = varyings(shader, mesh, idx);
        let (a, b, c) = (a.with(var[0]), b.with(var[1]), c.with(var[2]));
        piece::<S, N, I, V, DEPTH>(fb, [&a, &b, &c], bounds, shader, opts.interp, &mut stats);
    }
    stats
}

/// The shader's varyings at the corners `idx` of `mesh`. Out of line: the
/// corners (72 bytes) live on the stack only while the shader reads them.
#[inline(never)]
fn varyings<S: Shader<N>, const N: usize>(
    shader: &S,
    mesh: &Mesh<'_>,
    idx: [u16; 3],
) -> [[i32; N]; 3] {
    if N == 0 {
        [[0; N]; 3]
    } else {
        shader.triangle(&mesh.corners_of(idx))
    }
}

/// A triangle with a corner outside the clip planes: clipped in
/// homogeneous space, each piece divided and drawn as a fan. Out of line
/// (and its buffers off the main loop's stack frame): few triangles need it.
#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn clipped<S: Shader<N>, const N: usize, I: Interpolation, V: VertexPath, const DEPTH: bool>(
    fb: &mut Framebuffer<'_, S::Color>,
    stage: &VertexStage<'_, '_, V>,
    mesh: &Mesh<'_>,
    idx: [u16; 3],
    codes: [u8; 3],
    shader: &S,
    opts: &DrawOptions<I, (), V>,
    stats: &mut Stats,
) {
    let mut poly = Polygon::new();
    if !stage.clip(idx, codes, varyings(shader, mesh, idx), &mut poly) {
        stats.clipped_away += 1;
        return;
    }
    fan_pieces::<S, N, I, V, DEPTH>(fb, &poly, stage.viewport(), shader, opts, stats);
}

/// Draws a clipped polygon as a fan ([`fan`]), each piece whose bounds
/// pass set up and rasterized.
#[inline(never)]
fn fan_pieces<S: Shader<N>, const N: usize, I: Interpolation, V: VertexPath, const DEPTH: bool>(
    fb: &mut Framebuffer<'_, S::Color>,
    poly: &Polygon<N, V::Clip>,
    vp: &Viewport,
    shader: &S,
    opts: &DrawOptions<I, (), V>,
    stats: &mut Stats,
) {
    let band = band_of(fb);
    let divided = fan::<N, V>(poly, vp, |[a, b, c]| {
        let p = [(a.x, a.y), (b.x, b.y), (c.x, c.y)];
        match bounds_unchecked(p, opts.cull, vp, band) {
            Ok(bounds) => {
                piece::<S, N, I, V, DEPTH>(fb, [a, b, c], bounds, shader, opts.interp, stats)
            }
            Err(skip) => stats.count(skip),
        }
    });
    if !divided {
        stats.clipped_away += 1;
    }
}

/// Sets up and rasterizes one triangle (or one piece of a clipped one)
/// whose bounds passed: the corners' perspective weights are the vertex
/// path's (one call); set-up and spans, in [`set_up_and_draw`], are one
/// copy for both paths.
#[inline(always)]
fn piece<S: Shader<N>, const N: usize, I: Interpolation, V: VertexPath, const DEPTH: bool>(
    fb: &mut Framebuffer<'_, S::Color>,
    v: [&WinVertex<N>; 3],
    bounds: Bounds,
    shader: &S,
    interp: I,
    stats: &mut Stats,
) {
    let w = weights::<N, V>(v, interp.get() != Interp::Affine);
    set_up_and_draw::<S, N, I, DEPTH>(fb, v, w, bounds, shader, interp, stats);
}

/// Set-up and the spans of one piece with its weights `w`.
fn set_up_and_draw<S: Shader<N>, const N: usize, I: Interpolation, const DEPTH: bool>(
    fb: &mut Framebuffer<'_, S::Color>,
    v: [&WinVertex<N>; 3],
    w: [PerspWeight; 3],
    bounds: Bounds,
    shader: &S,
    interp: I,
    stats: &mut Stats,
) {
    let tri = setup_unchecked(v, bounds, w);
    stats.rasterized += 1;
    // One piece covers at most 4096 x 4096 pixels: its u32 count is exact.
    let covered = raster::<S, N, DEPTH, I>(fb, &tri, shader, interp);
    stats.pixels = stats.pixels.saturating_add(u64::from(covered));
}

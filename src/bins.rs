//! Binning for band rendering: which triangles touch which band of rows.
//!
//! Drawing a 320x240 screen as fifteen 320x16 bands through one small
//! buffer repeats the draw call per band. [`Bins`] runs the vertex stage
//! once per frame, sorts the triangles into per-band lists (a triangle
//! that spans several bands is listed in each), and [`draw_binned`] then
//! walks only the triangles of the band being drawn; with the caller's
//! cache ([`Bins::new_cached`], [`draw_binned_cached`]) the bands reuse the
//! binning's vertices. The image is bit-identical to drawing every
//! triangle.

use crate::clip::Polygon;
use crate::mode::{DepthMode, Interpolation, VertexPath};
use crate::render::{DrawOptions, Stats, draw_triangles};
use crate::setup::{Cull, bounds_inline, bounds_unchecked};
use crate::target::MAX_SCREEN;
use crate::vertex::{CACHE, CacheView, Corners, VertexCache, VertexStage, fan};
use crate::{Error, Framebuffer, Mat4, Mesh, Shader};

/// Per-band triangle lists of one draw call, in caller-supplied storage,
/// for up to `B` bands.
///
/// ```
/// use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
/// use fixel::{Bins, Camera, DrawOptions, Flat, Framebuffer, MeshBuf, draw_binned};
///
/// let cube = MeshBuf::<24, 12>::cube().unwrap();
/// let mesh = cube.mesh().unwrap();
/// let mvp = Camera::look_at_perspective([2.0, 2.0, 4.0], [0.0; 3], [0.0, 1.0, 0.0], 60.0, 4.0 / 3.0, 0.5, 20.0)
///     .unwrap()
///     .view_projection();
/// let opts = DrawOptions::default();
/// let mut storage = [0u16; 256];
/// let bins = Bins::<15>::new(&mut storage, &mesh, &mvp, &opts, 320, 240, 16).unwrap();
/// let mut band = [Rgb565::BLACK; 320 * 16];
/// for y0 in (0..240).step_by(16) {
///     let mut fb = Framebuffer::band(&mut band, 320, 240, 320, y0, 16).unwrap();
///     fb.clear(Rgb565::BLACK);
///     draw_binned(&mut fb, &mesh, &mvp, &Flat(Rgb565::RED), &opts, &bins);
///     // ... send the band to the display
/// }
/// ```
#[derive(Debug)]
pub struct Bins<'s, const B: usize> {
    list: &'s [u16],
    /// End of band `k`'s list in `list` (its start is the previous end).
    ends: [u32; B],
    band_rows: usize,
    bands: usize,
    /// The frame number the binning gave the caller's cache (0: its own).
    frame: u32,
}

impl<'s, const B: usize> Bins<'s, B> {
    /// Bins the triangles of `mesh` under `mvp` (and `opts.cull`) for a
    /// `width x height` screen drawn in bands of `band_rows`. Fails if a
    /// size is zero or `width` or `height` is past
    /// [`MAX_SCREEN`] (as [`Framebuffer`] does),
    /// the screen needs more than `B` bands, the mesh has more than 65536
    /// triangles, or `storage` cannot hold the lists ([`bin_storage_len`]
    /// entries always can). Keeps a post-transform cache of
    /// [`CACHE`] entries on its stack (2,600 bytes); [`Bins::new_cached`]
    /// takes one the caller owns, whose vertices the bands' draws can then
    /// reuse ([`draw_binned_cached`]).
    pub fn new<I: Interpolation, D: DepthMode, V: VertexPath>(
        storage: &'s mut [u16],
        mesh: &Mesh<'_>,
        mvp: &Mat4,
        opts: &DrawOptions<I, D, V>,
        width: usize,
        height: usize,
        band_rows: usize,
    ) -> Result<Self, Error> {
        let mut cache = VertexCache::<CACHE>::new();
        let mut bins = Self::new_cached(
            storage, &mut cache, mesh, mvp, opts, width, height, band_rows,
        )?;
        // (Its cache is gone with this call: nothing for the draws to reuse.)
        bins.frame = 0;
        Ok(bins)
    }

    /// [`Bins::new`] with the caller's post-transform cache (see
    /// [`draw_cached`](crate::draw_cached)): the same lists.
    ///
    /// ```
    /// use fixel::VertexCache;
    /// use fixel::{Bins, Camera, DrawOptions, MeshBuf};
    /// let cube = MeshBuf::<24, 12>::cube().unwrap();
    /// let mvp = Camera::look_at_perspective([2.0, 2.0, 4.0], [0.0; 3], [0.0, 1.0, 0.0], 60.0, 4.0 / 3.0, 0.5, 20.0)
    ///     .unwrap()
    ///     .view_projection();
    /// let (mut a, mut b) = ([0u16; 256], [0u16; 256]);
    /// let mut cache = VertexCache::<16>::new();
    /// let opts = DrawOptions::default();
    /// let mine = Bins::<15>::new_cached(&mut a, &mut cache, &cube.mesh().unwrap(), &mvp, &opts, 320, 240, 16).unwrap();
    /// let theirs = Bins::<15>::new(&mut b, &cube.mesh().unwrap(), &mvp, &opts, 320, 240, 16).unwrap();
    /// assert!((0..15).all(|k| mine.band(k) == theirs.band(k)));
    /// ```
    #[allow(clippy::too_many_arguments)]
    pub fn new_cached<I: Interpolation, D: DepthMode, V: VertexPath, const K: usize>(
        storage: &'s mut [u16],
        cache: &mut VertexCache<K>,
        mesh: &Mesh<'_>,
        mvp: &Mat4,
        opts: &DrawOptions<I, D, V>,
        width: usize,
        height: usize,
        band_rows: usize,
    ) -> Result<Self, Error> {
        let cull = opts.cull;
        Self::bin::<V>(
            storage,
            cache.view(),
            mesh,
            mvp,
            cull,
            width,
            height,
            band_rows,
        )
    }

    /// [`Bins::new_cached`] over a cache of any size: one copy per vertex path.
    #[allow(clippy::too_many_arguments)]
    fn bin<V: VertexPath>(
        storage: &'s mut [u16],
        cache: CacheView<'_>,
        mesh: &Mesh<'_>,
        mvp: &Mat4,
        cull: Cull,
        width: usize,
        height: usize,
        band_rows: usize,
    ) -> Result<Self, Error> {
        if width == 0 || height == 0 || band_rows == 0 {
            return Err(Error::ZeroSize);
        }
        if width > MAX_SCREEN || height > MAX_SCREEN {
            return Err(Error::TooLarge { max: MAX_SCREEN });
        }
        let bands = height.div_ceil(band_rows);
        if bands > B {
            return Err(Error::Capacity {
                what: "bands",
                needed: bands,
                capacity: B,
            });
        }
        if mesh.len() > 1 << 16 {
            return Err(Error::Capacity {
                what: "binned triangles",
                needed: mesh.len(),
                capacity: 1 << 16,
            });
        }
        let (mut stage, frame) = VertexStage::<V>::for_frame(mesh, mvp, width, height, cache);
        // The first pass keeps each triangle's bands, packed in one entry,
        // at the end of the storage (when there are at most 256 bands and
        // the storage has room), so that the second pass need not find
        // them again.
        let n = mesh.len();
        let stash_at = storage.len().checked_sub(n).filter(|_| bands <= 256);
        let mut counts = [0u32; B];
        for t in 0..n {
            let range = band_range(&mut stage, mesh, t, cull, height, band_rows);
            if let Some((b0, b1)) = range {
                for c in counts.get_mut(b0..=b1).unwrap_or_default() {
                    *c += 1;
                }
            }
            if let Some(slot) = stash_at.and_then(|at| storage.get_mut(at + t)) {
                *slot = pack_bands(range);
            }
        }
        let total: u32 = counts.iter().sum();
        if total as usize > storage.len() {
            return Err(Error::Capacity {
                what: "bin storage",
                needed: total as usize,
                capacity: storage.len(),
            });
        }
        let mut ends = [0u32; B];
        let mut fill = [0u32; B];
        let mut acc = 0;
        for k in 0..B {
            fill[k] = acc;
            acc += counts[k];
            ends[k] = acc;
        }
        // The list fills entries below `total`: the stash is intact while
        // it lies at or above.
        let stash_at = stash_at.filter(|&at| total as usize <= at);
        for t in 0..n {
            let range = match stash_at.and_then(|at| storage.get(at + t)) {
                Some(&packed) => unpack_bands(packed),
                None => band_range(&mut stage, mesh, t, cull, height, band_rows),
            };
            if let Some((b0, b1)) = range {
                for f in fill.get_mut(b0..=b1).unwrap_or_default() {
                    if let Some(slot) = storage.get_mut(*f as usize) {
                        *slot = t as u16;
                    }
                    *f += 1;
                }
            }
        }
        Ok(Bins {
            list: storage,
            ends,
            band_rows,
            bands,
            frame,
        })
    }

    /// The triangles that touch band `k` (rows `k * band_rows ..`).
    pub fn band(&self, k: usize) -> &[u16] {
        if k >= self.bands.min(B) {
            return &[];
        }
        let start = if k == 0 { 0 } else { self.ends[k - 1] } as usize;
        self.list.get(start..self.ends[k] as usize).unwrap_or(&[])
    }

    /// Rows per band.
    pub fn band_rows(&self) -> usize {
        self.band_rows
    }

    /// Number of bands.
    pub fn bands(&self) -> usize {
        self.bands
    }
}

/// Storage ([`u16`] entries) that always suffices for [`Bins::new`]:
/// every triangle listed in every band, `triangles * bands` with `bands =
/// ceil(height / band_rows)` (saturating; a `const fn`, so it can size a
/// `static` array). Triangles are listed only in the bands their rows
/// touch, so a typical mesh needs far less (the firmware's `sphere_floor`
/// about 2.3 entries per triangle for fifteen 16-row bands): this is the
/// bound that cannot fail, whatever the camera.
///
/// ```
/// use fixel::{band_count, bin_storage_len};
/// use fixel::{Bins, Camera, DrawOptions, MeshBuf};
///
/// const BANDS: usize = band_count(240, 16); // 15
/// let mut storage = [0u16; bin_storage_len(12, BANDS)]; // a static in firmware
/// assert_eq!(storage.len(), 12 * 15);
///
/// let cube = MeshBuf::<24, 12>::cube().unwrap();
/// let mvp = Camera::look_at_perspective([0.0, 0.0, 2.5], [0.0; 3], [0.0, 1.0, 0.0], 90.0, 4.0 / 3.0, 0.5, 20.0)
///     .unwrap()
///     .view_projection();
/// let bins = Bins::<BANDS>::new(&mut storage, &cube.mesh().unwrap(), &mvp, &DrawOptions::default(), 320, 240, 16);
/// assert!(bins.is_ok());
/// ```
pub const fn bin_storage_len(triangles: usize, bands: usize) -> usize {
    triangles.saturating_mul(bands)
}

/// Number of bands of `band_rows` rows a screen `height` rows high is drawn
/// in: `ceil(height / band_rows)` (0 if `band_rows` is 0).
///
/// ```
/// assert_eq!(fixel::band_count(240, 16), 15);
/// assert_eq!(fixel::band_count(241, 16), 16);
/// ```
pub const fn band_count(height: usize, band_rows: usize) -> usize {
    if band_rows == 0 {
        0
    } else {
        height.div_ceil(band_rows)
    }
}

/// A triangle's bands (both under 256) in one entry; `None` as the
/// impossible range (255, 0).
fn pack_bands(range: Option<(usize, usize)>) -> u16 {
    match range {
        Some((b0, b1)) => (b0 as u16 & 0xFF) | (b1 as u16) << 8,
        None => 0x00FF,
    }
}

/// The bands [`pack_bands`] packed.
fn unpack_bands(packed: u16) -> Option<(usize, usize)> {
    let (b0, b1) = (usize::from(packed & 0xFF), usize::from(packed >> 8));
    (b0 <= b1).then_some((b0, b1))
}

/// The bands a triangle may touch, or `None` if it surely draws nothing
/// (outside one clip plane, culled, or covering no pixel row). A triangle
/// that needs clipping is clipped here as the draw will clip it, and given
/// the bands of its pieces' rows.
fn band_range<V: VertexPath>(
    stage: &mut VertexStage<'_, '_, V>,
    mesh: &Mesh<'_>,
    t: usize,
    cull: Cull,
    height: usize,
    band_rows: usize,
) -> Option<(usize, usize)> {
    let idx = mesh.indices_of(t)?;
    let last = height.div_ceil(band_rows) - 1;
    // The set-up's own test, on the whole screen: the same rows it will walk.
    let vp = *stage.viewport();
    let screen = (0, height as i32 - 1);
    let (first, last_row) = match stage.corners(idx) {
        Corners::Outside => return None,
        Corners::Clip(codes) => clipped_rows(stage, idx, codes, cull, screen)?,
        Corners::Window([a, b, c]) => {
            // (Inlined as in the draw loop, but in builds for size.)
            let p = [(a.x, a.y), (b.x, b.y), (c.x, c.y)];
            let bounds = if cfg!(fixel_small) {
                bounds_unchecked(p, cull, &vp, screen)
            } else {
                bounds_inline(p, cull, &vp, screen)
            };
            bounds.ok()?.rows
        }
    };
    Some((
        first as usize / band_rows,
        (last_row as usize / band_rows).min(last),
    ))
}

/// The rows the pieces of a clipped triangle cover (the render stage's
/// clipping and fan, on positions alone: the same bits), or `None`.
#[inline(never)]
fn clipped_rows<V: VertexPath>(
    stage: &VertexStage<'_, '_, V>,
    idx: [u16; 3],
    codes: [u8; 3],
    cull: Cull,
    screen: (i32, i32),
) -> Option<(i32, i32)> {
    let mut poly: Polygon<0, V::Clip> = Polygon::new();
    if !stage.clip(idx, codes, [[]; 3], &mut poly) {
        return None;
    }
    let vp = *stage.viewport();
    // (A polygon with a corner that does not divide hands over no piece.)
    let mut rows: Option<(i32, i32)> = None;
    fan::<0, V>(&poly, &vp, |[a, b, c]| {
        let p = [(a.x, a.y), (b.x, b.y), (c.x, c.y)];
        if let Ok(bounds) = bounds_unchecked(p, cull, &vp, screen) {
            let (lo, hi) = bounds.rows;
            rows = Some(rows.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
        }
    });
    rows
}

/// Draws the triangles of `bins` that touch the band `fb` covers. A band
/// that does not line up with the bins' bands falls back to every triangle,
/// so the result is always the same as [`draw`](crate::draw). Keeps a
/// post-transform cache on its stack, as `draw` does;
/// [`draw_binned_cached`] takes the caller's.
pub fn draw_binned<
    S,
    const N: usize,
    const B: usize,
    I: Interpolation,
    D: DepthMode,
    V: VertexPath,
>(
    fb: &mut Framebuffer<'_, S::Color>,
    mesh: &Mesh<'_>,
    mvp: &Mat4,
    shader: &S,
    opts: &DrawOptions<I, D, V>,
    bins: &Bins<'_, B>,
) -> Stats
where
    S: Shader<N>,
{
    let mut cache = VertexCache::<CACHE>::new();
    draw_binned_cached(fb, &mut cache, mesh, mvp, shader, opts, bins)
}

/// [`draw_binned`] with the caller's post-transform cache (see
/// [`draw_cached`](crate::draw_cached)): the same bits. Given the cache
/// that made `bins` ([`Bins::new_cached`], the same mesh, matrix and
/// screen, no other draw with it since), it keeps the vertices the binning
/// transformed instead of emptying the cache, so with an entry per vertex
/// of the mesh (one cache per mesh) a frame of bands transforms each
/// vertex once.
///
/// ```
/// use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
/// use fixel::draw_binned_cached;
/// use fixel::VertexCache;
/// use fixel::{Bins, Camera, DrawOptions, Flat, Framebuffer, MeshBuf};
///
/// let cube = MeshBuf::<24, 12>::cube().unwrap();
/// let mesh = cube.mesh().unwrap();
/// let mvp = Camera::look_at_perspective([2.0, 2.0, 4.0], [0.0; 3], [0.0, 1.0, 0.0], 60.0, 4.0 / 3.0, 0.5, 20.0)
///     .unwrap()
///     .view_projection();
/// let opts = DrawOptions::default();
/// let mut cache = VertexCache::<32>::new(); // a static in firmware
/// let mut storage = [0u16; 256];
/// let bins = Bins::<15>::new_cached(&mut storage, &mut cache, &mesh, &mvp, &opts, 320, 240, 16).unwrap();
/// let mut band = [Rgb565::BLACK; 320 * 16];
/// let mut fb = Framebuffer::band(&mut band, 320, 240, 320, 112, 16).unwrap();
/// let stats = draw_binned_cached(&mut fb, &mut cache, &mesh, &mvp, &Flat(Rgb565::RED), &opts, &bins);
/// assert!(stats.pixels > 0);
/// ```
pub fn draw_binned_cached<S, const N: usize, const B: usize, I, D, V, const K: usize>(
    fb: &mut Framebuffer<'_, S::Color>,
    cache: &mut VertexCache<K>,
    mesh: &Mesh<'_>,
    mvp: &Mat4,
    shader: &S,
    opts: &DrawOptions<I, D, V>,
    bins: &Bins<'_, B>,
) -> Stats
where
    S: Shader<N>,
    I: Interpolation,
    D: DepthMode,
    V: VertexPath,
{
    let (y0, rows) = (fb.y0(), fb.rows());
    let aligned = y0 % bins.band_rows == 0 && rows <= bins.band_rows;
    if !aligned {
        return draw_triangles(fb, cache.view(), mesh, mvp, shader, opts, 0..mesh.len(), 0);
    }
    let list = bins.band(y0 / bins.band_rows);
    draw_triangles(
        fb,
        cache.view(),
        mesh,
        mvp,
        shader,
        opts,
        list.iter().map(|&t| usize::from(t)),
        bins.frame,
    )
}

//! fuzz: a seeded random driver of fixel's public API.
//!
//! Every iteration draws a random scene (mesh with ordinary and extreme
//! coordinates, random or singular matrices, every shader and interpolation
//! mode, depth on and off, framebuffers from 1x1 to 2000x3 and 4096x1 with
//! odd strides) and checks:
//!
//! * guards: the framebuffer and depth slices sit inside larger buffers of
//!   sentinel cells, and everything outside the declared rectangle (guard
//!   cells before and after, stride padding, slack at the end of a longer
//!   slice) must be untouched after drawing;
//! * varyings within their corners: a probe shader checks every pixel's
//!   interpolated varyings against the min/max of its triangle's corner
//!   values, with a tolerance of `range / 2^12 + 8` units (`range` =
//!   max - min of that varying over the three corners; see [`PROBE_REL`]);
//! * `draw_binned` (bands through [`Bins`], aligned and not) and `draw` on
//!   bands equal the full frame bit for bit, and their pixel counts add up;
//!   the bins made with no cache of the caller's, with one per transform
//!   (the bands reuse the binning's vertices; `draw_cached` in between
//!   empties it) or with one shared by all transforms;
//! * the embedded-graphics overlay (fill_solid, fill_contiguous, draw_iter)
//!   drawn into every band assembles into the full frame's;
//! * both vertex paths: each scene draws with `FloatVertices` or
//!   `IntVertices` (half and half), binned and drawn with the same;
//! * determinism: every fourth iteration is run twice and must give the
//!   same bits (and `--iters N` prints a digest of all bits, to compare
//!   across runs and machines);
//! * constructors and helpers fed extreme values (0, -0, subnormals, 1e30,
//!   f32::MAX, NaN, inf, huge and odd sizes): no panic, and whatever they
//!   accept satisfies its documented invariants.
//!
//! Build it with `--profile fuzz` (overflow checks and debug assertions on)
//! so an arithmetic overflow anywhere in the core is a finding. A finding
//! prints the seed and iteration that reproduce it (`--seed S --iter I`) and
//! exits with status 1.
//!
//! ```text
//! cargo run --profile fuzz -p fixel-host-tests --bin fuzz -- --seconds 60 [--seed S]
//! cargo run --profile fuzz -p fixel-host-tests --bin fuzz -- --seed S --iter I   # one iteration
//! cargo run --profile fuzz -p fixel-host-tests --bin fuzz -- --seed S --iters N  # digest of N
//! ```

// `!(x > 0.0)` reads "not positive, NaN included", as in the core.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use embedded_graphics_core::Pixel;
use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{Point, Size};
use embedded_graphics_core::pixelcolor::{Gray8, GrayColor, PixelColor, Rgb565, Rgb888, RgbColor};
use embedded_graphics_core::primitives::Rectangle;
use fixel::bin_storage_len;
use fixel::material::{
    Bilinear, Hermite, Marble, Modulated, NOISE_16, Nearest, NoiseShader, Origin, Sampler,
    SmoothStripes, SphereMap, Stripes, Texture, Textured, Unfiltered, ValueNoise, Volume,
    VolumeSampler, VolumeShader, Wrap,
};
use fixel::mode::IntVertices;
use fixel::{
    Bins, Camera, Corner, Cull, DrawOptions, Flat, Framebuffer, Interp, Mat4, Mesh, MeshBuf,
    Shader, Stats, VertexCache, VertexColor, draw, draw_binned, draw_binned_cached, draw_cached,
};
use fixel::{DEPTH_FAR, MAX_SCREEN};

use fixel_host_tests::rng::Rng;

/// The generator of one iteration: the seed mixed with the iteration.
fn rng_for_iteration(seed: u64, iter: u64) -> Rng {
    let mut r = Rng(seed ^ iter.wrapping_mul(0xd1b5_4a32_d192_ed03));
    r.next();
    r
}

/// The fuzzer's own draws on top of [`Rng`].
trait Draws {
    /// A finite value: mostly ordinary, sometimes extreme.
    fn finite(&mut self, scale: f32) -> f32;
    /// Any value, NaN and infinities included.
    fn any_f32(&mut self) -> f32;
    /// A size: small, at a limit, or huge.
    fn size(&mut self) -> usize;
}

impl Draws for Rng {
    fn finite(&mut self, scale: f32) -> f32 {
        match self.below(16) {
            0 => self.pick(&EXTREME_FINITE),
            1 => -self.pick(&EXTREME_FINITE),
            2 => self.f32_in(-1.0e7, 1.0e7),
            _ => self.f32_in(-scale, scale),
        }
    }
    fn any_f32(&mut self) -> f32 {
        match self.below(8) {
            0 => self.pick(&NON_FINITE),
            1 => f32::from_bits(self.next() as u32),
            _ => self.finite(4.0),
        }
    }
    fn size(&mut self) -> usize {
        match self.below(10) {
            0 => self.pick(&HUGE_SIZES),
            1 => self.pick(&[0, 1, 4095, 4096, 4097, 16384, 16385]),
            _ => self.usize_in(0, 40),
        }
    }
}

const EXTREME_FINITE: [f32; 12] = [
    0.0,
    -0.0,
    1.0e-45,
    1.0e-40,
    f32::MIN_POSITIVE,
    1.0e-6,
    1.0e6,
    1.0e12,
    1.0e30,
    3.0e38,
    f32::MAX,
    65536.0,
];
const NON_FINITE: [f32; 3] = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY];
const HUGE_SIZES: [usize; 7] = [
    1 << 31,
    (1 << 31) + 1,
    1 << 32,
    1 << 63,
    usize::MAX,
    usize::MAX / 2,
    100_000,
];
const MODES: [Interp; 5] = Interp::ALL;
/// Probe tolerance: a varying may leave the min/max of its corners by
/// `range >> PROBE_REL` plus [`PROBE_ABS`] units (rounding of the
/// fixed-point planes and of the perspective divide).
const PROBE_REL: u32 = 12;
const PROBE_ABS: i64 = 8;
/// Probe varyings are clamped to `+-PROBE_CLAMP`, so corners differ by at
/// most 2e9, under the 2^31 the shader contract allows.
const PROBE_CLAMP: f64 = 1.0e9;
/// Bands at most (the bins' capacity).
const MAX_BANDS: usize = 64;
/// Entries of the fuzzer's post-transform caches (meshes have more
/// vertices or fewer: some kept, some transformed again).
const FUZZ_CACHE: usize = 64;

type Check = Result<(), String>;

macro_rules! ensure {
    ($cond:expr, $($fmt:tt)*) => {
        if !$cond {
            return Err(format!($($fmt)*));
        }
    };
}

// ---------------------------------------------------------------------------
// Scenes

/// A mesh's tables, owned.
struct Tables {
    positions: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    colors: Vec<[u8; 3]>,
    triangles: Vec<[u16; 3]>,
}

impl Tables {
    fn mesh(&self) -> Mesh<'_> {
        Mesh::new(&self.positions, &self.triangles)
            .and_then(|m| m.with_uvs(&self.uvs))
            .and_then(|m| m.with_colors(&self.colors))
            .expect("fuzz tables are valid")
    }
}

fn random_tables(r: &mut Rng) -> Tables {
    let (positions, triangles) = match r.below(8) {
        0 => {
            let m = MeshBuf::<24, 12>::cube().expect("cube");
            (m.positions.to_vec(), m.triangles.to_vec())
        }
        1 => {
            let n = r.usize_in(1, 6) as u16;
            let m = MeshBuf::<49, 72>::grid(
                n,
                n,
                [r.finite(3.0), r.finite(3.0)],
                [r.finite(3.0), r.finite(3.0)],
                r.finite(2.0),
                [1.0, 1.0],
            )
            .expect("grid");
            if m.mesh().is_err() {
                // Extreme corners: (max - min) overflowed, and Mesh::new says so.
                let pos = m.positions.iter().flatten().all(|v| v.is_finite());
                assert!(!pos, "grid mesh refused with finite positions");
                let m = MeshBuf::<24, 12>::cube().expect("cube");
                (m.positions.to_vec(), m.triangles.to_vec())
            } else {
                (m.positions.to_vec(), m.triangles.to_vec())
            }
        }
        2 => {
            let m = MeshBuf::<{ 9 * 5 }, 64>::uv_sphere(8, 4).expect("sphere");
            (m.positions.to_vec(), m.triangles.to_vec())
        }
        _ => {
            let nv = r.usize_in(1, 24);
            let scale = r.pick(&[1.0, 3.0, 50.0, 1.0e4]);
            let positions: Vec<[f32; 3]> = (0..nv)
                .map(|_| [r.finite(scale), r.finite(scale), r.finite(scale)])
                .collect();
            let nt = r.usize_in(0, 40);
            let triangles = (0..nt)
                .map(|_| {
                    let mut t = [0u16; 3];
                    for i in &mut t {
                        *i = r.below(nv as u64) as u16;
                    }
                    t
                })
                .collect();
            (positions, triangles)
        }
    };
    let uv_scale = r.pick(&[1.0, 4.0, 1000.0, 3.0e4]);
    let base = if r.chance(1, 8) {
        [r.finite(1.0e6), r.finite(1.0e6)]
    } else {
        [0.0, 0.0]
    };
    let uvs = positions
        .iter()
        .map(|_| {
            let m = f64::from(f32::MAX);
            let mut uv = |b: f32| (f64::from(b) + f64::from(r.finite(uv_scale))).clamp(-m, m);
            [uv(base[0]) as f32, uv(base[1]) as f32]
        })
        .collect();
    let colors = positions
        .iter()
        .map(|_| [r.next() as u8, r.next() as u8, r.next() as u8])
        .collect();
    Tables {
        positions,
        uvs,
        colors,
        triangles,
    }
}

/// A transform: a camera (mostly), identity, a pixel-space map, a random
/// matrix with extreme entries, or a singular one.
fn random_mvp(r: &mut Rng) -> Mat4 {
    match r.below(12) {
        0 => Mat4::IDENTITY,
        1 => {
            let mut m = Mat4 {
                cols: [[0.0; 4]; 4],
            };
            for c in &mut m.cols {
                for v in c.iter_mut() {
                    *v = r.any_f32();
                }
            }
            m
        }
        2 => {
            // Singular: a rank-1 matrix, a zero row or column, or all zero.
            let mut m = sane_camera(r);
            match r.below(4) {
                0 => {
                    m = Mat4 {
                        cols: [[0.0; 4]; 4],
                    }
                }
                1 => {
                    let k = r.below(4) as usize;
                    for c in &mut m.cols {
                        c[k] = 0.0;
                    }
                }
                2 => m.cols[r.below(4) as usize] = [0.0; 4],
                _ => {
                    let (a, b) = ([r.finite(2.0); 4], [r.finite(2.0); 4]);
                    m.cols = core::array::from_fn(|c| core::array::from_fn(|k| a[k] * b[c]));
                }
            }
            m
        }
        3 => {
            // Model transforms with extreme factors.
            let s = [r.finite(4.0), r.finite(4.0), r.finite(4.0)];
            let t = [r.finite(10.0), r.finite(10.0), r.finite(10.0)];
            sane_camera(r)
                .mul(&Mat4::translate(t))
                .mul(&Mat4::rotate_y(r.any_f32()))
                .mul(&Mat4::rotate_x(r.f32_in(-7.0, 7.0)))
                .mul(&Mat4::scale(s))
        }
        4 => {
            // A random camera with extreme parameters; fall back if refused.
            let v3 = |r: &mut Rng| [r.any_f32(), r.any_f32(), r.any_f32()];
            let (eye, target, up) = (v3(r), v3(r), v3(r));
            let p = [r.any_f32(), r.any_f32(), r.any_f32(), r.any_f32()];
            match Camera::look_at_perspective(eye, target, up, p[0], p[1], p[2], p[3]) {
                Ok(c) => c.view_projection(),
                Err(_) => sane_camera(r),
            }
        }
        _ => sane_camera(r)
            .mul(&Mat4::rotate_y(r.f32_in(0.0, 7.0)))
            .mul(&Mat4::rotate_x(r.f32_in(0.0, 7.0))),
    }
}

fn sane_camera(r: &mut Rng) -> Mat4 {
    let yaw = r.f32_in(0.0, std::f32::consts::TAU);
    let pitch = r.f32_in(-1.4, 1.4);
    let dist = r.pick(&[0.02, 0.5, 2.0, 4.0, 8.0, 100.0]);
    let eye = [
        dist * pitch.cos() * yaw.sin(),
        dist * pitch.sin(),
        dist * pitch.cos() * yaw.cos(),
    ];
    let near = r.pick(&[1.0e-4, 0.01, 0.1, 0.5]);
    let far = r.pick(&[2.0, 50.0, 1.0e4, 1.0e30]);
    let fovy = r.pick(&[1.0e-3, 20.0, 60.0, 120.0, 179.0]);
    let aspect = r.pick(&[1.0e-3, 0.5, 1.33, 20.0]);
    Camera::look_at_perspective(eye, [0.0; 3], [0.0, 1.0, 0.0], fovy, aspect, near, far)
        .map(|c| c.view_projection())
        .unwrap_or(Mat4::IDENTITY)
}

/// Screen width and height: mostly small, sometimes long and thin.
fn random_screen(r: &mut Rng) -> (usize, usize) {
    match r.below(16) {
        0 => (2000, 3),
        1 => (3, 2000),
        2 => (MAX_SCREEN, 1),
        3 => (1, MAX_SCREEN),
        4 => (1, 1),
        5 => (r.usize_in(200, 400), r.usize_in(100, 240)),
        _ => (r.usize_in(1, 64), r.usize_in(1, 64)),
    }
}

// ---------------------------------------------------------------------------
// Guarded buffers

const GUARD: usize = 19;

/// A slice of `len` cells with [`GUARD`] sentinel cells on each side.
struct Guarded<T> {
    buf: Vec<T>,
    len: usize,
    sentinel: T,
}

impl<T: Copy + PartialEq + core::fmt::Debug> Guarded<T> {
    fn new(len: usize, sentinel: T) -> Self {
        Guarded {
            buf: vec![sentinel; GUARD + len + GUARD],
            len,
            sentinel,
        }
    }
    fn slice(&mut self) -> &mut [T] {
        &mut self.buf[GUARD..GUARD + self.len]
    }
    fn get(&self, i: usize) -> T {
        self.buf[GUARD + i]
    }
    /// Every cell outside `inside` (indices into the slice) still holds the sentinel.
    fn check(&self, what: &str, inside: impl Fn(usize) -> bool) -> Check {
        for (k, &v) in self.buf.iter().enumerate() {
            let inner = k >= GUARD && k - GUARD < self.len && inside(k - GUARD);
            ensure!(
                inner || v == self.sentinel,
                "{what}: cell {} (slice index {}) written outside the rectangle: {v:?}",
                k,
                k as i64 - GUARD as i64
            );
        }
        Ok(())
    }
}

/// A band's memory: pixels (stride `stride`, `slack` extra cells) and depth
/// (`width * rows` plus slack), both guarded.
struct Target<C> {
    px: Guarded<C>,
    depth: Guarded<u16>,
    width: usize,
    stride: usize,
    rows: usize,
}

const SENTINEL_DEPTH: u16 = 0x5A5A;

impl<C: PixelColor + core::fmt::Debug> Target<C> {
    fn new(width: usize, stride: usize, rows: usize, slack: usize, sentinel: C) -> Self {
        Target {
            px: Guarded::new((rows - 1) * stride + width + slack, sentinel),
            depth: Guarded::new(width * rows + slack, SENTINEL_DEPTH),
            width,
            stride,
            rows,
        }
    }

    /// Fills the rectangle with `init` and the depth with `d0` (the state
    /// before a frame when it is not cleared).
    fn init(&mut self, init: C, d0: u16) {
        let (w, s, rows) = (self.width, self.stride, self.rows);
        let px = self.px.slice();
        for y in 0..rows {
            px[y * s..y * s + w].fill(init);
        }
        self.depth.slice()[..w * rows].fill(d0);
    }

    fn check(&self) -> Check {
        let (w, s, rows) = (self.width, self.stride, self.rows);
        self.px.check("pixels", |i| i / s < rows && i % s < w)?;
        self.depth.check("depth", |i| i < w * rows)
    }

    fn pixel(&self, x: usize, y: usize) -> C {
        self.px.get(y * self.stride + x)
    }

    fn depth_at(&self, x: usize, y: usize) -> u16 {
        self.depth.get(y * self.width + x)
    }
}

// ---------------------------------------------------------------------------
// The probe shader

thread_local! {
    /// The transform and screen of the draw call in progress (for the probe's report).
    static CURRENT: Cell<(Mat4, usize, usize)> = const { Cell::new((Mat4::IDENTITY, 1, 1)) };
}

/// Window-space thickness of a triangle under the current draw call's
/// transform: its smallest altitude, `2 area / longest edge`, in pixels
/// (f64); `None` if a corner is not in front of the eye (the triangle is
/// clipped).
fn window_extent(p: &[[f32; 3]; 3]) -> Option<f64> {
    let (m, w, h) = CURRENT.with(|c| c.get());
    let mut win = [[0.0f64; 2]; 3];
    for (k, q) in p.iter().enumerate() {
        let c: [f64; 4] = core::array::from_fn(|r| {
            (0..3)
                .map(|i| f64::from(m.cols[i][r]) * f64::from(q[i]))
                .sum::<f64>()
                + f64::from(m.cols[3][r])
        });
        if !(c[3] > 0.0) {
            return None;
        }
        win[k] = [
            (c[0] / c[3] + 1.0) * 0.5 * w as f64,
            (1.0 - c[1] / c[3]) * 0.5 * h as f64,
        ];
    }
    let [a, b, c] = win;
    let area2 = ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])).abs();
    let len = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]);
    let longest = len(a, b).max(len(b, c)).max(len(c, a));
    Some(if longest > 0.0 { area2 / longest } else { 0.0 })
}

/// The worst excursion: excess, corners' min and max, the pixel's varyings.
type Excursion = (i64, [i64; 3], [i64; 3], [i32; 3]);

/// Varyings from a corner's uv (1/65536 units, clamped so that corners
/// differ by less than 2^31) and colour, checked per pixel against the
/// corners of the triangle being drawn.
struct Probe {
    lo: Cell<[i64; 3]>,
    hi: Cell<[i64; 3]>,
    pixels: Cell<u64>,
    /// The worst excess over the tolerance seen, with a description.
    bad: Cell<Option<Excursion>>,
    /// The corners' positions of the triangle being drawn, and of the worst one.
    pos: Cell<[[f32; 3]; 3]>,
    bad_pos: Cell<[[f32; 3]; 3]>,
    bad_extent: Cell<Option<f64>>,
}

impl Probe {
    fn new() -> Self {
        Probe {
            lo: Cell::new([0; 3]),
            hi: Cell::new([0; 3]),
            pixels: Cell::new(0),
            bad: Cell::new(None),
            pos: Cell::new([[0.0; 3]; 3]),
            bad_pos: Cell::new([[0.0; 3]; 3]),
            bad_extent: Cell::new(None),
        }
    }
}

impl Shader<3> for Probe {
    type Color = Rgb565;
    fn triangle(&self, c: &[Corner; 3]) -> [[i32; 3]; 3] {
        let q = |x: f32| (f64::from(x) * 65536.0).clamp(-PROBE_CLAMP, PROBE_CLAMP) as i32;
        let v = c.map(|c| [q(c.uv[0]), q(c.uv[1]), i32::from(c.color[0]) << 16]);
        let lo = core::array::from_fn(|k| v.iter().map(|v| i64::from(v[k])).min().unwrap_or(0));
        let hi = core::array::from_fn(|k| v.iter().map(|v| i64::from(v[k])).max().unwrap_or(0));
        self.lo.set(lo);
        self.hi.set(hi);
        self.pos.set(c.map(|c| c.position));
        v
    }
    fn shade(&self, v: &[i32; 3]) -> Rgb565 {
        let (lo, hi) = (self.lo.get(), self.hi.get());
        self.pixels.set(self.pixels.get() + 1);
        for k in 0..3 {
            let tol = ((hi[k] - lo[k]) >> PROBE_REL) + PROBE_ABS;
            let x = i64::from(v[k]);
            let excess = (lo[k] - tol - x).max(x - hi[k] - tol);
            if excess > 0 && self.bad.get().is_none_or(|b| b.0 < excess) {
                self.bad.set(Some((excess, lo, hi, *v)));
                self.bad_pos.set(self.pos.get());
                self.bad_extent.set(window_extent(&self.pos.get()));
            }
        }
        Rgb565::new(
            (v[0] >> 12) as u8 & 31,
            (v[1] >> 12) as u8 & 63,
            (v[2] >> 19) as u8,
        )
    }
}

// ---------------------------------------------------------------------------
// One scene: the full frame, then bands, compared

/// What the scene decided, shared by the full frame and the bands.
struct Frame {
    width: usize,
    height: usize,
    depth: bool,
    clear: bool,
    d0: u16,
    mvps: Vec<Mat4>,
    opts: DrawOptions,
    /// The vertex stage in integers (`IntVertices`) rather than `f32`.
    int: bool,
    overlay: Vec<Overlay>,
}

/// `$call` with `$o` the frame's options on its vertex path (`IntVertices`
/// or the default `FloatVertices`, two option types).
macro_rules! on_path {
    ($f:expr, |$o:ident| $call:expr) => {
        if $f.int {
            let $o = &$f.opts.with_vertices(IntVertices);
            $call
        } else {
            let $o = &$f.opts;
            $call
        }
    };
}

impl Frame {
    /// `draw` with the frame's options and vertex path.
    fn draw<S: Shader<N, Color = Rgb565>, const N: usize>(
        &self,
        fb: &mut Framebuffer<'_, Rgb565>,
        mesh: &Mesh<'_>,
        m: &Mat4,
        shader: &S,
    ) -> Stats {
        on_path!(self, |o| draw(fb, mesh, m, shader, o))
    }

    /// `draw_cached` with the frame's options and vertex path.
    fn draw_cached<S: Shader<N, Color = Rgb565>, const N: usize>(
        &self,
        fb: &mut Framebuffer<'_, Rgb565>,
        cache: &mut VertexCache<FUZZ_CACHE>,
        mesh: &Mesh<'_>,
        m: &Mat4,
        shader: &S,
    ) -> Stats {
        on_path!(self, |o| draw_cached(fb, cache, mesh, m, shader, o))
    }

    /// `draw_binned_cached` with the frame's options and vertex path.
    fn draw_binned_cached<S: Shader<N, Color = Rgb565>, const N: usize>(
        &self,
        fb: &mut Framebuffer<'_, Rgb565>,
        cache: &mut VertexCache<FUZZ_CACHE>,
        mesh: &Mesh<'_>,
        m: &Mat4,
        shader: &S,
        b: &Bins<'_, MAX_BANDS>,
    ) -> Stats {
        on_path!(self, |o| draw_binned_cached(
            fb, cache, mesh, m, shader, o, b
        ))
    }

    /// `draw_binned` with the frame's options and vertex path.
    fn draw_binned<S: Shader<N, Color = Rgb565>, const N: usize>(
        &self,
        fb: &mut Framebuffer<'_, Rgb565>,
        mesh: &Mesh<'_>,
        m: &Mat4,
        shader: &S,
        b: &Bins<'_, MAX_BANDS>,
    ) -> Stats {
        on_path!(self, |o| draw_binned(fb, mesh, m, shader, o, b))
    }
}

#[derive(Clone, Copy, Debug)]
enum Overlay {
    Solid(Rectangle),
    Contiguous(Rectangle),
    Pixels(Rectangle),
}

fn random_rect(r: &mut Rng, w: usize, h: usize) -> Rectangle {
    let (x, y) = match r.below(10) {
        0 => (i32::MIN + r.below(4) as i32, r.below(h as u64) as i32),
        1 => (r.below(w as u64) as i32, i32::MAX - r.below(4) as i32),
        _ => (
            r.usize_in(0, w + 10) as i32 - 5,
            r.usize_in(0, h + 10) as i32 - 5,
        ),
    };
    let size = match r.below(10) {
        0 => Size::new(r.below(40) as u32, u32::MAX - r.below(4) as u32),
        1 => Size::new(0, 0),
        _ => Size::new(r.below(w as u64 + 20) as u32, r.below(h as u64 + 20) as u32),
    };
    Rectangle::new(Point::new(x, y), size)
}

fn pattern(k: u64) -> Rgb565 {
    Rgb565::new((k % 31) as u8, (k / 31 % 63) as u8, 17)
}

fn apply_overlay(fb: &mut Framebuffer<'_, Rgb565>, ops: &[Overlay]) {
    for op in ops {
        let res = match *op {
            Overlay::Solid(a) => fb.fill_solid(&a, Rgb565::CYAN),
            Overlay::Contiguous(a) => fb.fill_contiguous(&a, (0..5000u64).map(pattern)),
            Overlay::Pixels(a) => {
                let aw = i64::from(a.size.width.max(1));
                fb.draw_iter((0..2000i64).map(|k| {
                    let x = (i64::from(a.top_left.x) + k % aw).clamp(-9, i64::from(i32::MAX));
                    let y = (i64::from(a.top_left.y) + k / aw).clamp(-9, i64::from(i32::MAX));
                    Pixel(Point::new(x as i32, y as i32), pattern(k as u64 + 7))
                }))
            }
        };
        let Ok(()) = res;
    }
}

/// Frame-level summary: pixel counts and a hash of every bit written.
#[derive(Default, PartialEq, Eq, Debug, Clone, Copy)]
struct Outcome {
    hash: u64,
    pixels: u64,
    draws: u64,
}

fn fnv(h: &mut u64, v: u64) {
    for b in v.to_le_bytes() {
        *h = (*h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
    }
}

fn raw(c: Rgb565) -> u64 {
    let c = Rgb888::from(c);
    u64::from(c.r()) << 16 | u64::from(c.g()) << 8 | u64::from(c.b())
}

/// Draws `frame` with `shader` into a full frame, then into bands through
/// `draw_binned` (aligned with the bins and not) and `draw`, and compares.
fn render<S: Shader<N, Color = Rgb565>, const N: usize>(
    r: &mut Rng,
    f: &Frame,
    mesh: &Mesh<'_>,
    shader: &S,
) -> Result<Outcome, String> {
    let (w, h) = (f.width, f.height);
    let sentinel = Rgb565::new(1, 2, 3);
    let init = Rgb565::new(9, 9, 9);
    let stride = w + r.pick(&[0, 0, 1, 3, 7, 33]);
    let slack = r.pick(&[0, 1, 5]);

    // The full frame.
    let mut full = Target::new(w, stride, h, slack, sentinel);
    full.init(init, f.d0);
    let mut stats = Stats::default();
    {
        let fb = Framebuffer::new(full.px.slice(), w, h, stride).map_err(|e| e.to_string())?;
        let mut fb = if f.depth {
            fb.with_depth(full.depth.slice())
                .map_err(|e| e.to_string())?
        } else {
            fb
        };
        if f.clear {
            fb.clear(Rgb565::BLACK);
        }
        for m in &f.mvps {
            CURRENT.with(|c| c.set((*m, w, h)));
            let s = f.draw(&mut fb, mesh, m, shader);
            ensure!(
                s.triangles == mesh.len() as u64,
                "draw: {} triangles submitted of {}",
                s.triangles,
                mesh.len()
            );
            ensure!(
                s.pixels <= (w * h) as u64 * s.rasterized,
                "draw: {} pixels from {} pieces on {w}x{h}",
                s.pixels,
                s.rasterized
            );
            stats += s;
        }
        apply_overlay(&mut fb, &f.overlay);
    }
    full.check()
        .map_err(|e| format!("full frame {w}x{h} stride {stride}: {e}"))?;

    // Bands: rows per band, bins for that height, storage from bin_storage_len.
    let min_rows = h.div_ceil(MAX_BANDS);
    let band_rows = r.usize_in(min_rows, h.max(min_rows));
    let bands = h.div_ceil(band_rows);
    let per = bin_storage_len(mesh.len(), bands);
    let mut storage = vec![0u16; per * f.mvps.len()];
    // The post-transform caches: none (Bins::new, draw_binned), one per
    // transform (the bands reuse the binning's vertices) or one shared by
    // all (each draw finds another's and empties it).
    let cache_mode = r.pick(&[0u8, 1, 2]);
    let mut caches: Vec<Box<VertexCache<FUZZ_CACHE>>> = (0..f.mvps.len())
        .map(|_| Box::new(VertexCache::new()))
        .collect();
    let slot = |i: usize| if cache_mode == 2 { 0 } else { i };
    let bins: Vec<Bins<'_, MAX_BANDS>> = {
        // One Bins per transform, all from the same storage split in parts.
        let mut rest: &mut [u16] = &mut storage;
        let mut out = Vec::new();
        let mut parts = Vec::new();
        for _ in &f.mvps {
            let (a, b) = rest.split_at_mut(per.min(rest.len()));
            parts.push(a);
            rest = b;
        }
        let _ = rest;
        for (i, (m, part)) in f.mvps.iter().zip(parts).enumerate() {
            let cache = &mut *caches[slot(i)];
            let binned = if cache_mode != 0 {
                if f.int {
                    let opts = f.opts.with_vertices(IntVertices);
                    Bins::new_cached(part, cache, mesh, m, &opts, w, h, band_rows)
                } else {
                    Bins::new_cached(part, cache, mesh, m, &f.opts, w, h, band_rows)
                }
            } else if f.int {
                Bins::new(
                    part,
                    mesh,
                    m,
                    &f.opts.with_vertices(IntVertices),
                    w,
                    h,
                    band_rows,
                )
            } else {
                Bins::new(part, mesh, m, &f.opts, w, h, band_rows)
            };
            match binned {
                Ok(b) => out.push(b),
                Err(e) => {
                    return Err(format!(
                        "Bins::new refused bin_storage_len storage ({} triangles, {bands} bands): {e}",
                        mesh.len()
                    ));
                }
            }
        }
        out
    };
    let mut band_pixels = 0u64;
    let misaligned = r.chance(1, 4);
    let mut y0 = 0;
    while y0 < h {
        // Sometimes a band that does not line up with the bins (fallback path).
        let rows = if misaligned {
            r.usize_in(1, band_rows.min(h - y0))
        } else {
            band_rows.min(h - y0)
        };
        let bstride = w + r.pick(&[0, 2, 5]);
        let mut band = Target::new(w, bstride, rows, r.pick(&[0, 3]), sentinel);
        band.init(init, f.d0);
        let via_bins = r.chance(3, 4);
        {
            let fb = Framebuffer::band(band.px.slice(), w, h, bstride, y0, rows)
                .map_err(|e| e.to_string())?;
            let mut fb = if f.depth {
                fb.with_depth(band.depth.slice())
                    .map_err(|e| e.to_string())?
            } else {
                fb
            };
            if f.clear {
                fb.clear(Rgb565::BLACK);
            }
            for (i, (m, b)) in f.mvps.iter().zip(&bins).enumerate() {
                CURRENT.with(|c| c.set((*m, w, h)));
                let cache = &mut *caches[slot(i)];
                let s = match (via_bins, cache_mode) {
                    (true, 0) => f.draw_binned(&mut fb, mesh, m, shader, b),
                    (true, _) => f.draw_binned_cached(&mut fb, cache, mesh, m, shader, b),
                    (false, 0) => f.draw(&mut fb, mesh, m, shader),
                    // (Empties the cache: the next bands transform again.)
                    (false, _) => f.draw_cached(&mut fb, cache, mesh, m, shader),
                };
                band_pixels += s.pixels;
            }
            apply_overlay(&mut fb, &f.overlay);
        }
        band.check()
            .map_err(|e| format!("band {y0}+{rows} of {w}x{h} stride {bstride}: {e}"))?;
        for y in 0..rows {
            for x in 0..w {
                let (a, b) = (full.pixel(x, y0 + y), band.pixel(x, y));
                ensure!(
                    a == b,
                    "band {y0}+{rows} ({}) differs from the full frame at ({x}, {}): {a:?} vs {b:?}",
                    if via_bins { "draw_binned" } else { "draw" },
                    y0 + y
                );
                if f.depth {
                    let (a, b) = (full.depth_at(x, y0 + y), band.depth_at(x, y));
                    ensure!(
                        a == b,
                        "band depth differs at ({x}, {}): {a} vs {b}",
                        y0 + y
                    );
                }
            }
        }
        y0 += rows;
    }
    ensure!(
        band_pixels == stats.pixels,
        "bands count {band_pixels} pixels, the full frame {}",
        stats.pixels
    );

    let mut hash = 0xcbf2_9ce4_8422_2325;
    for y in 0..h {
        for x in 0..w {
            fnv(&mut hash, raw(full.pixel(x, y)));
            if f.depth {
                fnv(&mut hash, u64::from(full.depth_at(x, y)));
            }
        }
    }
    for v in [
        stats.triangles,
        stats.rasterized,
        stats.culled,
        stats.clipped_away,
        stats.degenerate,
        stats.offscreen,
        stats.pixels,
    ] {
        fnv(&mut hash, v);
    }
    Ok(Outcome {
        hash,
        pixels: stats.pixels,
        draws: f.mvps.len() as u64 * 2,
    })
}

fn texels<C: From<Rgb888> + Copy>(r: &mut Rng, n: usize) -> Vec<C> {
    (0..n)
        .map(|_| C::from(Rgb888::new(r.next() as u8, r.next() as u8, r.next() as u8)))
        .collect()
}

fn random_wrap(r: &mut Rng) -> Wrap {
    r.pick(&[Wrap::Repeat, Wrap::Clamp, Wrap::Mirror])
}

/// One scene: tables, transforms, options, a shader.
fn scene(r: &mut Rng) -> Result<Outcome, String> {
    let tables = random_tables(r);
    let mesh = tables.mesh();
    let (width, height) = random_screen(r);
    let depth = r.chance(1, 2);
    let n_mvp = r.usize_in(1, 2);
    let mvps = (0..n_mvp).map(|_| random_mvp(r)).collect();
    let opts = DrawOptions::new(r.pick(&MODES), r.pick(&[Cull::None, Cull::Back]));
    let overlay = (0..r.usize_in(0, 3))
        .map(|_| {
            let a = random_rect(r, width, height);
            match r.below(3) {
                0 => Overlay::Solid(a),
                1 => Overlay::Contiguous(a),
                _ => Overlay::Pixels(a),
            }
        })
        .collect();
    if std::env::var_os("FUZZ_DUMP").is_some() {
        eprintln!(
            "scene: {width}x{height} depth {depth} opts {opts:?}\nmvps {mvps:?}\npositions {:?}\nuvs {:?}\ncolors {:?}\ntriangles {:?}",
            tables.positions, tables.uvs, tables.colors, tables.triangles
        );
    }
    let f = Frame {
        int: r.chance(1, 2),
        width,
        height,
        depth,
        clear: depth && r.chance(3, 4) || r.chance(1, 2),
        d0: {
            let any = r.next() as u16;
            r.pick(&[0, 1, 0x8000, DEPTH_FAR, any])
        },
        mvps,
        opts,
        overlay,
    };

    // Textures: sizes from 1x1 to non-powers of two, every wrap and origin.
    let (tw, th) = (
        r.pick(&[1, 2, 3, 4, 5, 16, 64]),
        r.pick(&[1, 2, 3, 4, 7, 16, 32]),
    );
    let tex565: Vec<Rgb565> = texels(r, tw * th);
    let tex888: Vec<Rgb888> = texels(r, tw * th);
    let texg: Vec<Gray8> = texels(r, tw * th);
    let origin = r.pick(&[Origin::Centre, Origin::Corner]);
    let (wu, wv) = (random_wrap(r), random_wrap(r));
    let s565 = Sampler::new(Texture::new(&tex565, tw, th).map_err(|e| e.to_string())?)
        .wrap(wu, wv)
        .origin(origin);
    let s888 = Sampler::new(Texture::new(&tex888, tw, th).map_err(|e| e.to_string())?)
        .wrap(wu, wv)
        .origin(origin);
    let sg = Sampler::new(Texture::new(&texg, tw, th).map_err(|e| e.to_string())?)
        .wrap(wu, wv)
        .origin(origin);
    let vol = Volume::new(&NOISE_16, 16, 16, 16).map_err(|e| e.to_string())?;
    let small: Vec<Gray8> = texels(r, 5 * 4 * 3);
    let vol = if r.chance(1, 2) {
        vol
    } else {
        Volume::new(&small, 5, 4, 3).map_err(|e| e.to_string())?
    };
    let scale = [r.finite(8.0), r.finite(8.0), r.finite(8.0)];
    let offset = [r.finite(8.0), r.finite(8.0), r.finite(8.0)];
    let vs = VolumeSampler::new(vol)
        .transform(scale, offset)
        .unwrap_or(VolumeSampler::new(vol));
    let noise = ValueNoise::new(vol)
        .transform(scale, offset)
        .unwrap_or(ValueNoise::new(vol));
    let dir = [r.finite(2.0), r.finite(2.0), r.finite(2.0)];
    let sw = r.pick(&[1.0e-3, 0.1, 1.0, 7.0, 1.0e5]);
    let (c0, c1) = (Rgb888::new(200, 10, 30), Rgb888::new(5, 220, 90));

    let out = match r.below(22) {
        0 => render(r, &f, &mesh, &Flat(Rgb565::RED))?,
        1 => render(r, &f, &mesh, &VertexColor::<Rgb565>::new())?,
        2 => render(r, &f, &mesh, &Textured::<_, Nearest, Rgb565>::new(s565))?,
        3 => render(r, &f, &mesh, &Textured::<_, Bilinear, Rgb565>::new(s888))?,
        4 => render(r, &f, &mesh, &Textured::<_, Hermite, Rgb565>::new(sg))?,
        5 => render(r, &f, &mesh, &Unfiltered::new(s565))?,
        6 => render(r, &f, &mesh, &Modulated::<_, Bilinear, Rgb565>::new(s888))?,
        7 => render(r, &f, &mesh, &Modulated::<_, Nearest, Rgb565>::new(s565))?,
        8 => render(r, &f, &mesh, &SphereMap::<_, Bilinear, Rgb565>::new(s888))?,
        9 => render(r, &f, &mesh, &SphereMap::<_, Nearest, Rgb565>::new(sg))?,
        10 => render(r, &f, &mesh, &VolumeShader::<_, Hermite, Rgb565>::new(vs))?,
        11 => render(r, &f, &mesh, &VolumeShader::<_, Nearest, Rgb565>::new(vs))?,
        12 => render(r, &f, &mesh, &VolumeShader::<_, Bilinear, Rgb565>::new(vs))?,
        13 => render(r, &f, &mesh, &NoiseShader::<Rgb565>::new(noise))?,
        14 => match Stripes::<Rgb565>::new(dir, sw, Rgb565::RED, Rgb565::BLUE) {
            Ok(s) => render(r, &f, &mesh, &s)?,
            Err(_) => render(r, &f, &mesh, &Flat(Rgb565::GREEN))?,
        },
        15 => match SmoothStripes::<Rgb565>::new(dir, sw, c0, c1) {
            Ok(s) => render(r, &f, &mesh, &s)?,
            Err(_) => render(r, &f, &mesh, &Flat(Rgb565::GREEN))?,
        },
        16 => match Marble::<Rgb565>::new(dir, sw, r.finite(3.0), noise, c0, c1) {
            Ok(s) => render(r, &f, &mesh, &s)?,
            Err(_) => render(r, &f, &mesh, &Flat(Rgb565::GREEN))?,
        },
        _ => {
            let probe = Probe::new();
            let out = render(r, &f, &mesh, &probe)?;
            if let Some((excess, lo, hi, v)) = probe.bad.get() {
                return Err(format!(
                    "probe: varyings {v:?} outside corners lo {lo:?} hi {hi:?} by {excess} past the tolerance \
                     (range >> {PROBE_REL} + {PROBE_ABS}), interp {:?}, {}x{}, triangle {:?}, smallest altitude {:?} px",
                    f.opts.interp,
                    f.width,
                    f.height,
                    probe.bad_pos.get(),
                    probe.bad_extent.get()
                ));
            }
            ensure!(
                probe.pixels.get() <= 2 * out.pixels + 1,
                "probe shaded {} pixels, draws counted {}",
                probe.pixels.get(),
                out.pixels
            );
            out
        }
    };
    Ok(out)
}

// ---------------------------------------------------------------------------
// Constructors and helpers with extreme values

fn constructors(r: &mut Rng) -> Check {
    // Framebuffer::band with any sizes: accepted only if the layout fits.
    for _ in 0..4 {
        let len = r.usize_in(0, 3000);
        let (w, stride, sh) = (r.size(), r.size().max(r.size()), r.size());
        let (y0, rows) = (r.size(), r.size());
        let mut px = vec![Gray8::new(3); len + 8];
        let got = Framebuffer::band(&mut px[..len], w, sh, stride, y0, rows).map(|mut fb| {
            fb.clear(Gray8::WHITE);
            (fb.width(), fb.rows())
        });
        if got.is_ok() {
            let needed = (rows as u128 - 1) * stride as u128 + w as u128;
            ensure!(
                (1..=MAX_SCREEN).contains(&w)
                    && sh <= MAX_SCREEN
                    && stride >= w
                    && rows >= 1
                    && y0 as u128 + rows as u128 <= sh as u128
                    && needed <= len as u128,
                "Framebuffer::band(len {len}, {w}, {sh}, {stride}, {y0}, {rows}) accepted"
            );
        }
        ensure!(
            px[len..].iter().all(|&p| p == Gray8::new(3)),
            "clear wrote past the slice"
        );
        // with_depth with a random length.
        if let Ok(fb) = Framebuffer::band(&mut px[..len], w, sh, stride, y0, rows) {
            let dl = r.usize_in(0, 3000);
            let mut d = vec![7u16; dl];
            let (fw, fr) = (fb.width(), fb.rows());
            let accepted = fb.with_depth(&mut d).map(|mut fb| fb.clear(Gray8::BLACK));
            if accepted.is_ok() {
                ensure!(fw * fr <= dl, "with_depth accepted {dl} for {fw}x{fr}");
                ensure!(
                    d[fw * fr..].iter().all(|&v| v == 7),
                    "clear wrote depth past width * rows"
                );
            } else {
                ensure!(fw * fr > dl, "with_depth refused {dl} for {fw}x{fr}");
            }
        }
    }
    // Tables: accepted only if the product fits the slice.
    for _ in 0..4 {
        let len = r.usize_in(0, 64);
        let t = vec![Gray8::new(1); len];
        let (w, h, d) = (r.size(), r.size(), r.size());
        if Texture::new(&t, w, h).is_ok() {
            ensure!(
                (w as u128) * (h as u128) <= len as u128 && w > 0 && h > 0,
                "Texture::new(len {len}, {w}, {h}) accepted"
            );
        }
        if let Ok(v) = Volume::new(&t, w, h, d) {
            ensure!(
                (w as u128) * (h as u128) * (d as u128) <= len as u128 && w * h * d > 0,
                "Volume::new(len {len}, {w}, {h}, {d}) accepted"
            );
            let s = VolumeSampler::new(v);
            let p = [[r.any_f32(), r.any_f32(), r.any_f32()]; 3];
            let q = s.varyings::<Hermite>(p);
            let _ = s.filter::<Hermite, 1>(q[0].map(fixel::material::TexelCoord::from_bits), |g| {
                [g.luma()]
            });
        }
    }
    // Cameras: whatever is accepted is finite.
    for _ in 0..4 {
        let p = [r.any_f32(), r.any_f32(), r.any_f32(), r.any_f32()];
        if let Ok(m) = Mat4::perspective(p[0], p[1], p[2], p[3]) {
            ensure!(
                m.cols.iter().flatten().all(|v| v.is_finite()),
                "Mat4::perspective{p:?} = {m:?}"
            );
        }
        let v3 = |r: &mut Rng| [r.any_f32(), r.any_f32(), r.any_f32()];
        let (e, t, u) = (v3(r), v3(r), v3(r));
        if let Ok(m) = Mat4::look_at(e, t, u) {
            ensure!(
                m.cols.iter().flatten().all(|v| v.is_finite()),
                "Mat4::look_at({e:?}, {t:?}, {u:?}) = {m:?}"
            );
        }
        let m = random_mvp(r);
        let _ = m.mul(&random_mvp(r)).transform(v3(r));
    }
    // Meshes: non-finite values are errors; wrong table lengths too.
    {
        let n = r.usize_in(1, 6);
        let mut pos: Vec<[f32; 3]> = (0..n).map(|_| [r.finite(2.0); 3]).collect();
        let tri = vec![[0u16, (n - 1) as u16, r.below(n as u64) as u16]];
        let bad = r.chance(1, 2);
        if bad {
            let k = r.below(n as u64) as usize;
            pos[k][r.below(3) as usize] = r.pick(&NON_FINITE);
        }
        ensure!(
            Mesh::new(&pos, &tri).is_err() == bad,
            "Mesh::new with a non-finite position: {:?}",
            Mesh::new(&pos, &tri).map(|m| m.len())
        );
        let bad_index = [[0u16, n as u16, 0]];
        ensure!(
            Mesh::new(&pos, &bad_index).is_err(),
            "index out of range accepted"
        );
        if let Ok(m) = Mesh::new(&pos, &tri) {
            let mut uv: Vec<[f32; 2]> = (0..n).map(|_| [r.finite(1e3); 2]).collect();
            ensure!(m.with_uvs(&uv).is_ok(), "finite uvs refused");
            uv[0][1] = r.pick(&NON_FINITE);
            ensure!(m.with_uvs(&uv).is_err(), "non-finite uv accepted");
            ensure!(m.with_uvs(&uv[1..]).is_err(), "short uv table accepted");
            let colors = vec![[1u8; 3]; n + 1];
            ensure!(
                m.with_colors(&colors).is_err(),
                "long colour table accepted"
            );
        }
    }
    // Builders with extreme parameters: errors, never panics.
    {
        let v = [r.any_f32(), r.any_f32()];
        let (a, b) = (r.below(70_000) as u16, r.below(70_000) as u16);
        let _ = MeshBuf::<64, 64>::grid(a, b, v, [r.any_f32(), 1.0], r.any_f32(), v)
            .map(|m| m.mesh().map(|m| m.len()));
        let _ = MeshBuf::<64, 64>::uv_sphere(a, b).map(|m| m.mesh().map(|m| m.len()));
        let _ = MeshBuf::<64, 64>::uv_sphere(u16::MAX, u16::MAX);
        let _ = MeshBuf::<64, 64>::grid(u16::MAX, u16::MAX, v, v, 0.0, v);
    }
    // Materials with extreme parameters.
    {
        let dir = [r.any_f32(), r.any_f32(), r.any_f32()];
        let (w, a) = (r.any_f32(), r.any_f32());
        let _ = Stripes::new(dir, w, Rgb565::RED, Rgb565::BLUE);
        let _ = Stripes::unit(dir, Rgb565::RED, Rgb565::BLUE);
        let _ = SmoothStripes::<Rgb565>::new(dir, w, Rgb888::RED, Rgb888::BLUE);
        let vol = Volume::new(&NOISE_16, 16, 16, 16).map_err(|e| e.to_string())?;
        let noise = ValueNoise::new(vol);
        let _ = Marble::<Rgb565>::new(dir, w, a, noise, Rgb888::RED, Rgb888::BLUE);
        let t3 = [dir, [r.any_f32(); 3], [r.any_f32(); 3]];
        if let Ok(n) = noise.transform(t3[1], t3[2]) {
            let q = n.varyings(t3);
            let _ = n.value(q[0]);
        }
        if r.chance(1, 2) {
            let c = [r.any_f32(), r.any_f32(), r.any_f32()];
            let [u, v] = fixel::material::sphere_uv(c);
            ensure!(
                (0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v),
                "sphere_uv({c:?}) = [{u}, {v}]"
            );
        }
        let t: Vec<Rgb888> = texels(r, 12);
        let s = Sampler::new(Texture::new(&t, 4, 3).map_err(|e| e.to_string())?)
            .wrap(random_wrap(r), random_wrap(r));
        let _ = s.sample::<Bilinear>([r.any_f32(), r.any_f32()]);
        let _ = s.sample::<Hermite>([r.any_f32(), r.any_f32()]);
        let _ = s.sample::<Nearest>([r.any_f32(), r.any_f32()]);
    }
    // Fixed-point helpers on any bits.
    {
        let x = r.any_f32();
        let _ = fixel::fmath::floor(x);
        let sq = fixel::fmath::sqrt(x);
        if x >= 0.0 && x.is_finite() {
            let want = f64::from(x).sqrt();
            ensure!(
                (f64::from(sq) - want).abs() <= want * 1e-6 + 1e-30,
                "fmath::sqrt({x}) = {sq}"
            );
        }
        let (s, c) = fixel::fmath::sin_cos(x);
        if x.is_finite() {
            ensure!(
                s.abs() <= 1.0 + 1e-6 && c.abs() <= 1.0 + 1e-6,
                "fmath::sin_cos({x}) = ({s}, {c})"
            );
        }
        let _ = fixel::fmath::floor_fixed(x, r.below(80) as u32);
        let (a, b) = (r.next() as i32, r.next() as i32);
        let _ = fixel::material::trig::atan2(a, b);
        let _ = fixel::material::trig::acos(fixel::material::trig::Cosine::from_bits(a));
        let _ = fixel::material::trig::sin_pi(fixel::material::trig::HalfTurns::from_bits(b));
        let _ = fixel::formats::Recip::new(r.next()).apply(r.next() as u32);
        let _ = fixel::formats::recip_norm(r.next() as u32);
    }
    // Bins with any sizes: accepted only within the screen limit.
    {
        let pos = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let tri = [[0u16, 1, 2]];
        let mesh = Mesh::new(&pos, &tri).map_err(|e| e.to_string())?;
        let (w, h, br) = (r.size(), r.size(), r.size());
        let mut st = vec![0u16; r.usize_in(0, 8)];
        let m = random_mvp(r);
        if Bins::<8>::new(&mut st, &mesh, &m, &DrawOptions::default(), w, h, br).is_ok() {
            ensure!(
                w >= 1 && h >= 1 && br >= 1 && w <= MAX_SCREEN && h <= MAX_SCREEN,
                "Bins::new({w}, {h}, {br}) accepted"
            );
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Driver

/// One iteration: constructors, then a scene (twice every fourth iteration:
/// the same bits both times).
fn iteration(seed: u64, iter: u64) -> Result<Outcome, String> {
    let mut r = rng_for_iteration(seed, iter);
    constructors(&mut r)?;
    let start = r.clone();
    let out = scene(&mut r)?;
    if iter.is_multiple_of(4) {
        let again = scene(&mut start.clone())?;
        ensure!(
            again == out,
            "not deterministic: {out:?} then {again:?} from the same seed"
        );
    }
    Ok(out)
}

struct Args {
    seconds: f64,
    seed: u64,
    iter: Option<u64>,
    iters: Option<u64>,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        seconds: 10.0,
        seed: std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(1),
        iter: None,
        iters: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        let num = |v: String| {
            let v = v.trim();
            match v.strip_prefix("0x") {
                Some(h) => u64::from_str_radix(h, 16),
                None => v.parse(),
            }
            .map_err(|e| format!("{flag}: {e}"))
        };
        match flag.as_str() {
            "--seconds" => a.seconds = value()?.parse().map_err(|e| format!("--seconds: {e}"))?,
            "--seed" => a.seed = num(value()?)?,
            "--iter" => a.iter = Some(num(value()?)?),
            "--iters" => a.iters = Some(num(value()?)?),
            "-h" | "--help" => {
                return Err(
                    "usage: fuzz [--seconds N] [--seed S] [--iter I | --iters N]".to_string(),
                );
            }
            _ => return Err(format!("unknown flag {flag}")),
        }
    }
    Ok(a)
}

fn main() {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let seed = args.seed;
    let profile_checks = cfg!(debug_assertions);
    println!(
        "fuzz: seed {seed:#x}, {} (debug assertions {})",
        match (args.iter, args.iters) {
            (Some(i), _) => format!("iteration {i} only"),
            (None, Some(n)) => format!("{n} iterations"),
            _ => format!("{} s", args.seconds),
        },
        if profile_checks {
            "on"
        } else {
            "OFF: use --profile fuzz"
        }
    );
    // Quiet panics: a panic is reported below with its seed and iteration.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("panic: {info}");
    }));

    // Watchdog: an iteration that takes more than 60 s is a hang.
    let current = Arc::new(AtomicU64::new(u64::MAX));
    let started = Arc::new(AtomicU64::new(0));
    let t0 = Instant::now();
    {
        let (current, started) = (current.clone(), started.clone());
        std::thread::spawn(move || {
            loop {
                std::thread::sleep(Duration::from_secs(1));
                let i = current.load(Ordering::SeqCst);
                let s = started.load(Ordering::SeqCst);
                if i != u64::MAX && t0.elapsed().as_secs().saturating_sub(s) > 60 {
                    eprintln!(
                        "FINDING: seed {seed:#x} iteration {i}: hang (no progress for 60 s)\n\
                         reproduce: cargo run --profile fuzz -p fixel-host-tests --bin fuzz -- --seed {seed:#x} --iter {i}"
                    );
                    std::process::exit(1);
                }
            }
        });
    }

    let deadline = Duration::from_secs_f64(args.seconds);
    let (first, last) = match (args.iter, args.iters) {
        (Some(i), _) => (i, i + 1),
        (None, Some(n)) => (0, n),
        _ => (0, u64::MAX),
    };
    let mut digest = 0xcbf2_9ce4_8422_2325u64;
    let (mut draws, mut pixels, mut done, mut findings) = (0u64, 0u64, 0u64, 0u64);
    for i in first..last {
        if args.iter.is_none() && args.iters.is_none() && t0.elapsed() >= deadline {
            break;
        }
        started.store(t0.elapsed().as_secs(), Ordering::SeqCst);
        current.store(i, Ordering::SeqCst);
        let result = catch_unwind(AssertUnwindSafe(|| iteration(seed, i)));
        let msg = match result {
            Ok(Ok(out)) => {
                fnv(&mut digest, out.hash);
                draws += out.draws;
                pixels += out.pixels;
                done += 1;
                continue;
            }
            Ok(Err(msg)) => msg,
            Err(_) => "panicked (message above)".to_string(),
        };
        eprintln!(
            "FINDING: seed {seed:#x} iteration {i}: {msg}\n\
             reproduce: cargo run --profile fuzz -p fixel-host-tests --bin fuzz -- --seed {seed:#x} --iter {i}"
        );
        // FUZZ_KEEP_GOING=1: collect every finding of a run (for triage).
        if std::env::var_os("FUZZ_KEEP_GOING").is_none() {
            std::process::exit(1);
        }
        findings += 1;
    }
    current.store(u64::MAX, Ordering::SeqCst);
    println!(
        "fuzz: seed {seed:#x}: {done} iterations, {draws} draw calls, {pixels} pixels in {:.1} s, {findings} findings, digest {digest:016x}",
        t0.elapsed().as_secs_f64()
    );
    if findings > 0 {
        std::process::exit(1);
    }
}

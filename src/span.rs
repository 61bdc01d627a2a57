//! The inner loops: walk the rows of a set-up triangle inside the band, find
//! each row's covered pixels exactly, and step depth and varyings along them.
//!
//! Row bounds come from the edge functions by exact integer floor division,
//! stepped row to row (no divide per row). Along a row the values are exact
//! at the span's endpoints — every pixel ([`Interp::Perspective`]), every
//! N-th pixel and the last ([`Interp::Span8`] ... [`Interp::Span32`]), or the
//! two ends ([`Interp::Affine`]) — and linear in between. Every value depends
//! only on the pixel and the triangle, never on where a band starts, so bands
//! put together equal the full frame bit for bit.

use crate::Shader;
use crate::formats::{DEPTH_FRAC_BITS, Recip};
use crate::setup::{Edge, Sample, Triangle};

/// How attributes are interpolated along a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interp {
    /// Screen-space (affine) interpolation: the notes' "incorrect" version,
    /// fastest, kept for speed and for comparison pictures.
    Affine,
    /// Exact perspective every 8 pixels, linear between.
    Span8,
    /// Exact perspective every 16 pixels, linear between (as Quake did).
    Span16,
    /// Exact perspective every 32 pixels, linear between.
    Span32,
    /// Exact perspective-correct interpolation at every pixel.
    #[default]
    Perspective,
}

/// `floor(value / den)` as `value` steps by a constant each row: the quotient
/// and remainder are carried, so no divide happens per row.
#[derive(Debug, Clone, Copy)]
struct FloorDda {
    q: i64,
    r: i64,
    den: i64,
    step_q: i64,
    step_r: i64,
}

impl FloorDda {
    fn new(value: i64, step: i64, den: i64) -> FloorDda {
        FloorDda {
            q: value.div_euclid(den),
            r: value.rem_euclid(den),
            den,
            step_q: step.div_euclid(den),
            step_r: step.rem_euclid(den),
        }
    }

    #[inline(always)]
    fn advance(&mut self) {
        self.q += self.step_q;
        self.r += self.step_r;
        if self.r >= self.den {
            self.r -= self.den;
            self.q += 1;
        }
    }
}

/// What one edge says about a row.
#[derive(Debug, Clone, Copy)]
enum Bound {
    /// Covered pixels satisfy `px >= q`.
    Left(FloorDda),
    /// Covered pixels satisfy `px <= q`.
    Right(FloorDda),
    /// A horizontal edge: the row is covered iff `value >= 0`; value steps by `step`.
    Row { value: i64, step: i64 },
}

impl Bound {
    /// The bound of `e` at row `py`, ready to step down.
    fn new(e: &Edge, py: i32) -> Bound {
        // Covered iff a px + (b py + c + bias) >= 0.
        let rest = e.b * i64::from(py) + e.c + e.bias;
        if e.a > 0 {
            // px >= ceil(-rest / a) = floor((a - 1 - rest) / a)
            Bound::Left(FloorDda::new(e.a - 1 - rest, -e.b, e.a))
        } else if e.a < 0 {
            // px <= floor(rest / -a)
            Bound::Right(FloorDda::new(rest, e.b, -e.a))
        } else {
            Bound::Row {
                value: rest,
                step: e.b,
            }
        }
    }

    #[inline(always)]
    fn advance(&mut self) {
        match self {
            Bound::Left(d) | Bound::Right(d) => d.advance(),
            Bound::Row { value, step } => *value += *step,
        }
    }

    /// Narrows `[lo, hi]` to what this edge allows.
    #[inline(always)]
    fn narrow(&self, lo: &mut i64, hi: &mut i64) {
        match self {
            Bound::Left(d) => *lo = (*lo).max(d.q),
            Bound::Right(d) => *hi = (*hi).min(d.q),
            Bound::Row { value, .. } => {
                if *value < 0 {
                    *hi = *lo - 1;
                }
            }
        }
    }
}

/// The covered pixels of each row of `tri` between screen rows `y_first` and
/// `y_last` (inclusive), as `(py, x_first, x_last)`, in order.
pub fn rows<const N: usize>(
    tri: &Triangle<N>,
    y_first: i32,
    y_last: i32,
) -> impl Iterator<Item = (i32, i32, i32)> + '_ {
    let y0 = tri.rows.0.max(y_first);
    let y1 = tri.rows.1.min(y_last);
    let mut bounds = tri.edges.map(|e| Bound::new(&e, y0));
    let (c0, c1) = (i64::from(tri.cols.0), i64::from(tri.cols.1));
    (y0..=y1).filter_map(move |py| {
        let (mut lo, mut hi) = (c0, c1);
        for b in &mut bounds {
            b.narrow(&mut lo, &mut hi);
            b.advance();
        }
        (lo <= hi).then_some((py, lo as i32, hi as i32))
    })
}

/// Step per pixel from `a` to `b` over `len >= 1` pixels, rounded toward zero.
#[inline(always)]
fn step(a: i32, b: i32, shift: u32, recip: Option<Recip>) -> i32 {
    let d = i64::from(b) - i64::from(a);
    let mag = d.unsigned_abs().min(u64::from(u32::MAX)) as u32;
    let s = match recip {
        None => u64::from(mag) >> shift,
        Some(r) => r.apply(mag),
    };
    let s = s.min(i32::MAX as u64) as i32;
    if d < 0 { -s } else { s }
}

/// Draws pixels `x_first ..= x_last` of row `py` into `pixels` / `depth`
/// (slices of exactly that span). Returns the number of pixels written.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn draw_row<S, const N: usize, const DEPTH: bool>(
    tri: &Triangle<N>,
    shader: &S,
    interp: Interp,
    py: i32,
    x_first: i32,
    x_last: i32,
    pixels: &mut [S::Color],
    depth: &mut [u16],
) -> u32
where
    S: Shader<N>,
{
    match interp {
        Interp::Perspective => per_pixel::<S, N, DEPTH>(tri, shader, py, x_first, pixels, depth),
        Interp::Affine => {
            segments::<S, N, DEPTH, false>(tri, shader, 0, py, x_first, x_last, pixels, depth)
        }
        Interp::Span8 => {
            segments::<S, N, DEPTH, true>(tri, shader, 3, py, x_first, x_last, pixels, depth)
        }
        Interp::Span16 => {
            segments::<S, N, DEPTH, true>(tri, shader, 4, py, x_first, x_last, pixels, depth)
        }
        Interp::Span32 => {
            segments::<S, N, DEPTH, true>(tri, shader, 5, py, x_first, x_last, pixels, depth)
        }
    }
}

/// Exact perspective at every pixel: the planes step right by exact
/// integer increments and are divided at each pixel.
#[inline]
fn per_pixel<S: Shader<N>, const N: usize, const DEPTH: bool>(
    tri: &Triangle<N>,
    shader: &S,
    py: i32,
    x_first: i32,
    pixels: &mut [S::Color],
    depth: &mut [u16],
) -> u32 {
    let mut p = tri.planes_at(x_first, py);
    let d = tri.steps(1);
    if DEPTH {
        let mut n = 0;
        for (px, z) in pixels.iter_mut().zip(depth.iter_mut()) {
            let s = tri.resolve(&p);
            let sz = (s.z >> DEPTH_FRAC_BITS) as u16;
            if sz < *z {
                *z = sz;
                *px = shader.shade(&s.var);
                n += 1;
            }
            p.add(&d);
        }
        n
    } else {
        for px in pixels.iter_mut() {
            *px = shader.shade(&tri.resolve(&p).var);
            p.add(&d);
        }
        pixels.len() as u32
    }
}

/// Exact values at the endpoints of segments of `1 << log2` pixels (the whole
/// row if `!SPANS`, for a triangle set up affine), linear in between.
#[allow(clippy::too_many_arguments)]
#[inline]
fn segments<S: Shader<N>, const N: usize, const DEPTH: bool, const SPANS: bool>(
    tri: &Triangle<N>,
    shader: &S,
    log2: u32,
    py: i32,
    x_first: i32,
    x_last: i32,
    pixels: &mut [S::Color],
    depth: &mut [u16],
) -> u32 {
    let len_all = (x_last - x_first + 1) as usize;
    let seg = if SPANS { 1usize << log2 } else { len_all };
    let mut written = 0;
    let mut x = x_first;
    let mut p = tri.planes_at(x, py);
    let d = tri.steps(seg as i64);
    let mut a: Sample<N> = tri.resolve(&p);
    let mut start = 0usize;
    while start < len_all {
        let len = seg.min(len_all - start);
        let next = x + len as i32;
        // Only a whole segment (always 1 << log2 pixels) ends before the row does.
        let (b, shift, recip) = if next <= x_last {
            p.add(&d);
            (tri.resolve(&p), log2, None)
        } else if len > 1 {
            let r = Recip::new(len as u64 - 1);
            (tri.sample(x_last, py), 0, Some(r))
        } else {
            (a, 0, None)
        };
        let mut dv = [0i32; N];
        for k in 0..N {
            dv[k] = step(a.var[k], b.var[k], shift, recip);
        }
        let dz = if DEPTH {
            step(a.z, b.z, shift, recip)
        } else {
            0
        };
        let end = start + len;
        let d: &mut [u16] = if DEPTH {
            depth.get_mut(start..end).unwrap_or_default()
        } else {
            &mut []
        };
        if let Some(p) = pixels.get_mut(start..end) {
            written += fill::<S, N, DEPTH>(shader, p, d, a, dv, dz);
        }
        a = b;
        x = next;
        start = end;
    }
    written
}

/// The hot loop: shade `pixels` from `s`, stepping by `dv` and `dz`.
#[inline(always)]
fn fill<S: Shader<N>, const N: usize, const DEPTH: bool>(
    shader: &S,
    pixels: &mut [S::Color],
    depth: &mut [u16],
    mut s: Sample<N>,
    dv: [i32; N],
    dz: i32,
) -> u32 {
    if DEPTH {
        let mut n = 0;
        for (p, d) in pixels.iter_mut().zip(depth.iter_mut()) {
            let z = (s.z >> DEPTH_FRAC_BITS) as u16;
            if z < *d {
                *d = z;
                *p = shader.shade(&s.var);
                n += 1;
            }
            for k in 0..N {
                s.var[k] = s.var[k].wrapping_add(dv[k]);
            }
            s.z = s.z.wrapping_add(dz);
        }
        n
    } else {
        for p in pixels.iter_mut() {
            *p = shader.shade(&s.var);
            for k in 0..N {
                s.var[k] = s.var[k].wrapping_add(dv[k]);
            }
        }
        pixels.len() as u32
    }
}

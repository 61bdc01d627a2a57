//! The inner loops: walk the rows of a set-up triangle inside the band, find
//! each row's covered pixels exactly, and step depth and varyings along them.
//!
//! Row bounds come from the edge functions by exact integer floor division,
//! stepped row to row in 32 bits (no divide per row; [`walk_rows`]). Along
//! a row the values are exact at the span's endpoints — every pixel
//! ([`Interp::Perspective`], the planes stepped in runs already shifted as
//! a knot needs them: [`Run`]), or every N-th pixel and the last
//! ([`Interp::Span8`] ... [`Interp::Span32`], and [`Interp::Affine`] with
//! equal `1/h`, every 32nd) — and linear in between.
//! Every value depends only on the pixel and the triangle, never on where a
//! band starts, so bands put together equal the full frame bit for bit.

use crate::formats::{
    DEPTH_FINE_BITS, DepthFine, SUBPIXEL_BITS, SUBPIXEL_ONE, Step, mul_add_short, mul_iu,
    mul_wrapping_short, sar64, shl64,
};
use crate::mode::Interpolation;
use crate::setup::{
    BaryFn, Edge, Planes, Sample, Triangle, knot_shift, knot_weights, planes_add, shifted, z_of,
};
use crate::{Framebuffer, ShadeBody, Shader};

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

impl Interp {
    /// Every mode, from the exact to the notes' incorrect one.
    ///
    /// ```
    /// assert_eq!(fixel::Interp::ALL.len(), 5);
    /// assert_eq!(fixel::Interp::ALL[0], fixel::Interp::Perspective);
    /// ```
    pub const ALL: [Interp; 5] = [
        Interp::Perspective,
        Interp::Span8,
        Interp::Span16,
        Interp::Span32,
        Interp::Affine,
    ];

    /// A short name, for tables and command lines.
    ///
    /// ```
    /// assert_eq!(fixel::Interp::Span16.name(), "span16");
    /// ```
    pub const fn name(self) -> &'static str {
        match self {
            Interp::Perspective => "perspective",
            Interp::Affine => "affine",
            Interp::Span8 => "span8",
            Interp::Span16 => "span16",
            Interp::Span32 => "span32",
        }
    }

    /// Pixels between exact values along a row: `None` per pixel,
    /// `Some(u32::MAX)` for affine (the row's ends are affine too).
    ///
    /// ```
    /// use fixel::Interp;
    /// assert_eq!((Interp::Perspective.span_len(), Interp::Span8.span_len()), (None, Some(8)));
    /// ```
    pub const fn span_len(self) -> Option<u32> {
        match self {
            Interp::Perspective => None,
            Interp::Affine => Some(u32::MAX),
            Interp::Span8 => Some(8),
            Interp::Span16 => Some(16),
            Interp::Span32 => Some(32),
        }
    }
}

/// `floor(value / den)` as `value` steps by a constant each row: the quotient
/// and remainder are carried, so no divide happens per row. The divisor is
/// an edge's height in subpixels (under 2^23, the window coordinates being
/// under 2^22), so the remainders are 32-bit; the quotients may not be.
#[derive(Debug, Clone, Copy)]
struct FloorDda {
    q: i64,
    r: i32,
    den: i32,
    step_q: i64,
    step_r: i32,
}

impl FloorDda {
    /// `floor(value / den)` and its remainder, stepping by `step` per row.
    /// `value`, `step` and `den` are multiples of 256 in the step and
    /// divisor (edge coefficients), so the division runs on them over 256:
    /// `floor(v / 256d) = floor(floor(v / 256) / d)`, which nearly always
    /// fits a 32-bit divide.
    fn new(value: i64, step: i64, den: i64) -> FloorDda {
        let (value, step, den) = (value >> 8, step >> 8, den >> 8);
        let (q, r) = floor_divmod(value, den);
        let (step_q, step_r) = floor_divmod(step, den);
        // 0 <= r, step_r < den < 2^24: the narrowing is exact (checked in
        // the fuzzer's build, which has debug assertions on).
        debug_assert!(
            den > 0 && den < 1 << 24 && (0..den).contains(&r) && (0..den).contains(&step_r)
        );
        FloorDda {
            q,
            r: r as i32,
            den: den as i32,
            step_q,
            step_r: step_r as i32,
        }
    }

    /// The quotient at the next row (the 64-bit walk, [`rows`]: tests).
    #[cfg(test)]
    fn advance(&mut self) {
        self.q += self.step_q;
        self.r += self.step_r;
        if self.r >= self.den {
            self.r -= self.den;
            self.q += 1;
        }
    }
}

/// `(floor(n / d), n mod d)` for `d > 0`, with a 32-bit divide when the
/// operands fit: a single instruction on Cortex-M3 and up, the SIO divider
/// on an RP2040 with `rp2040-hal` (which supplies the division helpers),
/// software elsewhere; the same exact quotient on all of them.
#[inline]
fn floor_divmod(n: i64, d: i64) -> (i64, i64) {
    // `checked_` so that no panic path is compiled in (d is never 0 here).
    if let (Ok(n32), Ok(d32)) = (i32::try_from(n), i32::try_from(d)) {
        // The remainder in 32 bits too (|q d| <= |n| + d): no 64-bit multiply.
        let q = n32.checked_div_euclid(d32).unwrap_or(0);
        return (q.into(), n32.wrapping_sub(q.wrapping_mul(d32)).into());
    }
    let q = n.checked_div_euclid(d).unwrap_or(0);
    (q, n.wrapping_sub(q.wrapping_mul(d)))
}

/// What one edge says about a row.
#[derive(Debug, Clone, Copy)]
enum Bound {
    /// Covered pixels satisfy `px >= q`.
    Left(FloorDda),
    /// Covered pixels satisfy `px <= q`.
    Right(FloorDda),
    /// A horizontal edge: the row is covered iff `value >= 0`; value steps
    /// by `step`. (Read by the 64-bit walk, [`rows`], alone: the raster
    /// takes horizontal edges as a range of rows, [`row_range`].)
    Row {
        #[cfg_attr(not(test), allow(dead_code))]
        value: i64,
        #[cfg_attr(not(test), allow(dead_code))]
        step: i64,
    },
}

impl Bound {
    /// The bound of `e` at row `py`, ready to step down.
    fn new(e: &Edge, py: i32) -> Bound {
        // Covered iff a px + rest >= 0. (Rows are within the screen, under
        // MAX_SCREEN <= 2^16.)
        let rest = e.at_row(py as u16);
        let (a, b) = (i64::from(e.a), i64::from(e.b));
        if a > 0 {
            // px >= ceil(-rest / a) = floor((a - 1 - rest) / a)
            Bound::Left(FloorDda::new(a - 1 - rest, -b, a))
        } else if a < 0 {
            // px <= floor(rest / -a)
            Bound::Right(FloorDda::new(rest, b, -a))
        } else {
            Bound::Row {
                value: rest,
                step: b,
            }
        }
    }

    /// The bound at the next row ([`rows`]).
    #[cfg(test)]
    fn advance(&mut self) {
        match self {
            Bound::Left(d) | Bound::Right(d) => d.advance(),
            Bound::Row { value, step } => *value += *step,
        }
    }

    /// Narrows `[lo, hi]` to what this edge allows ([`rows`]).
    #[cfg(test)]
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
/// `y_last` (inclusive), as `(py, x_first, x_last)`, in order: the row
/// walk in 64 bits, the reference the raster's 32-bit walk (`walk_rows`)
/// is tested against.
#[cfg(test)]
pub(crate) fn rows<const N: usize>(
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

/// Beyond this a column bound is off the screen by far more than a chunk
/// of rows moves it ([`walk_rows`]).
const FAR: i64 = 1 << 30;
/// A chunk of rows moves a column bound by at most `2^CHUNK_BITS`
/// ([`walk_rows`]).
const CHUNK_BITS: u32 = 29;

/// A [`FloorDda`] in 32 bits, for a chunk of rows over which it moves by
/// at most `2^CHUNK_BITS`: a quotient beyond [`FAR`] is clamped to it (it
/// stays beyond `FAR - 2^CHUNK_BITS`, off the screen on the same side, for
/// the whole chunk, so the row's columns do not change).
#[derive(Debug, Clone, Copy)]
struct ColDda {
    q: i32,
    r: i32,
    den: i32,
    step_q: i32,
    step_r: i32,
}

impl ColDda {
    /// A bound that never binds: `q` fixed at `q`.
    const fn fixed(q: i32) -> ColDda {
        ColDda {
            q,
            r: 0,
            den: 1,
            step_q: 0,
            step_r: 0,
        }
    }

    /// The bound of `e` at row `py` (a horizontal edge bounds nothing here:
    /// [`row_range`] applied it).
    fn new(e: &Edge, py: i32) -> ColDda {
        let narrow = |d: FloorDda| ColDda {
            q: d.q.clamp(-FAR, FAR) as i32,
            r: d.r,
            den: d.den,
            // (Wrapped only when a chunk is one row long: never stepped then.)
            step_q: d.step_q as i32,
            step_r: d.step_r,
        };
        match Bound::new(e, py) {
            Bound::Left(d) | Bound::Right(d) => narrow(d),
            Bound::Row { .. } => ColDda::fixed(-(FAR as i32)),
        }
    }

    /// The bound at the next row.
    #[inline(always)]
    fn advance(&mut self) {
        self.q = self.q.wrapping_add(self.step_q);
        self.r += self.step_r;
        if self.r >= self.den {
            self.r -= self.den;
            self.q = self.q.wrapping_add(1);
        }
    }
}

/// A triangle's three column bounds in a fixed order: a left edge's, a
/// right edge's, then the third edge's, left or right.
#[derive(Debug, Clone, Copy)]
struct ColBounds {
    /// Edge indices: left, right, third.
    order: [usize; 3],
    /// The third edge bounds from the left.
    third_left: bool,
}

impl ColBounds {
    fn new(edges: &[Edge; 3]) -> ColBounds {
        // The edges' changes per pixel sum to 0 (their rises around the
        // triangle), so a triangle with a slanted edge has a left and a
        // right one; with none, every edge is horizontal and no bound
        // binds ([`walk_rows`]).
        let l = (0..3).find(|&k| edges[k].a > 0).unwrap_or(0);
        let r = (0..3).find(|&k| edges[k].a < 0).unwrap_or(1);
        let x = 3usize.wrapping_sub(l).wrapping_sub(r);
        // (Each index under 3 as the compiler sees it: no bounds check.)
        let order = [l, r, x].map(|k| k.min(2));
        ColBounds {
            order,
            third_left: edges[order[2]].a >= 0,
        }
    }
}

/// The rows of `tri` between screen rows `y_first` and `y_last` that its
/// horizontal edges allow, as `(first, last)`, or `None`.
fn row_range<const N: usize>(tri: &Triangle<N>, y_first: i32, y_last: i32) -> Option<(i32, i32)> {
    let (mut ya, mut yb) = (tri.rows.0.max(y_first), tri.rows.1.min(y_last));
    for e in &tri.edges {
        if e.a != 0 || ya > yb {
            continue;
        }
        // Covered iff v + n b >= 0 on row ya + n (b: the edge's change per row).
        let (v, b) = (e.at_row(ya as u16), i64::from(e.b));
        // (`checked_div`, never `None` here, so that no panic path is
        // compiled in; b and v are far inside the i64 range.)
        let (lo, hi) = if b > 0 {
            // n >= ceil(-v / b)
            let n = if v >= 0 {
                0
            } else {
                (b - 1 - v).checked_div(b).unwrap_or(0)
            };
            (i64::from(ya) + n, i64::from(yb))
        } else if b < 0 && v >= 0 {
            // n <= floor(v / -b)
            let n = v.checked_div(-b).unwrap_or(0);
            (i64::from(ya), i64::from(ya) + n)
        } else if b == 0 && v >= 0 {
            (i64::from(ya), i64::from(yb))
        } else {
            return None;
        };
        // Within [ya, yb + 1] and [ya - 1, yb] (max then min: `clamp` has
        // a panic path), so the narrowing is exact.
        ya = lo.max(i64::from(ya)).min(i64::from(yb) + 1) as i32;
        yb = hi.min(i64::from(yb)).max(i64::from(ya) - 1) as i32;
    }
    (ya <= yb).then_some((ya, yb))
}

/// A column bound in 32 bits ([`ColDda`]) with the last row it holds for:
/// over the rows from its first to `until` it moves by at most
/// `2^CHUNK_BITS`, so a quotient clamped to [`FAR`] stays off the screen
/// on the same side (one chunk of the screen's rows unless the edge is
/// nearly horizontal).
#[derive(Debug, Clone, Copy)]
struct Held {
    d: ColDda,
    until: i32,
}

impl Held {
    /// The bound of edge `e` from row `py`.
    fn new(e: &Edge, py: i32) -> Held {
        let d = ColDda::new(e, py);
        // Each row moves it by at most |step_q| + 1 < 2^k, so 2^(29 - k)
        // rows move it by at most 2^29 (a shift, not a divide: ARMv6-M
        // has none).
        let fast = d.step_q.unsigned_abs();
        let rows = if fast < 1 << (CHUNK_BITS - 16) {
            1 << 16 // (the screen's rows and more: no bit count needed)
        } else {
            let k = 64 - (u64::from(fast) + 1).leading_zeros();
            1i32 << CHUNK_BITS.saturating_sub(k)
        };
        Held {
            d,
            until: py.saturating_add(rows - 1),
        }
    }
}

/// Calls `row(py, x_first, x_last)` for each row `py` of `range` (from
/// [`row_range`]) in order, `x_first > x_last` on a row with no covered
/// pixel: the same columns as [`rows`], in 32 bits, from two bounds per
/// row. Of the two edges on one side (a left and a right edge and a
/// third), one binds on each row: above the corner they share (the middle
/// one in height) the edge from the top corner, below it the edge to the
/// bottom one. The other, extended past the corner, lies outside the
/// triangle, so its bound is looser or the same (the same where the two
/// cross a row at one point: edges on one side have the same top-left
/// bias, all 0 on the left and -1 on the right), and the row through the
/// corner may take either. Each bound is started exactly, with the 64-bit
/// division of [`rows`], and again wherever it has held for its chunk of
/// rows ([`Held`]); the other side's bound carries on from the rows above
/// the corner to the rest.
#[inline(always)]
fn walk_rows<const N: usize>(
    tri: &Triangle<N>,
    (ya, yb): (i32, i32),
    mut row: impl FnMut(i32, i32, i32),
) {
    let e = &tri.edges;
    let cb = ColBounds::new(e);
    // (Under 3 as the compiler sees it: no bounds check, no panic path.)
    let [l, r, x] = cb.order.map(|k| k.min(2));
    // The edges bounding the rows from the first, and where the side with
    // two edges passes from one to the other: the first row whose centre
    // is not above their corner, and the edge below it. (A horizontal
    // third edge bounds no column: `row_range` applied it.)
    let (mut el, mut er) = (l, r);
    let (mut turn, mut below) = (yb.saturating_add(1), x);
    if e[x].a != 0 {
        // The side with two edges (x and s), and the corner m they share
        // (edge k is opposite corner k): edge x runs from corner m to
        // corner s, edge s from m to x.
        let s = if cb.third_left { l } else { r };
        let m = 3usize.wrapping_sub(x).wrapping_sub(s).min(2);
        let (a, b) = if tri.ys[s] < tri.ys[m] {
            (x, s)
        } else {
            (s, x)
        };
        // (On a row through the corner either bound serves.)
        let y1 = (tri.ys[m] - SUBPIXEL_ONE / 2 + SUBPIXEL_ONE - 1) >> SUBPIXEL_BITS;
        let k = if ya < y1 { a } else { b };
        if cb.third_left {
            el = k;
        } else {
            er = k;
        }
        (turn, below) = (if ya < y1 { y1 } else { turn }, b);
    }
    let (c0, c1) = tri.cols;
    // A bound's edge has a > 0 on the left and a < 0 on the right: a
    // triangle with an area has both (the edges' a sum to 0 and are not
    // all 0), and one without never reaches here. Each bound is started in
    // one place, on its first row and wherever its chunk ends or its edge
    // changes (two copies of the division, not five).
    let mut dl = Held {
        d: ColDda::fixed(0),
        until: ya.saturating_sub(1),
    };
    let mut dr = dl;
    let mut py = ya;
    loop {
        if py == turn {
            // Below the corner: the side's other edge, started here.
            if cb.third_left {
                (el, dl.until) = (below, py - 1);
            } else {
                (er, dr.until) = (below, py - 1);
            }
            turn = yb.saturating_add(1);
        }
        if py > dl.until {
            dl = Held::new(&e[el], py);
        }
        if py > dr.until {
            dr = Held::new(&e[er], py);
        }
        let end = yb.min(turn - 1).min(dl.until).min(dr.until);
        while py <= end {
            let lo = c0.max(dl.d.q);
            let hi = c1.min(dr.d.q);
            dl.d.advance();
            dr.d.advance();
            row(py, lo, hi);
            py += 1;
        }
        if py > yb {
            break;
        }
    }
}

/// The covered rows [`walk_rows`] finds, `(py, x_first, x_last)`, for
/// tests against [`rows`].
#[cfg(test)]
pub(crate) fn walked_rows<const N: usize>(
    tri: &Triangle<N>,
    y_first: i32,
    y_last: i32,
    mut f: impl FnMut((i32, i32, i32)),
) {
    if let Some(range) = row_range(tri, y_first, y_last) {
        walk_rows(tri, range, |py, lo, hi| {
            if lo <= hi {
                f((py, lo, hi));
            }
        });
    }
}

// Pixel offsets within the screen fit a u16 (the row walk's plane moves).
const _: () = assert!(crate::target::MAX_SCREEN <= 1 << 16);

/// Walks the rows of `tri` that lie in the band.
pub(crate) fn raster<S: Shader<N>, const N: usize, const DEPTH: bool, I: Interpolation>(
    fb: &mut Framebuffer<'_, S::Color>,
    tri: &Triangle<N>,
    shader: &S,
    interp: I,
) -> u32 {
    let y0 = fb.y0() as i32;
    let y1 = y0 + fb.rows() as i32 - 1;
    let Some(range) = row_range(tri, y0, y1) else {
        return 0;
    };
    let mut written = 0;
    // On ARMv6-M (products from 16-bit halves) the planes at the first
    // pixel of the last row drawn are carried down, one add per row, and
    // along the row to the next one's first pixel; elsewhere each row
    // takes them from the triangle (two products per plane: cheaper than
    // carrying four 64-bit values through memory).
    let f = [tri.planes[0], tri.planes[1], tri.planes[2], tri.zplane];
    let mut carried = if CARRY_ROWS {
        f.map(|f| f.c.wrapping_add(mul_wrapping_short(f.b, range.0 as u16)))
    } else {
        [0; 4]
    };
    // The carried planes' column: moved to the row's first pixel by one
    // add where that is a pixel either way (most rows of small
    // triangles), else one product (ARMv6-M nearest span16 222.3 -> 221.8
    // insns/px, IntVertices 154.9 -> 154.5; in this one loop for both
    // signs rather than a loop per case, 220.6 -> 219.3 and 153.3 ->
    // 152.0).
    let mut lx = 0i32;
    // The planes carried: all four, or depth's alone without varyings.
    let carried_planes = if N > 0 { 0..4 } else { 3..4 };
    walk_rows(tri, range, |py, xl, xr| {
        if xl <= xr {
            if CARRY_ROWS && xl != lx {
                // (Columns within the screen, under 2^16.)
                let (n, neg) = (xl.abs_diff(lx) as u16, xl < lx);
                lx = xl;
                for k in carried_planes.clone() {
                    let d = if n == 1 {
                        f[k].a
                    } else {
                        mul_wrapping_short(f[k].a, n)
                    };
                    carried[k] = if neg {
                        carried[k].wrapping_sub(d)
                    } else {
                        carried[k].wrapping_add(d)
                    };
                }
            }
            written += draw_row::<S, N, DEPTH, I>(fb, tri, shader, interp, py, (xl, xr), &carried);
        }
        if CARRY_ROWS {
            for k in carried_planes.clone() {
                carried[k] = carried[k].wrapping_add(f[k].b);
            }
        }
    });
    written
}

/// Whether [`raster`] carries the planes from row to row.
const CARRY_ROWS: bool = cfg!(fixel_mul16);

/// Draws the covered pixels `xl..=xr` of row `py` (within the band and the
/// screen): the planes at the row's first pixel, then [`draw_span`].
/// `carried`: the planes at the row's first pixel when [`CARRY_ROWS`].
/// Returns the number of pixels rasterized. Out of line, so that the row
/// walk keeps its bounds in registers (on ARMv6-M, inlined: fewer
/// registers to save, and the carried planes stay where they are; on
/// 64-bit hosts, with twice the registers, inlined too: nearest 16-px
/// frames 43.98 M -> 43.64 M instructions, per pixel 73.76 M -> 73.32 M;
/// with the planes carried as well, 43.60 M and 73.46 M).
#[cfg_attr(any(fixel_mul16, target_pointer_width = "64"), inline(always))]
#[cfg_attr(not(any(fixel_mul16, target_pointer_width = "64")), inline(never))]
#[allow(clippy::too_many_arguments)]
fn draw_row<S: Shader<N>, const N: usize, const DEPTH: bool, I: Interpolation>(
    fb: &mut Framebuffer<'_, S::Color>,
    tri: &Triangle<N>,
    shader: &S,
    interp: I,
    py: i32,
    (xl, xr): (i32, i32),
    carried: &[i64; 4],
) -> u32 {
    let y0 = fb.y0() as i32;
    let (a, b) = (xl as usize, xr as usize + 1);
    let Some((pixels, depth)) = fb.span_mut::<DEPTH>((py - y0) as usize, a, b) else {
        return 0;
    };
    // (Rows and columns are within the screen, under MAX_SCREEN <= 2^16.)
    let (x, y) = (xl as u16, py as u16);
    let at = |f: &BaryFn, k: usize| {
        if CARRY_ROWS {
            carried[k]
        } else {
            mul_add_short(mul_add_short(f.c, f.b, y), f.a, x)
        }
    };
    let start: Planes = if N > 0 {
        [0, 1, 2].map(|k| at(&tri.planes[k], k))
    } else {
        [0; 3]
    };
    let z = z_of(at(&tri.zplane, 3));
    draw_span::<S, N, DEPTH, I>(tri, shader, interp, &start, z, pixels, depth)
}

/// `floor(2^32 / n)` for `n` in `2..32` (entry 0 and 1 unused).
const RECIP_SMALL: [u32; 32] = {
    let mut t = [0u32; 32];
    let mut n = 2;
    while n < 32 {
        t[n] = ((1u64 << 32) / n as u64) as u32;
        n += 1;
    }
    t
};

/// The step per pixel from `a` to `b` over `n` pixels (`n` a power of two
/// `2^shift` when `n == 0`, else `1 <= n < 32`), as whole units and a 0.32
/// fraction: carried pixel to pixel it lands within a unit of `b`.
#[inline(always)]
fn step(a: i32, b: i32, shift: u32, n: usize) -> Step {
    let d = b.saturating_sub(a); // (b - a clamped to the i32 range)
    match n {
        // d / 2^shift in 32.32 (shift in 1..32): one shift where 64-bit
        // shifts are native (host nearest 16-px frames 45.10 M -> 44.64 M
        // instructions), else from 32-bit halves.
        0 if cfg!(target_pointer_width = "64") => (i64::from(d) << 32) >> (shift & 31),
        0 => step_pow2_halves(d, shift),
        1 => i64::from(d) << 32, // d
        // d / n in 32.32: |d| <= 2^31 and the reciprocal under 2^31, so the
        // product is under 2^62 and is the step itself (no saturation).
        _ => mul_iu(d, RECIP_SMALL[n % 32]),
    }
}

/// `d / 2^shift` in 32.32 (`shift` in 1..32) from 32-bit halves: the whole
/// part `d >> shift`, the fraction the bits shifted out.
#[inline(always)]
fn step_pow2_halves(d: i32, shift: u32) -> Step {
    (i64::from(d >> (shift & 31)) << 32) | i64::from((d as u32) << ((32 - shift) & 31))
}

/// Draws the span of `pixels` / `depth` (slices of exactly that span), whose
/// first pixel has perspective planes `start` and depth `z`. Returns the
/// number of pixels rasterized (before the depth test): the span's length.
#[inline(always)]
fn draw_span<S, const N: usize, const DEPTH: bool, I: Interpolation>(
    tri: &Triangle<N>,
    shader: &S,
    interp: I,
    start: &Planes,
    z: DepthFine,
    pixels: &mut [S::Color],
    depth: &mut [u16],
) -> u32
where
    S: Shader<N>,
{
    let n = pixels.len() as u32;
    if N == 0 {
        // No varyings: only depth, which is screen-linear, so the row's
        // start and its constant step serve every mode.
        let a = Sample { var: [0; N], z };
        fill::<S, N, DEPTH>(shader, pixels, depth, a, [0; N], tri.dz_dx);
        return n;
    }
    let log2 = match interp.get() {
        Interp::Perspective => {
            per_pixel::<S, N, DEPTH>(tri, shader, start, z, pixels, depth);
            return n;
        }
        // Screen-linear values are exact at every 32nd pixel and linear
        // between: the affine interpolation itself (set up with equal 1/h).
        Interp::Affine | Interp::Span32 => 5,
        Interp::Span8 => 3,
        Interp::Span16 => 4,
    };
    segments::<S, N, DEPTH>(tri, shader, log2, start, z, pixels, depth);
    n
}

/// Exact perspective at every pixel: the planes step right by exact
/// integer increments and the mean is taken at each pixel ([`Run`]: the
/// shifted planes themselves step, so a pixel needs no normalisation);
/// depth steps by its exact change per pixel. Out of line: its loop keeps
/// more of its state in registers than inside the row walk.
#[inline(never)]
fn per_pixel<S: Shader<N>, const N: usize, const DEPTH: bool>(
    tri: &Triangle<N>,
    shader: &S,
    start: &Planes,
    z: DepthFine,
    pixels: &mut [S::Color],
    depth: &mut [u16],
) {
    // The loop with the shader's colour function chosen once for the row
    // (a material may pass one specialised to its table).
    shader.with_shade(PerPixel::<'_, '_, S::Color, N, DEPTH> {
        tri,
        start,
        z,
        pixels,
        depth,
    });
}

/// [`per_pixel`]'s loop, as the [`ShadeBody`] its shader runs.
struct PerPixel<'t, 'p, C, const N: usize, const DEPTH: bool> {
    tri: &'t Triangle<N>,
    start: &'t Planes,
    z: DepthFine,
    pixels: &'p mut [C],
    depth: &'p mut [u16],
}

impl<C, const N: usize, const DEPTH: bool> ShadeBody<N, C> for PerPixel<'_, '_, C, N, DEPTH> {
    type Out = ();
    #[inline(always)]
    fn call(self, shade: impl Fn(&[i32; N]) -> C) {
        let PerPixel {
            tri,
            start,
            z,
            pixels,
            depth,
        } = self;
        let d = tri.planes_step(1);
        let dz = tri.dz_dx as u32;
        let n = if DEPTH {
            pixels.len().min(depth.len())
        } else {
            pixels.len()
        };
        let mut i = 0;
        while i < n {
            // (Pixel offsets are under MAX_SCREEN <= 2^16.)
            let p = planes_add(*start, tri.planes_step(i as u16));
            let zi = z.wrapping_add(dz.wrapping_mul(i as u32));
            // A run of pixels with one shift, up to the pixel where it
            // changes; beyond the triangle's normal range, this pixel alone
            // as a knot. (One `draw` in the loop: the shade function is
            // inlined at its one call.)
            let (run, end) = match Run::new(&p, &d) {
                Some(run) => (run, n),
                None => (Run::knot(&p), i + 1),
            };
            let (Some(px), Some(zb)) = (
                pixels.get_mut(i..end),
                if DEPTH {
                    depth.get_mut(i..end)
                } else {
                    Some(&mut [][..])
                },
            ) else {
                return;
            };
            // (At least the first pixel: a knot's run passes its check.)
            i += run.draw::<C, N, DEPTH>(tri, &shade, zi, dz, px, zb).max(1);
        }
    }
}

/// The perspective planes of a run of pixels along a row, shifted left by
/// `32 - s` (wrapping), with `s` the knot's shift ([`knot_shift`]) at the
/// run's first pixel: each one's top half is the plane shifted right by
/// `s` (its low 32 bits), which is what [`Triangle::resolve`] takes of it,
/// and they step by the steps shifted alike, exactly. The shift holds
/// while `Q`'s top half has its top bit at bit 29, which it can tell
/// exactly because `Q` moves by less than `2^(30 + s)` a pixel: from
/// `[2^29, 2^30)`, the shifted `Q` cannot leave the `i32` range in one
/// step.
struct Run {
    /// `P_1`, `P_2`, `Q`, shifted.
    r: [u64; 3],
    /// Their steps, shifted.
    a: [u64; 3],
}

impl Run {
    /// The run starting where the planes are `p`, stepping by `d`; `None`
    /// where `Q` is beyond the triangle's range (or moves too fast).
    #[inline(always)]
    fn new(p: &Planes, d: &Planes) -> Option<Run> {
        let s = knot_shift(p[2]);
        // Q >> s in [2^29, 2^30): the shift is the one Q's top bit gives.
        // (The 64-bit shifts by a variable amount from 32-bit halves on
        // ARMv6-M, where each was a library call: IntVertices per pixel
        // 389.2 -> 371.6 insns/px.)
        if sar64(p[2], s) >> 29 != 1 || d[2].unsigned_abs() >= shl64(1, s + 30) as u64 {
            return None;
        }
        let k = 32 - s; // 1..=32
        Some(Run {
            r: p.map(|v| shl64(v, k) as u64),
            a: d.map(|v| shl64(v, k) as u64),
        })
    }

    /// One pixel where the planes are `p`, whatever `Q` is: `Q`, `P_1`,
    /// `P_2` shifted as a knot shifts them ([`shifted`]), as a run with no
    /// step. Its check holds (the den's bit 29 is set, bit 30 clear), and
    /// its pixel is the knot's ([`Triangle::resolve`] with the counted shift).
    #[inline(always)]
    fn knot(p: &Planes) -> Run {
        let (den, p1, p2) = shifted(p);
        let up = |v: u32| u64::from(v) << 32;
        Run {
            r: [up(p1 as u32), up(p2 as u32), up(den)],
            a: [0; 3],
        }
    }

    /// Draws pixels from the first of `pixels` while the run's shift holds
    /// (the first always); returns how many.
    #[inline(always)]
    fn draw<C, const N: usize, const DEPTH: bool>(
        mut self,
        tri: &Triangle<N>,
        shade: &impl Fn(&[i32; N]) -> C,
        mut z: DepthFine,
        dz: u32,
        pixels: &mut [C],
        depth: &mut [u16],
    ) -> usize {
        let top = |r: u64| (r >> 32) as u32;
        let mut done = 0;
        if DEPTH {
            for (px, zb) in pixels.iter_mut().zip(depth.iter_mut()) {
                let den = top(self.r[2]);
                if den >> 29 != 1 {
                    break;
                }
                let sz = (z >> DEPTH_FINE_BITS) as u16;
                if sz < *zb {
                    *zb = sz;
                    let l = knot_weights(den, top(self.r[0]) as i32, top(self.r[1]) as i32);
                    *px = shade(&tri.mix(l));
                }
                for k in 0..3 {
                    self.r[k] = self.r[k].wrapping_add(self.a[k]);
                }
                z = z.wrapping_add(dz);
                done += 1;
            }
        } else {
            for px in pixels.iter_mut() {
                let den = top(self.r[2]);
                if den >> 29 != 1 {
                    break;
                }
                let l = knot_weights(den, top(self.r[0]) as i32, top(self.r[1]) as i32);
                *px = shade(&tri.mix(l));
                for k in 0..3 {
                    self.r[k] = self.r[k].wrapping_add(self.a[k]);
                }
                done += 1;
            }
        }
        done
    }
}

/// Exact values at the endpoints of segments of `1 << log2` pixels and at
/// the row's last pixel, linear in between.
#[inline]
fn segments<S: Shader<N>, const N: usize, const DEPTH: bool>(
    tri: &Triangle<N>,
    shader: &S,
    log2: u32,
    start: &Planes,
    z: DepthFine,
    pixels: &mut [S::Color],
    depth: &mut [u16],
) {
    let len_all = pixels.len();
    let seg = 1usize << log2;
    if !cfg!(fixel_small) && len_all == 1 {
        // One pixel (a row in six here): its knot.
        let var = tri.resolve(start);
        if cfg!(any(fixel_mul16, target_pointer_width = "64")) {
            // On ARMv6-M and 64-bit hosts with a step of 0, as the loop
            // below takes them.
            let a = Sample { var, z };
            let dd: &mut [u16] = if DEPTH { depth } else { &mut [] };
            fill::<S, N, DEPTH>(shader, pixels, dd, a, [0; N], tri.dz_dx);
            return;
        }
        // On the M4 shaded here, as the span loop's first pixel is, with no
        // call of the loop: nearest span16 70.5 -> 70.2 insns/px, bilinear
        // 140.7 -> 140.2. (On ARMv6-M, where LLVM then spilled more,
        // 215.8 -> 216.3; on the host nearest 16-px frames 42.59 M ->
        // 42.73 M instructions, bilinear 83.79 M -> 83.41 M.)
        let zz = (z >> DEPTH_FINE_BITS) as u16;
        if let Some(p) = pixels.first_mut() {
            if !DEPTH {
                *p = shader.shade(&var);
            } else if let Some(d) = depth.first_mut()
                && zz < *d
            {
                *d = zz;
                *p = shader.shade(&var);
            }
        }
        return;
    }
    if !cfg!(fixel_small) && (2..=seg).contains(&len_all) {
        // One segment (most rows): its two knots, as the loop below takes
        // them, without the loop's bookkeeping. (Two more copies of the
        // knot: not in builds for size.)
        let a = Sample {
            var: tri.resolve(start),
            z,
        };
        let b = tri.resolve(&tri.planes_ahead(start, len_all as u16 - 1));
        let mut dv = [0; N];
        for k in 0..N {
            dv[k] = step(a.var[k], b[k], log2, len_all - 1);
        }
        let dd: &mut [u16] = if DEPTH { depth } else { &mut [] };
        fill::<S, N, DEPTH>(shader, pixels, dd, a, dv, tri.dz_dx);
        return;
    }
    let d = tri.planes_step(seg as u16);
    // Knot by knot: the row's first pixel, then each segment's end — the
    // next one's first pixel for a whole segment, the row's last pixel for
    // the last (partial) one. One `resolve` serves them all. Depth steps
    // by its exact change per pixel from the row's start.
    let dz = tri.dz_dx as u32;
    let mut p = *start;
    let mut a = Sample { var: [0; N], z };
    let (mut begin, mut len, mut n) = (0usize, 0usize, 0usize);
    loop {
        // (A one-pixel segment ends where it starts.)
        let b = if len == 1 { a.var } else { tri.resolve(&p) };
        if len > 0 {
            let mut dv = [0; N];
            for k in 0..N {
                dv[k] = step(a.var[k], b[k], log2, n);
            }
            let end = begin + len;
            let dd: &mut [u16] = if DEPTH {
                depth.get_mut(begin..end).unwrap_or_default()
            } else {
                &mut []
            };
            if let Some(px) = pixels.get_mut(begin..end) {
                fill::<S, N, DEPTH>(shader, px, dd, a, dv, tri.dz_dx);
            }
            begin = end;
        }
        if begin >= len_all {
            break;
        }
        a = Sample {
            var: b,
            z: z.wrapping_add(dz.wrapping_mul(begin as u32)),
        };
        len = seg.min(len_all - begin);
        if begin + seg < len_all {
            p = planes_add(p, d);
            n = 0;
        } else {
            p = tri.planes_ahead(&p, len as u16 - 1);
            n = len - 1;
        }
    }
}
/// The hot loop: the shader's span loop ([`Shader::shade_span`]), out of
/// line ([`fill_apart`]) unless the shader's loop is out of line already.
#[inline(always)]
fn fill<S: Shader<N>, const N: usize, const DEPTH: bool>(
    shader: &S,
    pixels: &mut [S::Color],
    depth: &mut [u16],
    s: Sample<N>,
    dv: [Step; N],
    dz: i32,
) {
    if S::SPAN_LOOP_OUT_OF_LINE {
        shader.shade_span::<DEPTH>(pixels, depth, s.var, dv, s.z, dz);
    } else {
        fill_apart::<S, N, DEPTH>(shader, pixels, depth, &s, &dv, dz);
    }
}

/// [`fill`] kept out of line: inside the row's function its loop variables
/// would be spilled to the stack; alone it keeps them in registers.
#[inline(never)]
fn fill_apart<S: Shader<N>, const N: usize, const DEPTH: bool>(
    shader: &S,
    pixels: &mut [S::Color],
    depth: &mut [u16],
    s: &Sample<N>,
    dv: &[Step; N],
    dz: i32,
) {
    shader.shade_span::<DEPTH>(pixels, depth, s.var, *dv, s.z, dz);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The power-of-two step is `d 2^(32 - shift)` exactly, in both forms
    /// (the native shift on 64-bit hosts, the halves elsewhere).
    #[test]
    fn pow2_steps_are_exact() {
        let mut x = 0x2545_f491_u32;
        for i in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let d = match i % 4 {
                0 => x as i32,
                1 => (x as i32) >> (x % 31),
                2 => [i32::MIN, i32::MAX, 0, -1, 1][i % 5],
                _ => (x % 4096) as i32 - 2048,
            };
            for shift in 1..32 {
                let exact = (i64::from(d) << 32) >> shift;
                assert_eq!(step_pow2_halves(d, shift), exact, "{d} {shift}");
                assert_eq!(step(0, d, shift, 0), exact, "{d} {shift}");
            }
        }
    }
}

//! Texture filtering in `f64` (conventions §5 and §6).

use super::material::{Filter, Origin, RefTexture, RefVolume, Wrap};

/// The weight of the upper texel for a fraction `f` in `[0, 1)`: `f` for
/// nearest and bilinear, `3f^2 - 2f^3` for Hermite.
pub fn weight(filter: Filter, f: f64) -> f64 {
    match filter {
        Filter::Nearest | Filter::Bilinear => f,
        Filter::Hermite => f * f * (3.0 - 2.0 * f),
    }
}

/// Rounds a channel value to the nearest 8-bit value, halves up, clamped to `0..=255`.
pub fn round8(x: f64) -> u8 {
    if x.is_nan() {
        return 0;
    }
    (x + 0.5).floor().clamp(0.0, 255.0) as u8
}

/// Distance of `x` to the nearest integer (a texel boundary in texel space).
pub fn boundary_dist(x: f64) -> f64 {
    (x - x.round()).abs()
}

fn floor_i64(x: f64) -> i64 {
    // Saturating: NaN becomes 0, huge values the extremes.
    x.floor() as i64
}

/// The (integer index, upper weight) pair for one axis of a filtered lookup at
/// texel-space coordinate `s`.
fn axis(filter: Filter, origin: Origin, s: f64) -> (i64, f64) {
    let s = match origin {
        Origin::Centre => s - 0.5,
        Origin::Corner => s,
    };
    let i = s.floor();
    (floor_i64(i), weight(filter, s - i))
}

fn texel2(tex: &RefTexture, i: i64, j: i64) -> [f64; 3] {
    let (w, h) = tex.size();
    let x = tex.wrap_u.apply(i, w) as u32;
    let y = tex.wrap_v.apply(j, h) as u32;
    tex.texels.get_pixel(x, y).0.map(f64::from)
}

/// The filtered, unrounded colour of `tex` at `(u, v)` (texel space
/// `s = u W`, `t = v H`). An empty texture gives black.
pub fn sample_2d(tex: &RefTexture, u: f64, v: f64) -> [f64; 3] {
    let (w, h) = tex.size();
    if w == 0 || h == 0 {
        return [0.0; 3];
    }
    let (s, t) = (u * w as f64, v * h as f64);
    match tex.filter {
        Filter::Nearest => texel2(tex, floor_i64(s), floor_i64(t)),
        Filter::Bilinear | Filter::Hermite => {
            let (i, f) = axis(tex.filter, tex.origin, s);
            let (j, g) = axis(tex.filter, tex.origin, t);
            let c00 = texel2(tex, i, j);
            let c10 = texel2(tex, i.saturating_add(1), j);
            let c01 = texel2(tex, i, j.saturating_add(1));
            let c11 = texel2(tex, i.saturating_add(1), j.saturating_add(1));
            let mut out = [0.0; 3];
            for (k, o) in out.iter_mut().enumerate() {
                *o = (1.0 - f) * (1.0 - g) * c00[k]
                    + f * (1.0 - g) * c10[k]
                    + (1.0 - f) * g * c01[k]
                    + f * g * c11[k];
            }
            out
        }
    }
}

/// Volume texel-space coordinates of the object-space point `p`:
/// `(q.x W, q.y H, q.z D)` with `q = p * scale + offset`.
pub fn volume_coords(vol: &RefVolume, p: [f64; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (a, o) in out.iter_mut().enumerate() {
        *o = (p[a] * vol.scale[a] + vol.offset[a]) * vol.size[a] as f64;
    }
    out
}

/// The filtered, unrounded colour of `vol` at object-space point `p` with
/// `filter` (repeat, origin centre). An empty volume gives black.
pub fn sample_3d(vol: &RefVolume, filter: Filter, p: [f64; 3]) -> [f64; 3] {
    if vol.size.contains(&0) {
        return [0.0; 3];
    }
    let s = volume_coords(vol, p);
    let fetch = |idx: [i64; 3]| {
        let [x, y, z] = [0, 1, 2].map(|a| Wrap::Repeat.apply(idx[a], vol.size[a]));
        vol.texel(x, y, z).map(f64::from)
    };
    match filter {
        Filter::Nearest => fetch(s.map(floor_i64)),
        Filter::Bilinear | Filter::Hermite => {
            let ax = s.map(|c| axis(filter, Origin::Centre, c));
            let mut out = [0.0; 3];
            for corner in 0..8 {
                let mut wgt = 1.0;
                let mut idx = [0i64; 3];
                for a in 0..3 {
                    let (i, f) = ax[a];
                    if corner >> a & 1 == 1 {
                        wgt *= f;
                        idx[a] = i.saturating_add(1);
                    } else {
                        wgt *= 1.0 - f;
                        idx[a] = i;
                    }
                }
                let c = fetch(idx);
                for k in 0..3 {
                    out[k] += wgt * c[k];
                }
            }
            out
        }
    }
}

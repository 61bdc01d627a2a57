//! Solid textures (stripes and marble, conventions §7) and the sphere map (§8), in `f64`.

use super::material::{Filter, RefVolume, StripeKind};
use super::texture::sample_3d;
use core::f64::consts::PI;

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The argument of the sine for stripes at `x_p`: `x_p` for hard stripes,
/// `pi x_p / w` otherwise.
pub fn stripe_arg(kind: StripeKind, x_p: f64, w: f64) -> f64 {
    match kind {
        StripeKind::Hard => x_p,
        StripeKind::Width | StripeKind::Smooth => PI * x_p / w,
    }
}

/// Distance of a sine argument to the nearest stripe boundary (a multiple of pi), in radians.
pub fn arg_boundary_dist(arg: f64) -> f64 {
    (arg - PI * (arg / PI).round()).abs()
}

/// The unrounded colour of a stripe function whose sine argument is `arg`.
pub fn stripe_color(kind: StripeKind, arg: f64, c0: [u8; 3], c1: [u8; 3]) -> [f64; 3] {
    let s = arg.sin();
    match kind {
        StripeKind::Hard | StripeKind::Width => {
            if s > 0.0 {
                c0.map(f64::from)
            } else {
                c1.map(f64::from)
            }
        }
        StripeKind::Smooth => {
            let t = (1.0 + s) / 2.0;
            let mut out = [0.0; 3];
            for k in 0..3 {
                out[k] = (1.0 - t) * f64::from(c0[k]) + t * f64::from(c1[k]);
            }
            out
        }
    }
}

/// Stripes at object-space point `p`: the unrounded colour and the sine's argument.
pub fn stripes(
    kind: StripeKind,
    dir: [f64; 3],
    w: f64,
    c0: [u8; 3],
    c1: [u8; 3],
    p: [f64; 3],
) -> ([f64; 3], f64) {
    let arg = stripe_arg(kind, dot(p, dir), w);
    (stripe_color(kind, arg, c0, c1), arg)
}

/// Value noise in `[0, 1]`: the gray volume sampled tri-Hermite at `p`
/// (first channel, unrounded) divided by 255.
pub fn noise(volume: &RefVolume, p: [f64; 3]) -> f64 {
    sample_3d(volume, Filter::Hermite, p)[0] / 255.0
}

/// Marble at `p`: smooth stripes of `x_p + amplitude (noise(p) - 0.5)`.
/// Returns the unrounded colour and the sine's argument.
#[allow(clippy::too_many_arguments)]
pub fn marble(
    dir: [f64; 3],
    w: f64,
    amplitude: f64,
    volume: &RefVolume,
    c0: [u8; 3],
    c1: [u8; 3],
    p: [f64; 3],
) -> ([f64; 3], f64) {
    let x = dot(p, dir) + amplitude * (noise(volume, p) - 0.5);
    let arg = stripe_arg(StripeKind::Smooth, x, w);
    (stripe_color(StripeKind::Smooth, arg, c0, c1), arg)
}

/// The sphere map of `p` (conventions §8): `u = atan2(z, x) / 2 pi` mod 1 in
/// `[0, 1)`, `v = acos(y / |p|) / pi` in `[0, 1]`. The origin maps to `(0, 0)`.
pub fn sphere_uv(p: [f64; 3]) -> [f64; 2] {
    let r = dot(p, p).sqrt();
    if r == 0.0 || !r.is_finite() {
        return [0.0, 0.0];
    }
    let phi = (p[1] / r).clamp(-1.0, 1.0).acos();
    let theta = p[2].atan2(p[0]);
    let mut u = (theta / (2.0 * PI)).rem_euclid(1.0);
    if u >= 1.0 {
        u = 0.0;
    }
    [u, phi / PI]
}

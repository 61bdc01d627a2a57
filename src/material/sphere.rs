//! Sphere mapping (notes 11.2, conventions §8): `[0,1] x [0,1] -> [0, pi] x
//! [-pi, pi]`, `u = atan2(z, x) / 2 pi mod 1`, `v = acos(y / |p|) / pi`.
//!
//! Two ways:
//! * per vertex: [`MeshBuf::uv_sphere`](crate::MeshBuf::uv_sphere) stores
//!   this uv at its vertices (seam vertices duplicated), drawn with any
//!   texture shader such as [`Textured`](super::Textured); [`sphere_uv`]
//!   gives the same map for any point, in `f32`;
//! * per pixel: [`SphereMap`] interpolates the object-space point and takes
//!   `(u, v)` at every pixel with fixed-point CORDIC (no seam, no pole
//!   pinching, error about 3e-5 rad: 1/200 texel on a 1024 x 512 map).

use core::marker::PhantomData;

use embedded_graphics_core::pixelcolor::{PixelColor, Rgb888};

use super::filter::Filter;
use super::sampler::Sampler;
use super::texture::{TEXEL_FRAC_BITS, Texel, TexelCoord, rgb888};
use super::trig;
use crate::{Corner, Shader};

/// Scales three points by a common factor so the largest component is
/// 2^28, as `i32` (the sphere map only needs directions). A NaN or infinite
/// component gives the origin (whose map is `(0, 0)`).
fn scaled_points(p: [[f32; 3]; 3]) -> [[i32; 3]; 3] {
    let mut m: f32 = 0.0;
    for c in p.iter().flatten() {
        if !c.is_finite() {
            return [[0; 3]; 3];
        }
        let a = if *c < 0.0 { -*c } else { *c };
        if a > m {
            m = a;
        }
    }
    if !(m > 0.0) {
        return [[0; 3]; 3];
    }
    let k = 268_435_456.0 / m;
    p.map(|c| c.map(|x| (x * k) as i32))
}

/// `(u, v)` of a point on a sphere centred at the origin (conventions §8),
/// from the same fixed-point angles as [`SphereMap`]: `u` in `[0, 1)`, `v`
/// in `[0, 1]`. `(0, 0, 0)` gives `(0, 0)`; so does a NaN.
///
/// ```
/// let [u, v] = fixel::material::sphere::sphere_uv([0.0, 0.0, -2.0]);
/// assert!((u - 0.75).abs() < 1e-4 && (v - 0.5).abs() < 1e-4);
/// ```
pub fn sphere_uv(p: [f32; 3]) -> [f32; 2] {
    let [q, _, _] = scaled_points([p; 3]);
    let (u, v) = trig::sphere_angles(q[0], q[1], q[2]);
    // 2^-32 and 2^-31, taken in two exact steps each.
    let u = (u >> 8) as f32 / 16_777_216.0;
    let v = (v >> 7) as f32 / 16_777_216.0;
    [u, v]
}

/// A texture sphere-mapped per pixel from the interpolated object-space
/// point (conventions §8), filter `F`, output colour `O`. Use
/// [`Wrap::Repeat`](super::Wrap) for `u` (the default) so filtering crosses
/// the seam, [`Wrap::Clamp`](super::Wrap) for `v` to keep the poles clean.
/// Varyings: the point, scaled per triangle (any scale: only the direction
/// matters), 3 x `i32`.
///
/// ```
/// use embedded_graphics_core::pixelcolor::{Rgb565, Rgb888};
/// use fixel::material::{Bilinear, Sampler, SphereMap, Texture, Wrap};
/// use fixel::{Corner, Shader};
/// let t: [Rgb888; 8] = core::array::from_fn(|i| Rgb888::new(i as u8 * 30, 0, 0));
/// let s = Sampler::new(Texture::new(&t, 4, 2).unwrap()).wrap(Wrap::Repeat, Wrap::Clamp);
/// let globe = SphereMap::<_, Bilinear, Rgb565>::new(s);
/// let c = Corner { position: [1.0, 0.0, 0.0], uv: [0.0; 2], color: [255; 3] };
/// let _ = globe.shade(&globe.triangle(&[c; 3])[0]);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct SphereMap<'a, C, F, O = Rgb888> {
    sampler: Sampler<'a, C>,
    size: [u32; 2],
    _m: PhantomData<(F, O)>,
}

impl<'a, C: Texel, F: Filter, O> SphereMap<'a, C, F, O> {
    /// The shader.
    pub fn new(sampler: Sampler<'a, C>) -> Self {
        let t = sampler.texture();
        SphereMap {
            sampler,
            size: [t.width() as u32, t.height() as u32],
            _m: PhantomData,
        }
    }

    /// Texel-space `(s, t)` ([`TexelCoord`] bits, before the origin shift)
    /// of an interpolated point.
    #[inline(always)]
    fn coords(&self, v: &[i32; 3]) -> (i32, i32) {
        let (u, vv) = trig::sphere_angles(v[0], v[1], v[2]);
        // u: 2^32 per turn, to 0.16 (rounded, may reach 1.0 = the seam);
        // v: 2^31 for 1, to 0.16. Times the size (< 2^15): 16 fractional bits.
        let u16 = (u >> 15).div_ceil(2);
        let v16 = (vv >> 14).div_ceil(2);
        let sh = 16 - TEXEL_FRAC_BITS;
        let s = (u16 * self.size[0]) >> sh;
        let t = (v16 * self.size[1]) >> sh;
        (s as i32, t as i32)
    }
}

impl<C: Texel, F: Filter, O: PixelColor + From<Rgb888>> Shader<3> for SphereMap<'_, C, F, O> {
    type Color = O;
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; 3]; 3] {
        scaled_points(corners.each_ref().map(|c| c.position))
    }
    #[inline(always)]
    fn shade(&self, v: &[i32; 3]) -> O {
        let (s, t) = self.coords(v);
        let (s, t) = self.sampler.shift_coords::<F>(s, t);
        O::from(rgb888(self.sampler.filter::<F>(
            TexelCoord::from_bits(s),
            TexelCoord::from_bits(t),
        )))
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::material::{Nearest, Texture, Wrap};
    use embedded_graphics_core::pixelcolor::RgbColor;
    use std::f64::consts::PI;
    use std::vec::Vec;

    #[test]
    fn sphere_uv_matches_f64_and_mesh() {
        let mut worst: f64 = 0.0;
        let mesh = crate::MeshBuf::<{ 33 * 17 }, { 2 * 32 * 16 }>::uv_sphere(32, 16).unwrap();
        for (p, uv) in mesh.positions.iter().zip(mesh.uvs.iter()) {
            let got = sphere_uv(*p);
            // The mesh's seam column has u = 1, the map gives 0 there; poles: any u.
            let du = (f64::from(got[0]) - f64::from(uv[0])).abs();
            let du = du.min((du - 1.0).abs());
            if uv[1] > 0.0 && uv[1] < 1.0 {
                worst = worst.max(du * 2.0 * PI);
            }
            worst = worst.max((f64::from(got[1]) - f64::from(uv[1])).abs() * PI);
        }
        std::println!("sphere_uv vs uv_sphere vertices: max error {worst:e} rad");
        assert!(worst < 2e-4, "{worst}");
        assert_eq!(sphere_uv([0.0; 3]), [0.0, 0.0]);
        assert_eq!(sphere_uv([0.0, 2.0, 0.0]), [0.0, 0.0]);
        assert_eq!(sphere_uv([0.0, -2.0, 0.0]), [0.0, 1.0]);
        assert_eq!(sphere_uv([f32::NAN, 1.0, 0.0]), [0.0, 0.0]);
    }

    /// Per pixel through the varyings: the texel picked by nearest is the
    /// f64 map's texel, except within 1/16 texel of a texel edge.
    #[test]
    fn per_pixel_nearest_matches_f64() {
        let (w, h) = (1024usize, 512usize);
        let t: Vec<Rgb888> = (0..w * h)
            .map(|i| Rgb888::new(i as u8, (i >> 8) as u8, (i >> 16) as u8))
            .collect();
        let s = Sampler::new(Texture::new(&t, w, h).unwrap()).wrap(Wrap::Repeat, Wrap::Clamp);
        let map = SphereMap::<_, Nearest, Rgb888>::new(s);
        let mut x = 77u32;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x as f64 / 4_294_967_296.0
        };
        let mut bad = 0;
        let mut worst: f64 = 0.0;
        for _ in 0..20000 {
            let p = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5].map(|c| (c * 3.0) as f32);
            let v = map.triangle(
                &[Corner {
                    position: p,
                    uv: [0.0; 2],
                    color: [255; 3],
                }; 3],
            )[0];
            let (si, ti) = map.coords(&v);
            let q = p.map(f64::from);
            let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
            let u = (q[2].atan2(q[0]) / (2.0 * PI)).rem_euclid(1.0);
            let vv = (q[1] / n).acos() / PI;
            let (sf, tf) = (u * w as f64, vv * h as f64);
            let ds = (f64::from(si) / 4096.0 - sf).abs();
            let ds = ds.min((ds - w as f64).abs());
            worst = worst.max(ds).max((f64::from(ti) / 4096.0 - tf).abs());
            let got = map.shade(&v);
            let (i, j) = ((sf.floor() as usize) % w, (tf.floor() as usize).min(h - 1));
            if got != t[j * w + i] {
                let edge = (sf - sf.round()).abs().min((tf - tf.round()).abs());
                assert!(edge < 1.0 / 16.0, "p {p:?}");
                bad += 1;
            }
        }
        std::println!(
            "sphere map per pixel: max texel-space error {worst:e} texel on 1024x512, {bad} edge texels differ"
        );
        assert!(worst < 1.0 / 16.0);
    }

    #[test]
    fn constant_texture_and_wild_points() {
        let t = [Rgb888::new(9, 99, 199); 6];
        let s = Sampler::new(Texture::new(&t, 3, 2).unwrap()).wrap(Wrap::Repeat, Wrap::Clamp);
        let map = SphereMap::<_, crate::material::Hermite, Rgb888>::new(s);
        for p in [
            [0.0f32; 3],
            [f32::NAN, 1.0, 2.0],
            [1e30, -1e30, 3.0],
            [0.0, -1.0, 0.0],
            [1e-30, 0.0, 0.0],
        ] {
            let c = Corner {
                position: p,
                uv: [0.0; 2],
                color: [255; 3],
            };
            for v in map.triangle(&[c; 3]) {
                assert_eq!(map.shade(&v), t[0]);
            }
        }
        for v in [[i32::MIN; 3], [i32::MAX; 3], [i32::MIN, i32::MAX, 0]] {
            assert_eq!(map.shade(&v), t[0]);
        }
        assert_eq!(Rgb888::new(9, 99, 199).g(), 99);
    }
}

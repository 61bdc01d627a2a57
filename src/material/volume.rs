//! 3-D texture arrays (notes 11.1, conventions §6): a `W x H x D` table
//! sampled at the interpolated object-space point with nearest, trilinear
//! or tri-Hermite filtering and repeat, and value noise (a random table
//! smoothed tri-Hermite).
//!
//! Varyings are volume texel coordinates in [`TexelCoord`] (20.12), computed
//! per corner in `f64` from `q = p * scale + offset` and reduced by a common
//! integer number of periods per axis, exactly, before scaling.
//!
//! ```
//! use embedded_graphics_core::pixelcolor::{Gray8, Rgb888};
//! use fixel::material::{Hermite, Volume, VolumeSampler, VolumeShader};
//! use fixel::{Corner, Shader};
//! let noise = fixel::material::NOISE_16;
//! let sampler = VolumeSampler::new(Volume::new(&noise, 16, 16, 16).unwrap());
//! let shader = VolumeShader::<_, Hermite, Rgb888>::new(sampler);
//! let c = Corner { position: [0.1, 0.2, 0.3], uv: [0.0; 2], color: [255; 3] };
//! let grey = shader.shade(&shader.triangle(&[c; 3])[0]);
//! ```

use core::marker::PhantomData;

use embedded_graphics_core::pixelcolor::{Gray8, GrayColor, PixelColor, Rgb888};

use super::filter::{Filter, lerp};
use super::texture::{FILTERED_FRAC_BITS, TEXEL_FRAC_BITS, Texel, TexelCoord, check_size, rgb888};
use super::wrap::{Axis, Wrap};
use crate::fmath::floor_f64;
use crate::{Corner, Error, Shader};

/// Largest width, height or depth of a [`Volume`].
pub const MAX_VOLUME_SIZE: usize = 1 << 12;

/// A borrowed `width x height x depth` table of texels, index
/// `x + y W + z W H` (conventions §6).
///
/// ```
/// use embedded_graphics_core::pixelcolor::Gray8;
/// use fixel::{Error, material::Volume};
/// let t = [Gray8::new(0); 8];
/// assert!(Volume::new(&t, 2, 2, 2).is_ok());
/// assert_eq!(Volume::new(&t, 2, 2, 3).unwrap_err(), Error::SliceTooShort { len: 8, needed: 12 });
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Volume<'a, C> {
    texels: &'a [C],
    size: [u32; 3],
    fallback: C,
}

impl<'a, C: Copy> Volume<'a, C> {
    /// A table of the first `width * height * depth` texels of `texels`.
    /// Fails with [`Error::ZeroSize`], [`Error::TooLarge`] or [`Error::SliceTooShort`].
    pub fn new(texels: &'a [C], width: usize, height: usize, depth: usize) -> Result<Self, Error> {
        check_size(&[width, height, depth], MAX_VOLUME_SIZE, texels.len())?;
        let fallback = *texels.first().ok_or(Error::ZeroSize)?;
        Ok(Volume {
            texels,
            size: [width as u32, height as u32, depth as u32],
            fallback,
        })
    }

    /// `[width, height, depth]`.
    pub fn size(&self) -> [usize; 3] {
        self.size.map(|n| n as usize)
    }

    #[inline(always)]
    fn at(&self, x: u32, y: u32, z: u32) -> C {
        let [w, h, _] = self.size.map(|n| n as usize);
        let i = x as usize + w * (y as usize + h * z as usize);
        self.texels.get(i).copied().unwrap_or(self.fallback)
    }
}

/// A volume with repeat on every axis and the map from object space to
/// volume coordinates, `q = p * scale + offset` per axis (one period of
/// the table is `q` in `[0, 1)`).
#[derive(Debug, Clone, Copy)]
pub struct VolumeSampler<'a, C> {
    volume: Volume<'a, C>,
    axes: [Axis; 3],
    scale: [f64; 3],
    offset: [f64; 3],
}

impl<'a, C: Copy> VolumeSampler<'a, C> {
    /// `volume` with `scale = 1` and `offset = 0` (one period per object unit).
    pub fn new(volume: Volume<'a, C>) -> Self {
        VolumeSampler {
            volume,
            axes: volume.size.map(|n| Axis::new(n, Wrap::Repeat)),
            scale: [1.0; 3],
            offset: [0.0; 3],
        }
    }

    /// The same with `q = p * scale + offset`. Fails with
    /// [`Error::BadParameter`] if a value is NaN or infinite.
    pub fn transform(self, scale: [f32; 3], offset: [f32; 3]) -> Result<Self, Error> {
        if scale.iter().chain(offset.iter()).any(|v| !v.is_finite()) {
            return Err(Error::BadParameter(
                "volume scale and offset must be finite",
            ));
        }
        Ok(VolumeSampler {
            scale: scale.map(f64::from),
            offset: offset.map(f64::from),
            ..self
        })
    }

    /// The volume.
    pub fn volume(&self) -> Volume<'a, C> {
        self.volume
    }

    /// Varyings (texel space, [`TexelCoord`] bits, origin shift for `F`) of
    /// three object-space points.
    pub fn varyings<F: Filter>(&self, p: [[f32; 3]; 3]) -> [[i32; 3]; 3] {
        let shift = if F::INTERPOLATES {
            1 << (TEXEL_FRAC_BITS - 1)
        } else {
            0
        };
        let axis = |a: usize| {
            // Exact products of f32 values; q in 32.32 (saturating, NaN 0).
            let q = p.map(|c| {
                let q = f64::from(c[a]) * self.scale[a] + self.offset[a];
                floor_f64(q * 4_294_967_296.0) as i64
            });
            self.axes[a].varyings(q, shift)
        };
        let (x, y, z) = (axis(0), axis(1), axis(2));
        core::array::from_fn(|i| [x[i], y[i], z[i]])
    }

    /// Filter `F` at texel-space varyings `q`, on `K` channels of each texel
    /// given by `channels`: 8.8 results (`0..=65280`).
    #[inline(always)]
    pub fn filter<F: Filter, const K: usize>(
        &self,
        q: [TexelCoord; 3],
        channels: impl Fn(C) -> [u8; K],
    ) -> [u32; K] {
        let q = q.map(TexelCoord::to_bits);
        let [ax, ay, az] = &self.axes;
        let i = q.map(|c| c >> TEXEL_FRAC_BITS);
        if !F::INTERPOLATES {
            let c = channels(self.volume.at(ax.wrap(i[0]), ay.wrap(i[1]), az.wrap(i[2])));
            return c.map(|c| u32::from(c) << FILTERED_FRAC_BITS);
        }
        let w = q.map(|c| F::weight((c & ((1 << TEXEL_FRAC_BITS) - 1)) as u32));
        let (x0, x1) = (ax.wrap(i[0]), ax.wrap(i[0] + 1));
        let (y0, y1) = (ay.wrap(i[1]), ay.wrap(i[1] + 1));
        let (z0, z1) = (az.wrap(i[2]), az.wrap(i[2] + 1));
        let v = &self.volume;
        let plane = |z: u32| {
            let (c00, c10) = (channels(v.at(x0, y0, z)), channels(v.at(x1, y0, z)));
            let (c01, c11) = (channels(v.at(x0, y1, z)), channels(v.at(x1, y1, z)));
            // 8.12 per channel (a convex combination, rounded).
            core::array::from_fn::<u32, K, _>(|k| {
                let top = lerp(c00[k].into(), c10[k].into(), w[0]);
                let bottom = lerp(c01[k].into(), c11[k].into(), w[0]);
                (lerp(top, bottom, w[1]) + (1 << 11)) >> 12
            })
        };
        let (p0, p1) = (plane(z0), plane(z1));
        core::array::from_fn(|k| (lerp(p0[k], p1[k], w[2]) + (1 << 15)) >> 16)
    }
}

/// A volume texture at the interpolated object-space point, filter `F`
/// (nearest, trilinear = [`Bilinear`](super::Bilinear), tri-Hermite =
/// [`Hermite`](super::Hermite)), output colour `O`. Varyings: the point in
/// volume texel space, 3 x [`TexelCoord`].
#[derive(Debug, Clone, Copy)]
pub struct VolumeShader<'a, C, F, O = Rgb888> {
    sampler: VolumeSampler<'a, C>,
    _m: PhantomData<(F, O)>,
}

impl<'a, C: Texel, F: Filter, O> VolumeShader<'a, C, F, O> {
    /// The shader.
    pub fn new(sampler: VolumeSampler<'a, C>) -> Self {
        VolumeShader {
            sampler,
            _m: PhantomData,
        }
    }
}

impl<C: Texel, F: Filter, O: PixelColor + From<Rgb888>> Shader<3> for VolumeShader<'_, C, F, O> {
    type Color = O;
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; 3]; 3] {
        self.sampler
            .varyings::<F>(corners.each_ref().map(|c| c.position))
    }
    #[inline(always)]
    fn shade(&self, v: &[i32; 3]) -> O {
        O::from(rgb888(
            self.sampler
                .filter::<F, 3>(v.map(TexelCoord::from_bits), Texel::rgb),
        ))
    }
}

/// Value noise (conventions §6): a volume of random Gray8 values sampled
/// tri-Hermite with repeat; [`ValueNoise::value`] is in `[0, 1]` as 8.8
/// luma (`0..=65280`).
///
/// ```
/// use fixel::material::{NOISE_16, ValueNoise, Volume};
/// let noise = ValueNoise::new(Volume::new(&NOISE_16, 16, 16, 16).unwrap());
/// ```
#[derive(Debug, Clone, Copy)]
pub struct ValueNoise<'a> {
    sampler: VolumeSampler<'a, Gray8>,
}

impl<'a> ValueNoise<'a> {
    /// Noise from a random table (e.g. [`NOISE_16`] or [`noise_table`]),
    /// one period per object unit.
    pub fn new(volume: Volume<'a, Gray8>) -> Self {
        ValueNoise {
            sampler: VolumeSampler::new(volume),
        }
    }

    /// The same with `q = p * scale + offset` (see [`VolumeSampler::transform`]).
    pub fn transform(self, scale: [f32; 3], offset: [f32; 3]) -> Result<Self, Error> {
        Ok(ValueNoise {
            sampler: self.sampler.transform(scale, offset)?,
        })
    }

    /// Varyings of three object-space points (texel space, 3 x [`TexelCoord`]).
    pub fn varyings(&self, p: [[f32; 3]; 3]) -> [[i32; 3]; 3] {
        self.sampler.varyings::<super::Hermite>(p)
    }

    /// The noise at varyings `q`: 8.8 luma, `0..=65280` for `[0, 1]`.
    #[inline(always)]
    pub fn value(&self, q: [i32; 3]) -> u32 {
        let [l] = self
            .sampler
            .filter::<super::Hermite, 1>(q.map(TexelCoord::from_bits), |g| [g.luma()]);
        l
    }
}

/// `N` pseudo-random Gray8 values (xorshift32 from `seed`, 0 taken as 1):
/// a table for [`ValueNoise`], computable at compile time.
///
/// ```
/// const T: [embedded_graphics_core::pixelcolor::Gray8; 512] = fixel::material::noise_table(7);
/// ```
pub const fn noise_table<const N: usize>(seed: u32) -> [Gray8; N] {
    let mut t = [Gray8::new(0); N];
    let mut x = if seed == 0 { 1 } else { seed };
    let mut i = 0;
    while i < N {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        t[i] = Gray8::new((x >> 24) as u8);
        i += 1;
    }
    t
}

/// A built-in 16 x 16 x 16 random table (4 KiB) for [`ValueNoise`].
pub static NOISE_16: [Gray8; 4096] = noise_table(0x2545_F491);

#[cfg(test)]
mod tests {
    extern crate std;
    use super::super::{Bilinear, Hermite, Nearest};
    use super::*;

    fn reference(v: &Volume<'_, Gray8>, p: [f64; 3], hermite: bool, interp: bool) -> f64 {
        let n = v.size.map(|n| n as i64);
        let sh = if interp { 0.5 } else { 0.0 };
        let s: [f64; 3] = core::array::from_fn(|a| p[a] * n[a] as f64 - sh);
        let i = s.map(f64::floor);
        let at = |d: [i64; 3]| {
            let x: [i64; 3] = core::array::from_fn(|a| (i[a] as i64 + d[a]).rem_euclid(n[a]));
            f64::from(v.texels[(x[0] + n[0] * (x[1] + n[1] * x[2])) as usize].luma())
        };
        if !interp {
            return at([0; 3]);
        }
        let w: [f64; 3] = core::array::from_fn(|a| {
            let f = s[a] - i[a];
            if hermite {
                3.0 * f * f - 2.0 * f * f * f
            } else {
                f
            }
        });
        let mut sum = 0.0;
        for dz in 0..2 {
            for dy in 0..2 {
                for dx in 0..2 {
                    let d = [dx, dy, dz];
                    let wt: f64 = (0..3)
                        .map(|a| if d[a] == 1 { w[a] } else { 1.0 - w[a] })
                        .product();
                    sum += wt * at(d);
                }
            }
        }
        sum
    }

    fn check<F: Filter>(hermite: bool) -> f64 {
        let t: [Gray8; 5 * 4 * 3] = noise_table(3);
        let mut worst: f64 = 0.0;
        for (dims, table) in [([5usize, 4, 3], &t[..]), ([16, 16, 16], &NOISE_16[..])] {
            let v = Volume::new(table, dims[0], dims[1], dims[2]).unwrap();
            let s = VolumeSampler::new(v)
                .transform([0.7, -1.3, 2.0], [0.25, 0.0, -3.5])
                .unwrap();
            let shader = VolumeShader::<_, F, Rgb888>::new(s);
            let mut x = 12345u32;
            let mut rnd = || {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                x as f64 / 4_294_967_296.0
            };
            for k in 0..4000 {
                let scale = if k % 4 == 0 { 20000.0 } else { 4.0 };
                let p = [0, 1, 2].map(|_| ((rnd() - 0.5) * scale) as f32);
                let c = Corner {
                    position: p,
                    uv: [0.0; 2],
                    color: [255; 3],
                };
                let got = shader.shade(&shader.triangle(&[c; 3])[0]);
                let q: [f64; 3] =
                    core::array::from_fn(|a| f64::from(p[a]) * s.scale[a] + s.offset[a]);
                let want = reference(&v, q, hermite, F::INTERPOLATES);
                let err = (f64::from(got.r()) - want).abs();
                if !F::INTERPOLATES {
                    assert_eq!(err, 0.0, "nearest at {p:?}");
                }
                worst = worst.max(err);
            }
        }
        worst
    }

    use embedded_graphics_core::pixelcolor::RgbColor;

    #[test]
    fn volume_filters_match_f64() {
        assert_eq!(check::<Nearest>(false), 0.0);
        let tri = check::<Bilinear>(false);
        let her = check::<Hermite>(true);
        std::println!("trilinear max |fixed - f64| = {tri:.4} LSB, tri-Hermite {her:.4} LSB");
        assert!(tri <= 1.0 && her <= 1.0, "{tri} {her}");
    }

    #[test]
    fn constant_volume_and_noise_range() {
        let t = [Gray8::new(77); 27];
        let s = VolumeSampler::new(Volume::new(&t, 3, 3, 3).unwrap());
        let n = ValueNoise::new(Volume::new(&NOISE_16, 16, 16, 16).unwrap());
        let mut x = 9u32;
        for _ in 0..5000 {
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let q = [
                x as i32 >> 6,
                (x.rotate_left(11) as i32) >> 6,
                (x.rotate_left(22) as i32) >> 6,
            ];
            let c = s.filter::<Hermite, 1>(q.map(TexelCoord::from_bits), |g| [g.luma()]);
            assert_eq!(c, [77 << 8]);
            assert!(n.value(q) <= 255 << 8);
        }
        assert!(Volume::new(&t, 0, 3, 3).is_err());
        assert!(Volume::new(&t, MAX_VOLUME_SIZE + 1, 1, 1).is_err());
        assert!(s.transform([f32::NAN, 1.0, 1.0], [0.0; 3]).is_err());
    }

    #[test]
    fn noise_table_is_spread() {
        let mut hist = [0u32; 4];
        for g in NOISE_16.iter() {
            hist[usize::from(g.luma() >> 6)] += 1;
        }
        assert!(hist.iter().all(|&h| (900..1150).contains(&h)), "{hist:?}");
    }
}

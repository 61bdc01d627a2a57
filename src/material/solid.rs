//! Solid textures (notes 11.1, conventions §7): stripes on the interpolated
//! object-space point, "a 3D texture only called for points p on the
//! surface", and marble (smooth stripes perturbed by value noise).
//!
//! The varying is the stripe phase `x_p / w` in [`HalfTurns`] (16.16, so
//! `sin(pi x_p / w) = sin_pi(phase)`), computed per corner in `f64` and
//! reduced by a common even integer (a whole number of periods `2w`)
//! before conversion, so phases up to `|x_p / w| = 2^15` and beyond keep all
//! 16 fractional bits; the sine then reduces mod 2 by a mask, exactly.
//!
//! ```
//! use embedded_graphics_core::pixelcolor::{Rgb888, RgbColor};
//! use fixel::material::{SmoothStripes, Stripes};
//! use fixel::{Corner, Shader};
//! let hard = Stripes::<Rgb888>::new([1.0, 0.0, 0.0], 0.25, Rgb888::RED, Rgb888::BLUE).unwrap();
//! let c = Corner { position: [0.1, 5.0, 5.0], uv: [0.0; 2], color: [255; 3] };
//! assert_eq!(hard.shade(&hard.triangle(&[c; 3])[0]), Rgb888::RED); // sin(0.4 pi) > 0
//! let smooth = SmoothStripes::<Rgb888>::new([0.0, 1.0, 0.0], 2.0, Rgb888::BLACK, Rgb888::WHITE).unwrap();
//! let c = Corner { position: [0.0, 1.0, 0.0], uv: [0.0; 2], color: [255; 3] };
//! assert_eq!(smooth.shade(&smooth.triangle(&[c; 3])[0]), Rgb888::WHITE); // t = 1
//! assert!(Stripes::<Rgb888>::new([1.0, 0.0, 0.0], 0.0, Rgb888::RED, Rgb888::BLUE).is_err());
//! ```

use core::marker::PhantomData;

use embedded_graphics_core::pixelcolor::{Gray8, PixelColor, Rgb888, RgbColor};

use super::trig::{HalfTurns, sin_pi};
use super::volume::ValueNoise;
use crate::fmath::floor_f64;
use crate::{Corner, Error, Shader};

/// The stripe phase of three points, `dot(p, dir) / w` with `dir_w = dir / w`,
/// in [`HalfTurns`] bits, reduced by a common even integer. Saturates past
/// a span of 2^15 half periods within one triangle.
fn phases(dir_w: &[f64; 3], p: [[f32; 3]; 3]) -> [i32; 3] {
    // Products of f32 values are exact in f64; the sums round at 2^-53.
    let a = p.map(|p| {
        f64::from(p[0]) * dir_w[0] + f64::from(p[1]) * dir_w[1] + f64::from(p[2]) * dir_w[2]
    });
    let min = a[0].min(a[1]).min(a[2]);
    let k = 2.0 * floor_f64(min * 0.5);
    a.map(|a| {
        let r = (a - k) * 65536.0; // a - k rounds at most at 2^-53 |a|
        let r = floor_f64(r + 0.5);
        // Saturating; NaN (a NaN position) gives 0.
        if r >= 2_147_483_647.0 {
            i32::MAX
        } else {
            r as i32
        }
    })
}

/// Checks a stripe direction and width; `dir / w` in `f64`.
fn direction(dir: [f32; 3], width: f32) -> Result<[f64; 3], Error> {
    if !(width > 0.0) || !width.is_finite() {
        return Err(Error::BadParameter(
            "stripe width must be finite and positive",
        ));
    }
    if dir.iter().any(|d| !d.is_finite()) {
        return Err(Error::BadParameter("stripe direction must be finite"));
    }
    Ok(dir.map(|d| f64::from(d) / f64::from(width)))
}

/// Hard stripes of width `w` along `dir` (conventions §7): `c0` where
/// `sin(pi x_p / w) > 0`, `c1` elsewhere, `x_p = dot(p, dir)`. The notes'
/// first stripes, `sin(x_p) > 0`, are [`Stripes::unit`] (`w = pi`).
/// Varying: the phase, [`HalfTurns`]. The sign of the sine is read from the
/// phase bits (exact), so the per-pixel cost is a mask and a compare.
#[derive(Debug, Clone, Copy)]
pub struct Stripes<O> {
    dir_w: [f64; 3],
    c0: O,
    c1: O,
}

impl<O: PixelColor> Stripes<O> {
    /// Stripes of width `width` along `dir` (not normalised: `x_p` is the
    /// plain dot product). Fails with [`Error::BadParameter`] if `width` is
    /// zero, negative, NaN or infinite, or `dir` is not finite.
    pub fn new(dir: [f32; 3], width: f32, c0: O, c1: O) -> Result<Self, Error> {
        Ok(Stripes {
            dir_w: direction(dir, width)?,
            c0,
            c1,
        })
    }

    /// The notes' `sin(x_p) > 0` stripes (width pi).
    pub fn unit(dir: [f32; 3], c0: O, c1: O) -> Result<Self, Error> {
        let mut s = Self::new(dir, 1.0, c0, c1)?;
        s.dir_w = s.dir_w.map(|d| d / core::f64::consts::PI);
        Ok(s)
    }
}

impl<O: PixelColor> Shader<1> for Stripes<O> {
    type Color = O;
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; 1]; 3] {
        phases(&self.dir_w, corners.each_ref().map(|c| c.position)).map(|a| [a])
    }
    #[inline(always)]
    fn shade(&self, v: &[i32; 1]) -> O {
        // sin(pi a) > 0 iff a mod 2 is in (0, 1).
        let m = (v[0] as u32) & 0x1_FFFF;
        if m != 0 && m < 0x1_0000 {
            self.c0
        } else {
            self.c1
        }
    }
}

/// `(1 - t) c0 + t c1` per 8-bit channel, `t` in 1.15, rounded.
#[inline(always)]
fn blend(c0: [u32; 3], c1: [u32; 3], t: u32) -> Rgb888 {
    let t = t.min(1 << 15);
    let m = |k: usize| ((c0[k] * ((1 << 15) - t) + c1[k] * t + (1 << 14)) >> 15) as u8;
    Rgb888::new(m(0), m(1), m(2))
}

/// `t = (1 + sin(pi a)) / 2` in 1.15.
#[inline(always)]
fn stripe_t(phase: i32) -> u32 {
    ((sin_pi(HalfTurns::from_bits(phase)).to_bits() + (1 << 15)) >> 1) as u32
}

fn channels(c: Rgb888) -> [u32; 3] {
    [c.r(), c.g(), c.b()].map(u32::from)
}

/// Smooth stripes (conventions §7): `t = (1 + sin(pi x_p / w)) / 2`, colour
/// `(1 - t) c0 + t c1`. Varying: the phase, [`HalfTurns`].
#[derive(Debug, Clone, Copy)]
pub struct SmoothStripes<O> {
    dir_w: [f64; 3],
    c0: [u32; 3],
    c1: [u32; 3],
    _o: PhantomData<O>,
}

impl<O> SmoothStripes<O> {
    /// Smooth stripes of width `width` along `dir`; errors as [`Stripes::new`].
    pub fn new(dir: [f32; 3], width: f32, c0: Rgb888, c1: Rgb888) -> Result<Self, Error> {
        Ok(SmoothStripes {
            dir_w: direction(dir, width)?,
            c0: channels(c0),
            c1: channels(c1),
            _o: PhantomData,
        })
    }
}

impl<O: PixelColor + From<Rgb888>> Shader<1> for SmoothStripes<O> {
    type Color = O;
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; 1]; 3] {
        phases(&self.dir_w, corners.each_ref().map(|c| c.position)).map(|a| [a])
    }
    #[inline(always)]
    fn shade(&self, v: &[i32; 1]) -> O {
        O::from(blend(self.c0, self.c1, stripe_t(v[0])))
    }
}

/// Largest marble amplitude, in stripe widths.
pub const MAX_MARBLE_AMPLITUDE: f32 = 1024.0;

/// Marble (conventions §7): smooth stripes with `x_p + amplitude * (noise(p)
/// - 1/2)` in place of `x_p`, `noise` a [`ValueNoise`] in `[0, 1]`.
/// Varyings: `[phase, qx, qy, qz]`, the phase in [`HalfTurns`], the noise
/// point in [`TexelCoord`](super::TexelCoord).
///
/// ```
/// use embedded_graphics_core::pixelcolor::{Rgb565, Rgb888};
/// use fixel::material::{Marble, NOISE_16, ValueNoise, Volume};
/// let noise = ValueNoise::new(Volume::new(&NOISE_16, 16, 16, 16).unwrap())
///     .transform([0.5; 3], [0.0; 3])
///     .unwrap();
/// let marble = Marble::<Rgb565>::new([1.0, 0.3, 0.0], 0.2, 0.6, noise,
///     Rgb888::new(40, 30, 20), Rgb888::new(240, 235, 225)).unwrap();
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Marble<'a, O> {
    dir_w: [f64; 3],
    noise: ValueNoise<'a>,
    /// Phase change per unit of (2 noise - 1) in 8.9: `(g * 2 - 255 * 256) * m >> m_shift`.
    m: i32,
    m_shift: u32,
    c0: [u32; 3],
    c1: [u32; 3],
    _o: PhantomData<O>,
}

impl<'a, O> Marble<'a, O> {
    /// Marble stripes of width `width` along `dir`, perturbed by
    /// `amplitude * (noise - 1/2)` (in the units of `x_p`). Fails with
    /// [`Error::BadParameter`] as [`Stripes::new`], or if `amplitude` is not
    /// finite or more than [`MAX_MARBLE_AMPLITUDE`] stripe widths.
    pub fn new(
        dir: [f32; 3],
        width: f32,
        amplitude: f32,
        noise: ValueNoise<'a>,
        c0: Rgb888,
        c1: Rgb888,
    ) -> Result<Self, Error> {
        let dir_w = direction(dir, width)?;
        let a = f64::from(amplitude) / f64::from(width);
        if !a.is_finite() || a.abs() > f64::from(MAX_MARBLE_AMPLITUDE) {
            return Err(Error::BadParameter(
                "marble amplitude must be finite and at most 1024 stripe widths",
            ));
        }
        // delta phase (16.16) = a / 2 * G / (255 * 256) * 65536 with G = 2 g - 255 * 256,
        // |G| <= 2^16: m = a * 128 / 255 * 2^shift, |m| < 2^15.
        let per_g = a * 128.0 / 255.0;
        let mut m_shift = 0;
        while m_shift < 30 && (per_g * f64::from(1u32 << (m_shift + 1))).abs() < 32767.0 {
            m_shift += 1;
        }
        let m = floor_f64(per_g * f64::from(1u32 << m_shift) + 0.5) as i32;
        Ok(Marble {
            dir_w,
            noise,
            m,
            m_shift,
            c0: channels(c0),
            c1: channels(c1),
            _o: PhantomData,
        })
    }
}

impl<O: PixelColor + From<Rgb888>> Shader<4> for Marble<'_, O> {
    type Color = O;
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; 4]; 3] {
        let p = corners.each_ref().map(|c| c.position);
        let a = phases(&self.dir_w, p);
        let q = self.noise.varyings(p);
        core::array::from_fn(|i| [a[i], q[i][0], q[i][1], q[i][2]])
    }
    #[inline(always)]
    fn shade(&self, v: &[i32; 4]) -> O {
        let g = self.noise.value([v[1], v[2], v[3]]) as i32;
        let delta = ((2 * g - 255 * 256) * self.m) >> self.m_shift;
        O::from(blend(self.c0, self.c1, stripe_t(v[0].wrapping_add(delta))))
    }
}

/// The noise of a [`ValueNoise`] as a grey material (handy to look at noise).
/// Varyings: the noise point, 3 x [`TexelCoord`](super::TexelCoord).
#[derive(Debug, Clone, Copy)]
pub struct NoiseShader<'a, O> {
    noise: ValueNoise<'a>,
    _o: PhantomData<O>,
}

impl<'a, O> NoiseShader<'a, O> {
    /// The shader.
    pub fn new(noise: ValueNoise<'a>) -> Self {
        NoiseShader {
            noise,
            _o: PhantomData,
        }
    }
}

impl<O: PixelColor + From<Gray8>> Shader<3> for NoiseShader<'_, O> {
    type Color = O;
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; 3]; 3] {
        self.noise.varyings(corners.each_ref().map(|c| c.position))
    }
    #[inline(always)]
    fn shade(&self, v: &[i32; 3]) -> O {
        O::from(Gray8::new(super::texture::round8(self.noise.value(*v))))
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::material::{NOISE_16, Volume};
    use std::f64::consts::PI;

    fn corner(p: [f32; 3]) -> Corner {
        Corner {
            position: p,
            uv: [0.0; 2],
            color: [255; 3],
        }
    }

    use crate::tests::Rng;

    #[test]
    fn bad_parameters() {
        let (a, b) = (Rgb888::RED, Rgb888::BLUE);
        for w in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert!(Stripes::new([1.0, 0.0, 0.0], w, a, b).is_err());
            assert!(SmoothStripes::<Rgb888>::new([1.0, 0.0, 0.0], w, a, b).is_err());
        }
        assert!(Stripes::new([f32::NAN, 0.0, 0.0], 1.0, a, b).is_err());
        let n = ValueNoise::new(Volume::new(&NOISE_16, 16, 16, 16).unwrap());
        assert!(Marble::<Rgb888>::new([1.0, 0.0, 0.0], 1.0, f32::NAN, n, a, b).is_err());
        assert!(Marble::<Rgb888>::new([1.0, 0.0, 0.0], 1.0, 2000.0, n, a, b).is_err());
        assert!(Marble::<Rgb888>::new([1.0, 0.0, 0.0], 1.0, 0.0, n, a, b).is_ok());
    }

    /// The sine the stripes see, from the point through the varyings, against
    /// f64 `sin(pi x_p / w)`, for |x_p / w| up to 2^15.
    #[test]
    fn stripe_sine_error_at_large_phase() {
        let mut r = Rng(17);
        let mut worst: f64 = 0.0;
        for k in 0..200_000 {
            let w = [0.01f32, 0.3, 1.0, 7.5][k % 4];
            let dir = [0.6f32, -0.8, 0.1];
            let dw = direction(dir, w).unwrap();
            let lim = 32768.0 * f64::from(w);
            let p = [0, 1, 2].map(|_| ((r.unit() - 0.5) * 2.0 * lim) as f32);
            let a = phases(&dw, [p; 3])[0];
            let xp: f64 = (0..3).map(|i| f64::from(p[i]) * f64::from(dir[i])).sum();
            let want = (PI * (xp / f64::from(w))).sin();
            let got = sin_pi(HalfTurns::from_bits(a)).to_num::<f64>();
            worst = worst.max((got - want).abs());
        }
        std::println!(
            "stripe sine max error {worst:e} (bound 2^-12 = {:e})",
            1.0 / 4096.0
        );
        assert!(worst <= 1.0 / 4096.0, "{worst}");
    }

    #[test]
    fn hard_stripes_sign() {
        let s = Stripes::new([0.0, 0.0, 2.0], 0.5, Rgb888::WHITE, Rgb888::BLACK).unwrap();
        let u = Stripes::unit([1.0, 0.0, 0.0], Rgb888::WHITE, Rgb888::BLACK).unwrap();
        let mut r = Rng(3);
        let mut disagree = 0;
        for _ in 0..20000 {
            let z = ((r.unit() - 0.5) * 2000.0) as f32;
            let got = s.shade(&s.triangle(&[corner([0.0, 1.0, z]); 3])[0]);
            let phase = f64::from(z) * 2.0 / 0.5;
            let want = if (PI * phase).sin() > 0.0 {
                Rgb888::WHITE
            } else {
                Rgb888::BLACK
            };
            // Only within 2^-16 half period of a zero may they differ.
            let near = (phase - phase.round()).abs() < 2.0e-5;
            if got != want {
                assert!(near, "z {z}");
                disagree += 1;
            }
            let x = ((r.unit() - 0.5) * 100.0) as f32;
            let got = u.shade(&u.triangle(&[corner([x, 0.0, 0.0]); 3])[0]);
            let want = if f64::from(x).sin() > 0.0 {
                Rgb888::WHITE
            } else {
                Rgb888::BLACK
            };
            assert!(got == want || f64::from(x).sin().abs() < 1e-4, "x {x}");
        }
        assert!(disagree < 20);
        // Exactly on a zero: sin = 0 is not > 0.
        assert_eq!(s.shade(&[0]), Rgb888::BLACK);
        assert_eq!(s.shade(&[1 << 16]), Rgb888::BLACK);
        assert_eq!(s.shade(&[1 << 15]), Rgb888::WHITE);
    }

    #[test]
    fn smooth_stripes_accuracy() {
        let (c0, c1) = (Rgb888::new(10, 200, 255), Rgb888::new(250, 0, 128));
        let s = SmoothStripes::<Rgb888>::new([1.0, 1.0, 0.0], 0.75, c0, c1).unwrap();
        let mut r = Rng(5);
        let mut worst: f64 = 0.0;
        for _ in 0..50000 {
            let p = [0, 1, 2].map(|_| ((r.unit() - 0.5) * 20000.0) as f32);
            let got = s.shade(&s.triangle(&[corner(p); 3])[0]);
            let xp = f64::from(p[0]) + f64::from(p[1]);
            let t = (1.0 + (PI * xp / 0.75).sin()) / 2.0;
            let w = |a: u8, b: u8| (1.0 - t) * f64::from(a) + t * f64::from(b);
            let want = [w(c0.r(), c1.r()), w(c0.g(), c1.g()), w(c0.b(), c1.b())];
            let g = [got.r(), got.g(), got.b()];
            for k in 0..3 {
                worst = worst.max((f64::from(g[k]) - want[k]).abs());
            }
        }
        std::println!("smooth stripes max |fixed - f64| = {worst:.4} LSB");
        assert!(worst <= 0.6, "{worst}");
    }

    #[test]
    fn marble_matches_f64() {
        let n = ValueNoise::new(Volume::new(&NOISE_16, 16, 16, 16).unwrap())
            .transform([0.8, 0.8, 0.8], [0.1, 0.2, 0.3])
            .unwrap();
        let (c0, c1) = (Rgb888::new(30, 20, 10), Rgb888::new(240, 230, 220));
        let (w, amp) = (0.3f32, 0.9f32);
        let m = Marble::<Rgb888>::new([1.0, 0.5, 0.0], w, amp, n, c0, c1).unwrap();
        let plain = NoiseShader::<Gray8>::new(n);
        let mut r = Rng(9);
        let mut worst: f64 = 0.0;
        for _ in 0..20000 {
            let p = [0, 1, 2].map(|_| ((r.unit() - 0.5) * 30.0) as f32);
            let got = m.shade(&m.triangle(&[corner(p); 3])[0]);
            // Reference with the fixed noise value (its accuracy is tested in volume).
            let nv = n.value(n.varyings([p; 3])[0]) as f64 / (255.0 * 256.0);
            let _ = plain.shade(&plain.triangle(&[corner(p); 3])[0]);
            let xp = f64::from(p[0]) + 0.5 * f64::from(p[1]) + f64::from(amp) * (nv - 0.5);
            let t = (1.0 + (PI * xp / f64::from(w)).sin()) / 2.0;
            let want = (1.0 - t) * 30.0 + t * 240.0;
            worst = worst.max((f64::from(got.r()) - want).abs());
        }
        std::println!("marble (given noise) max |fixed - f64| = {worst:.4} LSB");
        assert!(worst <= 1.0, "{worst}");
    }
}

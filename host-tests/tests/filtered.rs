//! The `Filtered` shader (the filter in the texel's own channel depth):
//! against the f64 reference filter point by point, and frames against
//! `Textured` (8-bit channels) converted to Rgb565.

use embedded_graphics_core::pixelcolor::{Gray8, GrayColor, Rgb565, Rgb888, RgbColor};
use fixel::material::{
    Bilinear, Filter, Filtered, Hermite, Sampler, Texel, Texture, Textured, Wrap,
};
use fixel::{Camera, Corner, Cull, DrawOptions, Framebuffer, Interp, MeshBuf, Shader, draw};
use fixel_host_tests::reference::texture::sample_2d;
use fixel_host_tests::reference::{self as reference, RefTexture};

/// splitmix64, enough for test inputs.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` random Rgb565 texels.
fn texels565(r: &mut Rng, n: usize) -> Vec<Rgb565> {
    (0..n)
        .map(|_| {
            Rgb565::new(
                r.next() as u8 & 31,
                r.next() as u8 & 63,
                r.next() as u8 & 31,
            )
        })
        .collect()
}

fn ref_wrap(w: Wrap) -> reference::Wrap {
    match w {
        Wrap::Repeat => reference::Wrap::Repeat,
        Wrap::Clamp => reference::Wrap::Clamp,
        Wrap::Mirror => reference::Wrap::Mirror,
    }
}

/// The largest difference, in units of the texel's own channels, between
/// `Filtered<C, F>` and the f64 filter of the same texels (widened to 8 bits
/// as the core widens them) at 20,000 random points per wrap.
fn max_error<C: Texel, F: Filter>(
    texels: &[C],
    w: u32,
    h: u32,
    filter: reference::Filter,
    scale: [f64; 3],
    channels: impl Fn(C) -> [u8; 3],
) -> f64 {
    let rgb: Vec<[u8; 3]> = texels.iter().map(|c| c.rgb()).collect();
    let mut r = Rng(u64::from(w * 31 + h));
    let mut worst: f64 = 0.0;
    for (wu, wv) in [
        (Wrap::Repeat, Wrap::Repeat),
        (Wrap::Clamp, Wrap::Mirror),
        (Wrap::Mirror, Wrap::Repeat),
    ] {
        let tex = Texture::new(texels, w as usize, h as usize).unwrap();
        let shader = Filtered::<C, F>::new(Sampler::new(tex).wrap(wu, wv));
        let reft = RefTexture::from_rgb(w, h, &rgb, filter).with_wrap(ref_wrap(wu), ref_wrap(wv));
        for _ in 0..20_000 {
            let uv = [(r.unit() * 5.0 - 2.5) as f32, (r.unit() * 5.0 - 2.5) as f32];
            let c = Corner {
                position: [0.0; 3],
                uv,
                color: [255; 3],
            };
            let got = channels(shader.shade(&shader.triangle(&[c; 3])[0]));
            let want = sample_2d(&reft, f64::from(uv[0]), f64::from(uv[1]));
            for k in 0..3 {
                worst = worst.max((f64::from(got[k]) - want[k] * scale[k]).abs());
            }
        }
    }
    worst
}

#[test]
fn filtered_is_within_0_65_units_of_the_exact_filter() {
    let mut r = Rng(7);
    let rgb565 = texels565(&mut r, 8 * 8);
    let odd565: Vec<Rgb565> = rgb565[..15].to_vec();
    let rgb888: Vec<Rgb888> = (0..4 * 2)
        .map(|_| Rgb888::new(r.next() as u8, r.next() as u8, r.next() as u8))
        .collect();
    let gray: Vec<Gray8> = (0..3 * 3).map(|_| Gray8::new(r.next() as u8)).collect();
    let s565 = [31.0 / 255.0, 63.0 / 255.0, 31.0 / 255.0];
    let raw565 = |c: Rgb565| [c.r(), c.g(), c.b()];
    let raw888 = |c: Rgb888| [c.r(), c.g(), c.b()];
    let luma = |c: Gray8| [c.luma(); 3];
    use reference::Filter::{Bilinear as B, Hermite as H};
    let errors = [
        (
            "565 8x8 bilinear",
            max_error::<_, Bilinear>(&rgb565, 8, 8, B, s565, raw565),
        ),
        (
            "565 8x8 hermite",
            max_error::<_, Hermite>(&rgb565, 8, 8, H, s565, raw565),
        ),
        (
            "565 5x3 bilinear",
            max_error::<_, Bilinear>(&odd565, 5, 3, B, s565, raw565),
        ),
        (
            "888 4x2 bilinear",
            max_error::<_, Bilinear>(&rgb888, 4, 2, B, [1.0; 3], raw888),
        ),
        (
            "gray 3x3 hermite",
            max_error::<_, Hermite>(&gray, 3, 3, H, [1.0; 3], luma),
        ),
    ];
    for (name, e) in errors {
        println!("{name}: max error {e:.4} units");
        // Half a unit of rounding, plus, for a channel of range 63: the
        // 2^-12 texel quantum of the varyings and the weights' rounding
        // (under 0.1 together) and, for Rgb565, how far the widened texels
        // are from a linear map of the raw ones (under 1/16). Measured:
        // 0.603 (Rgb565 bilinear).
        assert!(e <= 0.65, "{name}: {e}");
    }
}

/// A floor receding to the horizon, a 32 x 32 Rgb565 texture repeating
/// (the power-of-two span loop), and a sphere over it; drawn with
/// `Filtered` into Rgb565 and with `Textured` into Rgb888.
fn frames<F: Filter>(interp: Interp) -> (Vec<Rgb565>, Vec<Rgb888>) {
    const W: usize = 96;
    const H: usize = 72;
    let mut r = Rng(11);
    let texels = texels565(&mut r, 32 * 32);
    let sampler = Sampler::new(Texture::new(&texels, 32, 32).unwrap());
    let mut sphere = MeshBuf::<289, 512>::new();
    sphere.add_uv_sphere(16, 16, [2.0, 1.0]).unwrap();
    let mut floor = MeshBuf::<81, 128>::new();
    floor
        .add_grid(8, 8, [-20.0, -20.0], [20.0, 20.0], -1.0, [8.0, 8.0])
        .unwrap();
    let mvp = Camera::look_at_perspective(
        [0.4, 0.6, 2.6],
        [0.0, -0.3, 0.0],
        [0.0, 1.0, 0.0],
        70.0,
        W as f32 / H as f32,
        0.3,
        80.0,
    )
    .unwrap()
    .view_projection();
    let opts = DrawOptions::new(interp, Cull::Back);
    let mut depth = vec![0u16; W * H];
    let mut fast = vec![Rgb565::BLACK; W * H];
    {
        let mut fb = Framebuffer::new(&mut fast, W, H, W)
            .unwrap()
            .with_depth(&mut depth)
            .unwrap();
        fb.clear(Rgb565::BLACK);
        let shader = Filtered::<_, F>::new(sampler);
        for m in [floor.mesh().unwrap(), sphere.mesh().unwrap()] {
            draw(&mut fb, &m, &mvp, &shader, &opts);
        }
    }
    let mut wide = vec![Rgb888::BLACK; W * H];
    {
        let mut fb = Framebuffer::new(&mut wide, W, H, W)
            .unwrap()
            .with_depth(&mut depth)
            .unwrap();
        fb.clear(Rgb888::BLACK);
        let shader = Textured::<_, F, Rgb888>::new(sampler);
        for m in [floor.mesh().unwrap(), sphere.mesh().unwrap()] {
            draw(&mut fb, &m, &mvp, &shader, &opts);
        }
    }
    (fast, wide)
}

#[test]
fn filtered_frames_are_within_one_unit_of_textured() {
    for interp in [Interp::Span16, Interp::Perspective] {
        for hermite in [false, true] {
            let (fast, wide) = if hermite {
                frames::<Hermite>(interp)
            } else {
                frames::<Bilinear>(interp)
            };
            let (mut drawn, mut same, mut worst) = (0, 0, 0);
            for (a, b) in fast.iter().zip(&wide) {
                let b = Rgb565::from(*b);
                if b != Rgb565::BLACK || *a != Rgb565::BLACK {
                    drawn += 1;
                }
                same += usize::from(*a == b);
                let d = [
                    a.r().abs_diff(b.r()),
                    a.g().abs_diff(b.g()),
                    a.b().abs_diff(b.b()),
                ];
                worst = worst.max(*d.iter().max().unwrap());
            }
            println!(
                "{interp:?} hermite={hermite}: {drawn} px drawn, {:.2} % identical, max {worst}",
                100.0 * same as f64 / fast.len() as f64
            );
            assert!(drawn > 4000, "{drawn}");
            assert!(worst <= 1, "{interp:?} hermite={hermite}: {worst}");
        }
    }
}

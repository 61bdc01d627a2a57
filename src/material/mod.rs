//! Materials: shaders that turn interpolated attributes into colours
//! (texture tables, 3-D arrays, solid textures, sphere mapping; notes 11.1
//! and 11.2, conventions §5-8).
//!
//! Every material is a [`Shader`](crate::Shader): its per-triangle stage
//! computes fixed-point varyings (reduced by a common period so large
//! coordinates keep their precision), its per-pixel stage is integer only.

mod filter;
mod sampler;
pub mod solid;
pub mod sphere;
pub mod texture;
mod textured;
pub mod trig;
pub mod volume;
mod wrap;

pub use solid::{Marble, NoiseShader, SmoothStripes, Stripes};
pub use sphere::{SphereMap, sphere_uv};
pub use texture::{
    Bilinear, Filter, Filtered, Hermite, Modulated, Nearest, Origin, Sampler, Texel, TexelCoord,
    Texture, Textured, Unfiltered, Wrap,
};
pub use volume::{NOISE_16, ValueNoise, Volume, VolumeSampler, VolumeShader, noise_table};

#[cfg(test)]
mod render_tests {
    //! Each material drawn through the core into a small framebuffer.
    extern crate std;
    use super::*;
    use crate::{Camera, DrawOptions, Framebuffer, Interp, Mesh, MeshBuf, Shader, draw};
    use embedded_graphics_core::pixelcolor::{Gray8, GrayColor, Rgb565, Rgb888, RgbColor};
    use std::vec::Vec;

    const W: usize = 48;
    const POS: [[f32; 3]; 4] = [
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ];
    const TRI: [[u16; 3]; 2] = [[0, 1, 2], [0, 2, 3]];
    /// A quad tilted away from the camera (perspective matters), uv far from 0.
    const UV: [[f32; 2]; 4] = [[1000.0, 3.0], [1003.0, 3.0], [1003.0, 0.0], [1000.0, 0.0]];
    const COLORS: [[u8; 3]; 4] = [[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]];

    fn render<
        S: Shader<N, Color = C>,
        C: embedded_graphics_core::pixelcolor::PixelColor,
        const N: usize,
    >(
        mesh: &Mesh<'_>,
        shader: &S,
        clear: C,
    ) -> (Vec<C>, Vec<C>) {
        let cam = Camera::look_at_perspective(
            [0.0, -1.2, 2.6],
            [0.0; 3],
            [0.0, 1.0, 0.0],
            60.0,
            1.0,
            0.1,
            10.0,
        )
        .unwrap();
        let mut px = std::vec![clear; W * W];
        let mut fb = Framebuffer::new(&mut px, W, W, W).unwrap();
        let opts = DrawOptions {
            interp: Interp::Perspective,
            ..DrawOptions::default()
        };
        let stats = draw(&mut fb, mesh, &cam.view_projection(), shader, &opts);
        assert!(stats.pixels > 300, "{stats:?}");
        let covered = px.iter().copied().filter(|&c| c != clear).collect();
        (px, covered)
    }

    fn quad() -> Mesh<'static> {
        Mesh::new(&POS, &TRI)
            .unwrap()
            .with_uvs(&UV)
            .unwrap()
            .with_colors(&COLORS)
            .unwrap()
    }

    #[test]
    fn constant_texture_gives_constant_image() {
        let k = [Rgb565::new(3, 50, 20); 15];
        let mesh = quad();
        for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
            let s = Sampler::new(Texture::new(&k, 5, 3).unwrap()).wrap(wrap, wrap);
            let (_, a) = render(
                &mesh,
                &Textured::<_, Nearest, Rgb565>::new(s),
                Rgb565::BLACK,
            );
            let (_, b) = render(
                &mesh,
                &Textured::<_, Bilinear, Rgb565>::new(s),
                Rgb565::BLACK,
            );
            let (_, c) = render(
                &mesh,
                &Textured::<_, Hermite, Rgb565>::new(s),
                Rgb565::BLACK,
            );
            let (_, d) = render(&mesh, &Unfiltered::new(s), Rgb565::BLACK);
            for img in [a, b, c, d] {
                assert!(img.len() > 300 && img.iter().all(|&p| p == k[0]));
            }
        }
    }

    #[test]
    fn checker_nearest_gives_only_texels() {
        let t = [
            Gray8::new(10),
            Gray8::new(200),
            Gray8::new(200),
            Gray8::new(10),
        ];
        let s = Sampler::new(Texture::new(&t, 2, 2).unwrap());
        let (_, img) = render(&quad(), &Unfiltered::new(s), Gray8::new(0));
        let dark = img.iter().filter(|&&p| p == t[0]).count();
        let light = img.iter().filter(|&&p| p == t[1]).count();
        assert_eq!(dark + light, img.len());
        assert!(dark > 100 && light > 100, "{dark} {light}");
        // Bilinear stays within the two texel values.
        let (_, img) = render(
            &quad(),
            &Textured::<_, Bilinear, Gray8>::new(s),
            Gray8::new(0),
        );
        assert!(img.iter().all(|p| (10..=200).contains(&p.luma())));
    }

    #[test]
    fn modulated_white_texture_is_vertex_colour() {
        let t = [Rgb888::WHITE; 4];
        let s = Sampler::new(Texture::new(&t, 2, 2).unwrap());
        let mesh = quad();
        let (a, _) = render(
            &mesh,
            &Modulated::<_, Hermite, Rgb888>::new(s),
            Rgb888::BLACK,
        );
        let (b, _) = render(&mesh, &crate::VertexColor::<Rgb888>::new(), Rgb888::BLACK);
        for (x, y) in a.iter().zip(b.iter()) {
            for (p, q) in [(x.r(), y.r()), (x.g(), y.g()), (x.b(), y.b())] {
                assert!(p.abs_diff(q) <= 1, "{x:?} {y:?}");
            }
        }
    }

    #[test]
    fn volumes_and_solids() {
        let mesh = quad();
        let k = [Rgb888::new(5, 6, 7); 8];
        let vs = VolumeSampler::new(Volume::new(&k, 2, 2, 2).unwrap())
            .transform([3.0, 3.0, 3.0], [0.0; 3])
            .unwrap();
        let (_, img) = render(
            &mesh,
            &VolumeShader::<_, Hermite, Rgb888>::new(vs),
            Rgb888::BLACK,
        );
        assert!(img.iter().all(|&p| p == k[0]));

        let (c0, c1) = (Rgb888::RED, Rgb888::BLUE);
        let st = Stripes::new([1.0, 0.3, 0.0], 0.2, c0, c1).unwrap();
        let (_, img) = render(&mesh, &st, Rgb888::BLACK);
        let reds = img.iter().filter(|&&p| p == c0).count();
        assert!(reds > 50 && reds < img.len() - 50 && img.iter().all(|&p| p == c0 || p == c1));

        let sm = SmoothStripes::<Rgb888>::new(
            [0.0, 1.0, 0.0],
            0.5,
            Rgb888::new(0, 0, 0),
            Rgb888::new(200, 100, 50),
        )
        .unwrap();
        let (_, img) = render(&mesh, &sm, Rgb888::new(1, 255, 255));
        assert!(
            img.iter()
                .all(|p| p.r() <= 200 && p.g() <= 100 && p.b() <= 50)
        );
        assert!(img.iter().any(|p| p.r() > 180) && img.iter().any(|p| p.r() < 20));

        let noise = ValueNoise::new(Volume::new(&NOISE_16, 16, 16, 16).unwrap())
            .transform([0.7; 3], [0.0; 3])
            .unwrap();
        let m = Marble::<Rgb565>::new(
            [1.0, 0.0, 0.0],
            0.3,
            1.5,
            noise,
            Rgb888::BLACK,
            Rgb888::WHITE,
        )
        .unwrap();
        let (_, img) = render(&mesh, &m, Rgb565::RED);
        assert!(img.len() > 300);
        let (_, img) = render(&mesh, &NoiseShader::<Gray8>::new(noise), Gray8::new(255));
        assert!(img.len() > 300);
    }

    #[test]
    fn sphere_map_through_the_core() {
        let sphere = MeshBuf::<{ 25 * 13 }, { 2 * 24 * 12 }>::uv_sphere(24, 12).unwrap();
        let mesh = sphere.mesh().unwrap();
        let k = [Rgb888::new(40, 80, 120); 8];
        let s = Sampler::new(Texture::new(&k, 4, 2).unwrap()).wrap(Wrap::Repeat, Wrap::Clamp);
        let (_, img) = render(
            &mesh,
            &SphereMap::<_, Bilinear, Rgb888>::new(s),
            Rgb888::BLACK,
        );
        assert!(img.iter().all(|&p| p == k[0]));
        // Top half red, bottom half blue (v < 1/2 is the +y hemisphere, up on screen).
        let t = [Rgb888::RED, Rgb888::RED, Rgb888::BLUE, Rgb888::BLUE];
        let s = Sampler::new(Texture::new(&t, 2, 2).unwrap()).wrap(Wrap::Repeat, Wrap::Clamp);
        let (px, _) = render(
            &mesh,
            &SphereMap::<_, Nearest, Rgb888>::new(s),
            Rgb888::BLACK,
        );
        let row = |y: usize| &px[y * W..(y + 1) * W];
        let top = (0..W / 2)
            .flat_map(row)
            .filter(|&&p| p == Rgb888::RED)
            .count();
        let bottom = (W / 2..W)
            .flat_map(row)
            .filter(|&&p| p == Rgb888::BLUE)
            .count();
        assert!(top > 100 && bottom > 100, "{top} {bottom}");
        // Per vertex (the mesh's uv) agrees with per pixel away from the equator.
        let (pv, _) = render(
            &mesh,
            &Textured::<_, Nearest, Rgb888>::new(s),
            Rgb888::BLACK,
        );
        let differ = px.iter().zip(pv.iter()).filter(|(a, b)| a != b).count();
        assert!(differ < W * 3, "{differ}");
    }
}

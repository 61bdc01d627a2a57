//! A case the fuzzer (host-tests/src/bin/fuzz.rs) found: varyings of a
//! sub-pixel sliver far outside their corners' range, with attribute
//! planes built from the snapped corners. Set-up now interpolates over the
//! unsnapped corners and clamps to the corners' range; this keeps it so.

use std::cell::Cell;

use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
use fixel::{Corner, Cull, DrawOptions, Framebuffer, Interp, Mat4, Mesh, Shader, draw};

/// Varyings: the vertex colour's red channel (8.16) and uv in 1/65536.
/// Records the largest distance of a pixel's varyings outside the range of
/// its triangle's corners.
struct Probe {
    lo: Cell<[i64; 3]>,
    hi: Cell<[i64; 3]>,
    worst: Cell<i64>,
}

impl Shader<3> for Probe {
    type Color = Rgb565;
    fn triangle(&self, c: &[Corner; 3]) -> [[i32; 3]; 3] {
        let q = |x: f32| (f64::from(x) * 65536.0) as i32;
        let v = c.map(|c| [i32::from(c.color[0]) << 16, q(c.uv[0]), q(c.uv[1])]);
        let lo = core::array::from_fn(|k| v.iter().map(|v| i64::from(v[k])).min().unwrap());
        let hi = core::array::from_fn(|k| v.iter().map(|v| i64::from(v[k])).max().unwrap());
        self.lo.set(lo);
        self.hi.set(hi);
        v
    }
    fn shade(&self, v: &[i32; 3]) -> Rgb565 {
        let (lo, hi) = (self.lo.get(), self.hi.get());
        for k in 0..3 {
            let x = i64::from(v[k]);
            self.worst
                .set(self.worst.get().max(lo[k] - x).max(x - hi[k]));
        }
        Rgb565::WHITE
    }
}

/// A triangle about 0.003 px across (a camera 100 units away with a
/// 1x1 screen) that, snapped to 1/256 px, covers the pixel centre: its
/// varyings come out far outside its corners (the red channel 286 for
/// corners 167..218, uv 4000 texels off) in the perspective and span
/// modes (affine is fine here; the fuzzer finds affine cases too). Found
/// by the fuzzer, `--seed 0x1 --iter 2182`.
#[test]
fn sliver_varyings_stay_within_their_corners() {
    let mvp = Mat4 {
        cols: [
            [-0.013650764, -0.0027728328, -0.5361046, -0.53605103],
            [0.0066197, -0.0080747595, -0.0049248934, -0.0049244165],
            [0.008629655, 0.0018078599, -0.8442558, -0.84417135],
            [0.0, 0.0, 99.00996, 100.00001],
        ],
    };
    let pos = [
        [-38.538513, 8.022411, -7.411415],
        [0.0, 45.68112, 18.012146],
        [-9.738987, -22.89921, -3.048359],
    ];
    let uvs = [
        [-606.0576, 564.6184],
        [-291.4156, 0.0],
        [-799.4525, -983.4886],
    ];
    let colors = [[175, 80, 12], [167, 197, 216], [218, 127, 53]];
    let tri = [[0u16, 1, 2]];
    let mesh = Mesh::new(&pos, &tri)
        .unwrap()
        .with_uvs(&uvs)
        .unwrap()
        .with_colors(&colors)
        .unwrap();
    let mut worst = Vec::new();
    for interp in [
        Interp::Perspective,
        Interp::Span8,
        Interp::Span32,
        Interp::Affine,
    ] {
        let probe = Probe {
            lo: Cell::new([0; 3]),
            hi: Cell::new([0; 3]),
            worst: Cell::new(0),
        };
        let mut px = [Rgb565::BLACK; 1];
        let mut fb = Framebuffer::new(&mut px, 1, 1, 1).unwrap();
        let opts = DrawOptions::new(interp, Cull::None);
        let stats = draw(&mut fb, &mesh, &mvp, &probe, &opts);
        assert_eq!(stats.pixels, 1, "{interp:?}: the sliver covers the pixel");
        worst.push((interp, probe.worst.get()));
    }
    // The fuzzer's tolerance for a range of this size is a few hundred units.
    assert!(
        worst.iter().all(|&(_, w)| w <= 1 << 12),
        "distance outside the corners' range per mode: {worst:?}"
    );
}

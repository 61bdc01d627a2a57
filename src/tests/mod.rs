//! Whole-pipeline tests of the core: fill rule, clipping, bands, bad input.

extern crate std;
use std::vec;
use std::vec::Vec;

use crate::target::DEPTH_FAR;
use crate::*;
use embedded_graphics_core::pixelcolor::{Gray8, GrayColor, Rgb888, RgbColor};

/// xorshift64*: deterministic test randomness without dependencies, the
/// one generator of the core's unit tests (a seed must not be 0).
pub(crate) struct Rng(pub u64);
impl Rng {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform in `[lo, hi)`.
    pub(crate) fn f(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * ((self.next() >> 40) as f32 / (1u64 << 24) as f32)
    }
    /// Uniform in `[0, 1)`.
    pub(crate) fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// How many triangles of `mesh` cover each pixel (each drawn alone), for
/// each vertex path: `[float, integer]`.
fn coverage(mesh: &Mesh, mvp: &Mat4, w: usize, h: usize, cull: Cull) -> [Vec<u32>; 2] {
    [
        coverage_by::<mode::FloatVertices>(mesh, mvp, w, h, cull),
        coverage_by::<mode::IntVertices>(mesh, mvp, w, h, cull),
    ]
}

/// [`coverage`] with the vertex path `V`.
fn coverage_by<V: mode::VertexPath>(
    mesh: &Mesh,
    mvp: &Mat4,
    w: usize,
    h: usize,
    cull: Cull,
) -> Vec<u32> {
    let mut count = vec![0u32; w * h];
    let mut px = vec![Gray8::BLACK; w * h];
    for t in mesh.indices() {
        let one = [*t];
        let single = Mesh::new(mesh.positions(), &one).unwrap();
        px.fill(Gray8::BLACK);
        let mut fb = Framebuffer::new(&mut px, w, h, w).unwrap();
        let opts = DrawOptions::new(Interp::Perspective, cull).with_vertices(V::default());
        draw(&mut fb, &single, mvp, &Flat(Gray8::WHITE), &opts);
        for (c, p) in count.iter_mut().zip(&px) {
            *c += u32::from(p.luma() > 0);
        }
    }
    count
}

/// A projection that puts clip (x, y) straight on the window: x, y in pixels,
/// with h taken from the vertex's z (so "random h" is random z here).
fn pixel_mvp(w: usize, h: usize) -> Mat4 {
    // clip = (2x/W - 1) * hz ... we want x_ndc = 2x/W - 1 for any h: multiply by h.
    // Use h = z: clip.x = (2/W) x z - z is not linear; instead the mesh stores
    // pre-multiplied positions (x*h, y*h) and h in z, see `premul`.
    let mut m = Mat4::IDENTITY;
    m.cols[0] = [2.0 / w as f32, 0.0, 0.0, 0.0];
    m.cols[1] = [0.0, -2.0 / h as f32, 0.0, 0.0];
    m.cols[2] = [-1.0, 1.0, 0.0, 1.0];
    m.cols[3] = [0.0, 0.0, 0.0, 0.0];
    m
}

/// Position whose window image is pixel point (x, y) with homogeneous h.
fn premul(x: f32, y: f32, h: f32) -> [f32; 3] {
    [x * h, y * h, h]
}

fn camera(eye: [f32; 3], target: [f32; 3], near: f32, far: f32, w: usize, h: usize) -> Mat4 {
    Camera::look_at_perspective(
        eye,
        target,
        [0.0, 1.0, 0.0],
        60.0,
        w as f32 / h as f32,
        near,
        far,
    )
    .unwrap()
    .view_projection()
}

mod frames;
mod probes;
mod raster;

//! Glue between the fixed-point core and the float reference: the same
//! geometry drawn by both, a probe shader that records the core's
//! interpolated varyings per pixel, and the core's frame as a
//! [`Candidate`].

use crate::metrics::Candidate;
use crate::reference::{self, DrawCall, M4, RefMaterial, RefScene};
use embedded_graphics_core::pixelcolor::{PixelColor, Rgb888, RgbColor};
use fixel::mode::IntVertices;
use fixel::{
    Camera, Corner, Cull, DrawOptions, Framebuffer, Interp, Mat4, Mesh, Perspective, Shader, Stats,
    draw,
};
use image::RgbImage;

/// The view-projection of a camera at `eye` looking at `target` (y up) with
/// `lens`: the tests' and benchmarks' one camera helper.
///
/// ```
/// use fixel::Perspective;
/// let lens = Perspective { fovy_deg: 60.0, aspect: 1.0, near: 0.5, far: 10.0 };
/// let m = fixel_host_tests::core_frame::camera([0.0, 0.0, 3.0], [0.0; 3], lens);
/// let p = m.transform([0.0, 0.0, 0.0]);
/// assert!(p[3] > 0.0 && p[0].abs() < 1e-6);
/// ```
pub fn camera(eye: [f32; 3], target: [f32; 3], lens: Perspective) -> Mat4 {
    Camera::new(eye, target, [0.0, 1.0, 0.0], lens)
        .expect("camera")
        .view_projection()
}

/// A mesh with its transform, culling and depth setting: one draw call,
/// owned, so both renderers can read it.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Screen width in pixels.
    pub width: u32,
    /// Screen height in pixels.
    pub height: u32,
    /// Object-space positions.
    pub positions: Vec<[f32; 3]>,
    /// Texture coordinates, one per position (or empty).
    pub uvs: Vec<[f32; 2]>,
    /// Per-vertex colours (or empty).
    pub colors: Vec<[u8; 3]>,
    /// Index triples.
    pub triangles: Vec<[u16; 3]>,
    /// Projection * view * model, multiplied by the caller in `f32`: the
    /// matrix the core's `draw` gets and the reference widens.
    pub mvp: Mat4,
    /// Face culling.
    pub cull: Cull,
    /// Whether a depth buffer is used.
    pub depth: bool,
    /// Whether the core draws with the integer vertex stage
    /// ([`fixel::mode::IntVertices`]) rather than the `f32` one.
    pub int_vertices: bool,
}

impl Geometry {
    /// A `width x height` screen, no triangles, identity transform.
    pub fn new(width: u32, height: u32) -> Self {
        Geometry {
            width,
            height,
            positions: Vec::new(),
            uvs: Vec::new(),
            colors: Vec::new(),
            triangles: Vec::new(),
            mvp: Mat4::IDENTITY,
            cull: Cull::None,
            depth: false,
            int_vertices: false,
        }
    }

    /// The tables of a [`fixel::MeshBuf`] (positions, uvs, triangles).
    pub fn with_mesh_buf<const V: usize, const T: usize>(
        mut self,
        m: &fixel::MeshBuf<V, T>,
    ) -> Self {
        self.positions = m.positions.to_vec();
        self.uvs = m.uvs.to_vec();
        self.triangles = m.triangles.to_vec();
        self
    }

    /// Sets the transform.
    pub fn with_mvp(mut self, mvp: Mat4) -> Self {
        self.mvp = mvp;
        self
    }

    /// Sets culling.
    pub fn with_cull(mut self, cull: Cull) -> Self {
        self.cull = cull;
        self
    }

    /// Sets the depth buffer on or off.
    pub fn with_depth(mut self, depth: bool) -> Self {
        self.depth = depth;
        self
    }

    /// The tables as a core mesh. Panics if they are invalid (a test's mistake).
    pub fn mesh(&self) -> Mesh<'_> {
        let mut m = Mesh::new(&self.positions, &self.triangles).expect("valid mesh");
        if !self.uvs.is_empty() {
            m = m.with_uvs(&self.uvs).expect("valid uvs");
        }
        if !self.colors.is_empty() {
            m = m.with_colors(&self.colors).expect("valid colours");
        }
        m
    }

    /// The corners of triangle `i`, as the core's shading stage sees them.
    pub fn corners(&self, i: usize) -> [Corner; 3] {
        let [a, b, c] = self.triangles[i];
        let corner = |k: u16| Corner {
            position: self.positions[k as usize],
            uv: self.uvs.get(k as usize).copied().unwrap_or([0.0; 2]),
            color: self.colors.get(k as usize).copied().unwrap_or([255; 3]),
        };
        [corner(a), corner(b), corner(c)]
    }

    /// The reference's draw call with `material` (same f32 matrix, widened).
    pub fn ref_draw(&self, material: RefMaterial) -> DrawCall {
        let triangles = (0..self.triangles.len())
            .map(|i| self.corners(i).map(reference::RefVertex::from))
            .collect();
        let mut d = DrawCall::new(triangles, material).with_view_projection(M4::from(&self.mvp));
        d.cull = ref_cull(self.cull);
        d
    }

    /// The reference scene of this geometry drawn with `material` in `interp`.
    pub fn ref_scene(&self, material: RefMaterial, interp: Interp) -> RefScene {
        RefScene::new(self.width, self.height)
            .with_depth(self.depth)
            .with_interp(ref_interp(interp))
            .draw(self.ref_draw(material))
    }
}

/// The reference's name for a core interpolation mode.
pub fn ref_interp(i: Interp) -> reference::Interp {
    match i {
        Interp::Perspective => reference::Interp::Perspective,
        Interp::Affine => reference::Interp::Affine,
        Interp::Span8 => reference::Interp::Span(8),
        Interp::Span16 => reference::Interp::Span(16),
        Interp::Span32 => reference::Interp::Span(32),
    }
}

/// The reference's name for a core culling mode.
pub fn ref_cull(c: Cull) -> reference::Cull {
    match c {
        Cull::None => reference::Cull::None,
        Cull::Back => reference::Cull::Back,
    }
}

/// A pixel of the probe target: the varyings the core interpolated there,
/// `None` where nothing was written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Varyings<const N: usize>(pub Option<[i32; N]>);

impl<const N: usize> PixelColor for Varyings<N> {
    type Raw = ();
}

/// Wraps a shader: same varyings, but each pixel records them instead of a colour.
#[derive(Debug, Clone, Copy)]
pub struct Probe<'a, S>(pub &'a S);

impl<S: Shader<N>, const N: usize> Shader<N> for Probe<'_, S> {
    type Color = Varyings<N>;
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; N]; 3] {
        self.0.triangle(corners)
    }
    fn shade(&self, v: &[i32; N]) -> Varyings<N> {
        Varyings(Some(*v))
    }
}

/// Varyings back to texture coordinates.
pub type UvOf<'a, const N: usize> = &'a dyn Fn(&[i32; N]) -> [f64; 2];

/// What the core drew.
#[derive(Debug, Clone)]
pub struct CoreFrame<const N: usize> {
    /// Colours (the clear colour where nothing was written).
    pub rgb: Vec<Rgb888>,
    /// Varyings per pixel.
    pub var: Vec<Varyings<N>>,
    /// The draw call's statistics.
    pub stats: Stats,
}

/// The clear colour of core frames (pixels not written keep it).
pub const CLEAR: Rgb888 = Rgb888::new(1, 2, 3);

/// Draws `g` with `shader` in `interp` into a full `Rgb888` frame, and again
/// through a [`Probe`] to read the varyings. Panics if the two disagree
/// (coverage, or a colour other than `shader.shade` of the varyings).
pub fn render<S, const N: usize>(g: &Geometry, shader: &S, interp: Interp) -> CoreFrame<N>
where
    S: Shader<N, Color = Rgb888>,
{
    let (w, h) = (g.width as usize, g.height as usize);
    let mesh = g.mesh();
    let opts = DrawOptions::new(interp, g.cull);
    let mut rgb = vec![CLEAR; w * h];
    let mut var = vec![Varyings::<N>(None); w * h];
    let mut stats = Stats::default();
    if w > 0 && h > 0 {
        let mut d1 = vec![0u16; w * h];
        let mut d2 = vec![0u16; w * h];
        let mut fb = Framebuffer::new(&mut rgb, w, h, w).expect("framebuffer");
        let mut fv = Framebuffer::new(&mut var, w, h, w).expect("framebuffer");
        if g.depth {
            fb = fb.with_depth(&mut d1).expect("depth");
            fv = fv.with_depth(&mut d2).expect("depth");
            fb.clear(CLEAR);
            fv.clear(Varyings(None));
        }
        let (s1, s2) = if g.int_vertices {
            let opts = opts.with_vertices(IntVertices);
            (
                draw(&mut fb, &mesh, &g.mvp, shader, &opts),
                draw(&mut fv, &mesh, &g.mvp, &Probe(shader), &opts),
            )
        } else {
            (
                draw(&mut fb, &mesh, &g.mvp, shader, &opts),
                draw(&mut fv, &mesh, &g.mvp, &Probe(shader), &opts),
            )
        };
        stats = s1;
        assert_eq!(stats, s2, "probe draw statistics");
    }
    for (i, (c, v)) in rgb.iter().zip(var.iter()).enumerate() {
        let expect = v.0.map_or(CLEAR, |v| shader.shade(&v));
        assert_eq!(*c, expect, "probe disagrees with the shader at pixel {i}");
    }
    CoreFrame { rgb, var, stats }
}

impl<const N: usize> CoreFrame<N> {
    /// The frame as a candidate for [`crate::metrics::compare`], with per-pixel
    /// uv from `uv_of` (the varyings converted back to texture coordinates).
    pub fn candidate(&self, width: u32, height: u32, uv_of: Option<UvOf<'_, N>>) -> Candidate {
        let rgb = RgbImage::from_fn(width, height, |x, y| {
            let c = self.rgb[(x + y * width) as usize];
            image::Rgb([c.r(), c.g(), c.b()])
        });
        let covered = self.var.iter().map(|v| v.0.is_some()).collect();
        let uv = uv_of.map(|f| self.var.iter().map(|v| v.0.map(|v| f(&v))).collect());
        Candidate { rgb, covered, uv }
    }
}

/// Texture coordinates from 2-D texture varyings `[s', t']` ([`fixel::material::TexelCoord`]
/// bits) of a `size` texture, `shift` the origin shift in texels (1/2 for
/// bilinear and Hermite with the centre origin, 0 for nearest).
pub fn uv_from_texel_varyings(v: &[i32], size: [usize; 2], shift: f64) -> [f64; 2] {
    let s = f64::from(v[0]) / 4096.0 + shift;
    let t = f64::from(v[1]) / 4096.0 + shift;
    [s / size[0] as f64, t / size[1] as f64]
}

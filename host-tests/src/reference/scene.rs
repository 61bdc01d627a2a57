//! The scene description: plain `f64` data, independent of the core.

use super::material::RefMaterial;
use super::matrix::M4;

/// One triangle corner in object space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefVertex {
    /// Object-space position.
    pub position: [f64; 3],
    /// Texture coordinates ((0, 0) the top-left of the texture, v down).
    pub uv: [f64; 2],
    /// Per-vertex colour or irradiance.
    pub color: [u8; 3],
}

impl RefVertex {
    /// A white vertex at `position` with `uv`.
    pub fn new(position: [f64; 3], uv: [f64; 2]) -> Self {
        RefVertex {
            position,
            uv,
            color: [255; 3],
        }
    }
}

impl RefVertex {
    /// A white vertex at window position `(xw, yw)` (pixels, y down) and
    /// depth `zw` of a `width x height` screen, for a draw call with
    /// identity matrices: the position is the point's normalised device
    /// coordinates (exact when `width` and `height` are powers of two and
    /// the coordinates dyadic).
    pub fn window(width: u32, height: u32, xw: f64, yw: f64, zw: f64, uv: [f64; 2]) -> Self {
        let x = 2.0 * xw / f64::from(width) - 1.0;
        let y = 1.0 - 2.0 * yw / f64::from(height);
        RefVertex::new([x, y, 2.0 * zw - 1.0], uv)
    }

    /// Sets the colour.
    pub fn with_color(mut self, color: [u8; 3]) -> Self {
        self.color = color;
        self
    }
}

impl From<fixel::Corner> for RefVertex {
    /// Widens the corner's `f32` values to `f64` (exactly).
    fn from(c: fixel::Corner) -> Self {
        RefVertex {
            position: c.position.map(f64::from),
            uv: c.uv.map(f64::from),
            color: c.color,
        }
    }
}

/// Face culling (conventions §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cull {
    /// Draw both faces.
    None,
    /// Drop back faces: draw only triangles counter-clockwise in GL's y-up
    /// window (`A < 0` with the y-down formula).
    Back,
}

/// Attribute interpolation (conventions §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interp {
    /// Exact perspective-correct at every pixel.
    Perspective,
    /// Screen-space barycentrics.
    Affine,
    /// Exact at span knots every `N` pixels of a row (and at its last
    /// pixel), linear in x between them.
    Span(u32),
}

/// Where a pixel's winning fragment came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TriId {
    /// Index of the draw call in the scene.
    pub draw: usize,
    /// Index of the triangle in the draw call.
    pub triangle: usize,
}

/// One draw call: triangles, transforms, culling and a material.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawCall {
    /// The triangles, corners in object space.
    pub triangles: Vec<[RefVertex; 3]>,
    /// Object to world.
    pub model: M4,
    /// World to clip (`projection * view`).
    pub view_projection: M4,
    /// Culling.
    pub cull: Cull,
    /// Material.
    pub material: RefMaterial,
}

impl DrawCall {
    /// Triangles with identity transforms (so positions are clip
    /// coordinates with h = 1) and no culling.
    pub fn new(triangles: Vec<[RefVertex; 3]>, material: RefMaterial) -> Self {
        DrawCall {
            triangles,
            model: M4::IDENTITY,
            view_projection: M4::IDENTITY,
            cull: Cull::None,
            material,
        }
    }

    /// The triangles of a fixel mesh (via [`fixel::Mesh::corner`], so a
    /// mesh without uv or colour gets (0, 0) and white), with the model
    /// and view-projection matrices widened to `f64`.
    pub fn from_mesh(
        mesh: &fixel::Mesh<'_>,
        model: &fixel::Mat4,
        view_projection: &fixel::Mat4,
        material: RefMaterial,
    ) -> Self {
        let triangles = mesh
            .triangles()
            .map(|t| t.corners().map(RefVertex::from))
            .collect();
        DrawCall {
            model: M4::from(model),
            view_projection: M4::from(view_projection),
            ..DrawCall::new(triangles, material)
        }
    }

    /// Like [`DrawCall::from_mesh`] with a camera: the view-projection is
    /// `projection * view` multiplied in `f64`.
    pub fn from_mesh_camera(
        mesh: &fixel::Mesh<'_>,
        model: &fixel::Mat4,
        camera: &fixel::Camera,
        material: RefMaterial,
    ) -> Self {
        let mut d = Self::from_mesh(mesh, model, &fixel::Mat4::IDENTITY, material);
        d.view_projection = M4::from_camera(camera);
        d
    }

    /// Sets culling.
    pub fn with_cull(mut self, cull: Cull) -> Self {
        self.cull = cull;
        self
    }

    /// Sets the model matrix.
    pub fn with_model(mut self, model: M4) -> Self {
        self.model = model;
        self
    }

    /// Sets the view-projection matrix.
    pub fn with_view_projection(mut self, vp: M4) -> Self {
        self.view_projection = vp;
        self
    }
}

/// A whole frame: screen size, depth, interpolation mode, clear colour and draw calls.
#[derive(Debug, Clone, PartialEq)]
pub struct RefScene {
    /// Screen width in pixels.
    pub width: u32,
    /// Screen height in pixels.
    pub height: u32,
    /// Use a depth buffer (conventions §3).
    pub depth: bool,
    /// Attribute interpolation.
    pub interp: Interp,
    /// Colour of pixels no triangle writes.
    pub clear: [u8; 3],
    /// Draw calls, in submission order.
    pub draws: Vec<DrawCall>,
}

impl RefScene {
    /// An empty `width x height` scene: no depth, perspective-correct, black.
    pub fn new(width: u32, height: u32) -> Self {
        RefScene {
            width,
            height,
            depth: false,
            interp: Interp::Perspective,
            clear: [0; 3],
            draws: Vec::new(),
        }
    }

    /// Sets the depth buffer on or off.
    pub fn with_depth(mut self, depth: bool) -> Self {
        self.depth = depth;
        self
    }

    /// Sets the interpolation mode.
    pub fn with_interp(mut self, interp: Interp) -> Self {
        self.interp = interp;
        self
    }

    /// Sets the clear colour.
    pub fn with_clear(mut self, clear: [u8; 3]) -> Self {
        self.clear = clear;
        self
    }

    /// Appends a draw call.
    pub fn draw(mut self, d: DrawCall) -> Self {
        self.draws.push(d);
        self
    }

    /// Renders the scene (see [`super::render`]).
    pub fn render(&self) -> super::RefImage {
        super::render(self)
    }
}

//! `sphere_floor`, the standard benchmark scene of `docs/sphere_floor.md`,
//! to the bit: a textured UV sphere over a checker floor receding to the horizon,
//! 320 x 240 Rgb565 with a `u16` depth buffer.

use embedded_graphics_core::pixelcolor::Rgb565;
use fixel::mode::{AnyDepth, VertexPath};
use fixel::{
    Bins, Camera, Cull, DrawOptions, Error, Framebuffer, Interp, Mat4, Mesh, MeshBuf, Shader,
    Stats, VertexCache, draw, draw_binned_cached,
};

/// Screen width.
pub const WIDTH: usize = 320;
/// Screen height.
pub const HEIGHT: usize = 240;
/// Texture side.
pub const TEX: usize = 128;

/// Raw Rgb565 of texel `(x, y)` (x the column, y the row).
pub const fn texel_raw(x: u32, y: u32) -> u16 {
    if ((x >> 4) ^ (y >> 4)) & 1 != 0 {
        (0xF800 | ((x * 63 / 127) << 5)) as u16
    } else {
        (0x001F | ((y * 63 / 127) << 5)) as u16
    }
}

const fn rgb565(raw: u16) -> Rgb565 {
    Rgb565::new(
        (raw >> 11) as u8,
        ((raw >> 5) & 0x3F) as u8,
        (raw & 0x1F) as u8,
    )
}

/// The 128 x 128 texture, row-major, as `const` data.
pub static TEXTURE: [Rgb565; TEX * TEX] = {
    let mut t = [Rgb565::new(0, 0, 0); TEX * TEX];
    let mut i = 0;
    while i < TEX * TEX {
        t[i] = rgb565(texel_raw((i % TEX) as u32, (i / TEX) as u32));
        i += 1;
    }
    t
};

/// The scene's meshes, camera and model matrices.
#[derive(Debug, Clone)]
pub struct SphereFloor {
    /// 9 x 9 vertex grid over [-20, 20]^2 at y = 0, uv = (i, j).
    pub floor: MeshBuf<81, 128>,
    /// 32 x 16 UV sphere, uv = (4 i / 32, 2 j / 16).
    pub sphere: MeshBuf<561, 1024>,
    /// Projection * view.
    pub view_projection: Mat4,
    /// Scale 1.6, then translate to (0, 1.2, 0).
    pub sphere_model: Mat4,
}

impl Default for SphereFloor {
    fn default() -> Self {
        Self::new()
    }
}

impl SphereFloor {
    /// Builds the scene exactly as specified.
    pub fn new() -> SphereFloor {
        let mut floor = MeshBuf::new();
        // Capacities are exact, so these cannot fail.
        let _ = floor.add_grid(8, 8, [-20.0, -20.0], [20.0, 20.0], 0.0, [8.0, 8.0]);
        let mut sphere = MeshBuf::new();
        let _ = sphere.add_uv_sphere(32, 16, [4.0, 2.0]);
        let camera = Camera::look_at_perspective(
            [0.0, 2.0, 6.0],
            [0.0, 0.5, 0.0],
            [0.0, 1.0, 0.0],
            60.0,
            WIDTH as f32 / HEIGHT as f32,
            0.5,
            100.0,
        );
        let view_projection = match camera {
            Ok(c) => c.view_projection(),
            Err(_) => Mat4::IDENTITY,
        };
        let sphere_model = Mat4::translate([0.0, 1.2, 0.0]).mul(&Mat4::scale([1.6, 1.6, 1.6]));
        SphereFloor {
            floor,
            sphere,
            view_projection,
            sphere_model,
        }
    }

    fn options<V: VertexPath>(interp: Interp) -> DrawOptions<Interp, AnyDepth, V> {
        DrawOptions::new(interp, Cull::Back).with_vertices(V::default())
    }

    /// Bins both meshes for bands of `band_rows` rows, in `storage` (about
    /// 3 entries per triangle is plenty for 16-row bands), with the vertex
    /// path `V` the bands will be drawn with; the vertices go into
    /// `caches`, one per mesh, large enough that the bands' draws
    /// transform none again.
    pub fn bin<'s, V: VertexPath>(
        &self,
        storage: &'s mut [u16],
        caches: &mut SceneCaches,
        band_rows: usize,
    ) -> Result<SceneBins<'s, '_>, Error> {
        let opts = Self::options::<V>(Interp::Perspective);
        let (a, b) = storage.split_at_mut(storage.len() / 4);
        let floor = self.floor.mesh()?;
        let sphere = self.sphere.mesh()?;
        let mvp = self.view_projection.mul(&self.sphere_model);
        let vp = &self.view_projection;
        Ok(SceneBins {
            floor: Bins::new_cached(
                a,
                &mut caches.floor,
                &floor,
                vp,
                &opts,
                WIDTH,
                HEIGHT,
                band_rows,
            )?,
            sphere: Bins::new_cached(
                b,
                &mut caches.sphere,
                &sphere,
                &mvp,
                &opts,
                WIDTH,
                HEIGHT,
                band_rows,
            )?,
            meshes: [floor, sphere],
            sphere_mvp: mvp,
        })
    }

    /// Draws the triangles of `bins` that touch the band `fb` covers, with
    /// the vertices `caches` holds from the binning.
    pub fn draw_band<S: Shader<N, Color = Rgb565>, const N: usize, V: VertexPath>(
        &self,
        fb: &mut Framebuffer<'_, Rgb565>,
        shader: &S,
        interp: Interp,
        bins: &SceneBins<'_, '_>,
        caches: &mut SceneCaches,
    ) -> Stats {
        let opts = Self::options::<V>(interp);
        let [floor, sphere] = &bins.meshes;
        let vp = &self.view_projection;
        let c = &mut caches.floor;
        let mut stats = draw_binned_cached(fb, c, floor, vp, shader, &opts, &bins.floor);
        let (c, mvp) = (&mut caches.sphere, &bins.sphere_mvp);
        stats += draw_binned_cached(fb, c, sphere, mvp, shader, &opts, &bins.sphere);
        stats
    }

    /// Draws the floor, then the sphere, back faces culled, into `fb`
    /// (which the caller has cleared) with `shader`, `interp` and the
    /// vertex path `V`.
    pub fn draw<S: Shader<N, Color = Rgb565>, const N: usize, V: VertexPath>(
        &self,
        fb: &mut Framebuffer<'_, Rgb565>,
        shader: &S,
        interp: Interp,
    ) -> Stats {
        let opts = Self::options::<V>(interp);
        let mut stats = Stats::default();
        if let Ok(floor) = self.floor.mesh() {
            stats += draw(fb, &floor, &self.view_projection, shader, &opts);
        }
        if let Ok(sphere) = self.sphere.mesh() {
            let mvp = self.view_projection.mul(&self.sphere_model);
            stats += draw(fb, &sphere, &mvp, shader, &opts);
        }
        stats
    }
}

/// The post-transform caches of the scene's two meshes for band
/// rendering: one entry per vertex at least (81 and 561), so a frame
/// transforms each vertex once (41,968 bytes on a 32-bit core, a static in
/// firmware).
#[derive(Debug, Clone)]
pub struct SceneCaches {
    floor: VertexCache<128>,
    sphere: VertexCache<1024>,
}

impl SceneCaches {
    /// Empty caches.
    pub const fn new() -> Self {
        SceneCaches {
            floor: VertexCache::new(),
            sphere: VertexCache::new(),
        }
    }
}

impl Default for SceneCaches {
    fn default() -> Self {
        Self::new()
    }
}

/// Per-band triangle lists of the scene's two meshes (up to 16 bands),
/// with the validated meshes and the sphere's matrix they were made from:
/// the bands draw from these, so a mesh is validated once per frame, not
/// once per band (validation walks every index).
#[derive(Debug)]
pub struct SceneBins<'s, 'm> {
    floor: Bins<'s, 16>,
    sphere: Bins<'s, 16>,
    meshes: [Mesh<'m>; 2],
    sphere_mvp: Mat4,
}

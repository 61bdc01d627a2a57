//! The peers on `sphere_floor`: the same meshes, camera, texture (128 x 128
//! Rgb565, repeat), resolution (320 x 240), back-face culling and depth
//! test, single thread, each driven through its own public API.
//!
//! * embedded-3dgfx 0.7 (`textured`, `row_width_320`, `depth-u16`): a
//!   `K3dengine` with its own camera set to the scene's (eye, target,
//!   fovy 60 degrees, near 0.5, far 100), two `K3dMesh`es in
//!   `RenderMode::Textured` (face normals given so that it culls back faces;
//!   the sphere scaled by 1.6 and moved to (0, 1.2, 0)), `record` then
//!   `execute_with_textures` into an Rgb565 `DrawTarget`. Its sampler is
//!   nearest with repeat; its scanlines are perspective-correct at 16-pixel
//!   sub-spans. It projects vertices to whole pixels and drops every
//!   triangle with a vertex off screen or outside the near/far range (it
//!   does not clip textured triangles), so much of the floor is missing.
//! * euc 0.5: a `Pipeline` whose vertex shader is the core's f32 matrix
//!   times the position and whose fragment shader is the nearest texel
//!   (repeat) of the perspective-correct interpolated uv, drawn with
//!   `Triangles<_, BackfaceCullingEnabled>` into `Buffer2d`s (u16 colour,
//!   f32 depth cleared to 1). It does not clip either.
//!
//! The clear is not timed (as for the core: render only).

use super::{DrawData, H, PerfScene, SceneId, W, time_frames};
use embedded_3dgfx::engine::K3dengine;
use embedded_3dgfx::pipeline::command_buffer::CommandBuffer;
use embedded_3dgfx::pipeline::rasterize::texture::{Texture as GfxTexture, TextureManager};
use embedded_3dgfx::pipeline::renderer::FrameCtx;
use embedded_3dgfx::pipeline::vertex::mesh::{Geometry as GfxGeometry, K3dMesh, RenderMode};
use embedded_graphics_core::Pixel;
use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{OriginDimensions, Size};
use embedded_graphics_core::pixelcolor::{IntoStorage, Rgb565, RgbColor};
use euc::buffer::Buffer2d;
use euc::rasterizer::{BackfaceCullingEnabled, Triangles};
use euc::{Pipeline, Target};
use fixel_scenes::sphere_floor::{TEX, TEXTURE, texel_raw};
use std::time::Instant;

/// A peer engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Peer {
    /// embedded-3dgfx 0.7.
    Embedded3dgfx,
    /// euc 0.5.
    Euc,
}

impl Peer {
    /// Both.
    pub const ALL: [Peer; 2] = [Peer::Embedded3dgfx, Peer::Euc];

    /// Crate name and version.
    pub fn name(self) -> &'static str {
        match self {
            Peer::Embedded3dgfx => "embedded-3dgfx 0.7",
            Peer::Euc => "euc 0.5",
        }
    }

    /// File stem.
    pub fn stem(self) -> &'static str {
        match self {
            Peer::Embedded3dgfx => "embedded-3dgfx",
            Peer::Euc => "euc",
        }
    }
}

/// An Rgb565 frame as embedded-graphics `DrawTarget`.
#[derive(Debug, Clone)]
pub struct Screen565 {
    /// Pixels, row-major.
    pub pixels: Vec<Rgb565>,
}

impl OriginDimensions for Screen565 {
    fn size(&self) -> Size {
        Size::new(W as u32, H as u32)
    }
}

impl DrawTarget for Screen565 {
    type Color = Rgb565;
    type Error = core::convert::Infallible;
    fn draw_iter<I: IntoIterator<Item = Pixel<Rgb565>>>(
        &mut self,
        it: I,
    ) -> Result<(), Self::Error> {
        for Pixel(p, c) in it {
            if (0..W as i32).contains(&p.x)
                && (0..H as i32).contains(&p.y)
                && let Some(px) = self.pixels.get_mut(p.y as usize * W + p.x as usize)
            {
                *px = c;
            }
        }
        Ok(())
    }
}

struct GfxMeshData {
    vertices: Vec<[f32; 3]>,
    faces: Vec<[usize; 3]>,
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
}

impl GfxMeshData {
    fn new(d: &DrawData) -> Self {
        let faces: Vec<[usize; 3]> = d.triangles.iter().map(|t| t.map(usize::from)).collect();
        let normals = faces
            .iter()
            .map(|f| {
                GfxGeometry::calculate_face_normal(
                    &d.positions[f[0]],
                    &d.positions[f[1]],
                    &d.positions[f[2]],
                )
            })
            .collect();
        GfxMeshData {
            vertices: d.positions.clone(),
            faces,
            normals,
            uvs: d.uvs.clone(),
        }
    }

    fn geometry(&self, texture_id: u32) -> GfxGeometry<'_> {
        GfxGeometry {
            vertices: &self.vertices,
            faces: &self.faces,
            colors: &[],
            lines: &[],
            normals: &self.normals,
            vertex_normals: &[],
            uvs: &self.uvs,
            texture_id: Some(texture_id),
        }
    }
}

/// embedded-3dgfx set up on `sphere_floor`.
pub struct Gfx {
    engine: K3dengine,
    textures: TextureManager<1>,
    texture_id: u32,
    floor: GfxMeshData,
    sphere: GfxMeshData,
    commands: Box<CommandBuffer<2048>>,
    /// The frame.
    pub screen: Screen565,
    /// Its depth buffer.
    pub zbuffer: Vec<embedded_3dgfx::ZDepth>,
}

impl Gfx {
    /// Sets the engine up on the scene.
    pub fn new() -> Self {
        let scene = PerfScene::new(SceneId::SphereFloor);
        let mut engine = K3dengine::new(W as u16, H as u16);
        engine.camera.set_fovy(60f32.to_radians());
        engine.camera.set_near_far(0.5, 100.0);
        engine.camera.set_position([0.0, 2.0, 6.0].into());
        engine.camera.set_target([0.0, 0.5, 0.0].into());
        let mut textures = TextureManager::<1>::new();
        let texture_id = textures
            .add_texture(GfxTexture::new(&TEXTURE, TEX as u32, TEX as u32))
            .expect("room for the texture");
        Gfx {
            engine,
            textures,
            texture_id,
            floor: GfxMeshData::new(&scene.draws[0]),
            sphere: GfxMeshData::new(&scene.draws[1]),
            commands: Box::new(CommandBuffer::new()),
            screen: Screen565 {
                pixels: vec![Rgb565::BLACK; W * H],
            },
            zbuffer: vec![embedded_3dgfx::Z_MAX_VALUE; W * H],
        }
    }

    /// Clears (not timed), renders; returns (0, render ns, covered).
    pub fn frame(&mut self) -> (u64, u64, usize) {
        self.screen.pixels.fill(Rgb565::BLACK);
        self.zbuffer.fill(embedded_3dgfx::Z_MAX_VALUE);
        let t0 = Instant::now();
        let mut floor = K3dMesh::new(self.floor.geometry(self.texture_id));
        floor.set_render_mode(RenderMode::Textured);
        let mut sphere = K3dMesh::new(self.sphere.geometry(self.texture_id));
        sphere.set_render_mode(RenderMode::Textured);
        sphere.set_scale(1.6);
        sphere.set_position(0.0, 1.2, 0.0);
        self.commands.clear();
        self.engine
            .record([&floor, &sphere], &mut self.commands, None)
            .expect("record");
        let mut frame = FrameCtx {
            zbuffer: &mut self.zbuffer,
            width: W,
            height: H,
        };
        self.engine
            .execute_with_textures(
                &mut self.screen,
                &mut frame,
                &self.commands,
                &self.textures,
                None,
            )
            .expect("execute");
        let ns = super::nanos(t0.elapsed());
        (0, ns, self.covered())
    }

    /// Pixels written (depth below the far value).
    pub fn covered(&self) -> usize {
        self.zbuffer
            .iter()
            .filter(|&&z| z != embedded_3dgfx::Z_MAX_VALUE)
            .count()
    }

    /// The frame, 8 bits per channel, and its coverage.
    pub fn image(&self) -> (Vec<[u8; 3]>, Vec<bool>) {
        let rgb = self.screen.pixels.iter().map(|&c| super::rgb8(c)).collect();
        let cov = self
            .zbuffer
            .iter()
            .map(|&z| z != embedded_3dgfx::Z_MAX_VALUE)
            .collect();
        (rgb, cov)
    }
}

impl Default for Gfx {
    fn default() -> Self {
        Self::new()
    }
}

impl core::fmt::Debug for Gfx {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("Gfx")
    }
}

/// The euc pipeline: vertex = index into the draw's tables.
struct EucTextured<'a> {
    d: &'a DrawData,
}

impl Pipeline for EucTextured<'_> {
    type Vertex = u16;
    type VsOut = (f32, f32);
    type Pixel = u16;
    #[inline]
    fn vert(&self, i: &u16) -> ([f32; 4], (f32, f32)) {
        let k = usize::from(*i);
        let uv = self.d.uvs[k];
        (self.d.mvp.transform(self.d.positions[k]), (uv[0], uv[1]))
    }
    #[inline]
    fn frag(&self, &(u, v): &(f32, f32)) -> u16 {
        let n = TEX as f32;
        let x = ((u * n).floor() as i32 & (TEX as i32 - 1)) as u32;
        let y = ((v * n).floor() as i32 & (TEX as i32 - 1)) as u32;
        texel_raw(x, y)
    }
}

/// euc set up on `sphere_floor`.
pub struct Euc {
    scene: PerfScene,
    indices: Vec<Vec<u16>>,
    /// Colour (raw Rgb565).
    pub color: Buffer2d<u16>,
    /// Depth (1 is far).
    pub depth: Buffer2d<f32>,
}

impl Euc {
    /// Sets the pipeline up on the scene.
    pub fn new() -> Self {
        let scene = PerfScene::new(SceneId::SphereFloor);
        let indices = scene
            .draws
            .iter()
            .map(|d| d.triangles.iter().flatten().copied().collect())
            .collect();
        Euc {
            scene,
            indices,
            color: Buffer2d::new([W, H], 0),
            depth: Buffer2d::new([W, H], 1.0),
        }
    }

    /// Clears (not timed), renders; returns (0, render ns, covered).
    pub fn frame(&mut self) -> (u64, u64, usize) {
        self.color.clear(0);
        self.depth.clear(1.0);
        let t0 = Instant::now();
        for (d, idx) in self.scene.draws.iter().zip(&self.indices) {
            EucTextured { d }.draw::<Triangles<'_, Buffer2d<f32>, BackfaceCullingEnabled>, _>(
                idx,
                &mut self.color,
                Some(&mut self.depth),
            );
        }
        let ns = super::nanos(t0.elapsed());
        (0, ns, self.covered())
    }

    fn depth_at(&self, i: usize) -> f32 {
        let d: &[f32] = self.depth.as_ref();
        d[i]
    }

    /// Pixels written (depth below 1).
    pub fn covered(&self) -> usize {
        (0..W * H).filter(|&i| self.depth_at(i) < 1.0).count()
    }

    /// The frame, 8 bits per channel, and its coverage.
    pub fn image(&self) -> (Vec<[u8; 3]>, Vec<bool>) {
        let c: &[u16] = self.color.as_ref();
        let rgb = c
            .iter()
            .map(|&raw| {
                super::rgb8(Rgb565::from(
                    embedded_graphics_core::pixelcolor::raw::RawU16::new(raw),
                ))
            })
            .collect();
        let cov = (0..W * H).map(|i| self.depth_at(i) < 1.0).collect();
        (rgb, cov)
    }
}

impl Default for Euc {
    fn default() -> Self {
        Self::new()
    }
}

impl core::fmt::Debug for Euc {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("Euc")
    }
}

/// Times `frames` frames of a peer.
pub fn time_peer(peer: Peer, frames: usize) -> super::Timing {
    match peer {
        Peer::Embedded3dgfx => {
            let mut g = Gfx::new();
            time_frames(frames, || g.frame())
        }
        Peer::Euc => {
            let mut e = Euc::new();
            time_frames(frames, || e.frame())
        }
    }
}

/// One frame of a peer: its image (8-bit RGB) and coverage.
pub fn peer_image(peer: Peer) -> (Vec<[u8; 3]>, Vec<bool>) {
    match peer {
        Peer::Embedded3dgfx => {
            let mut g = Gfx::new();
            g.frame();
            g.image()
        }
        Peer::Euc => {
            let mut e = Euc::new();
            e.frame();
            e.image()
        }
    }
}

/// Raw Rgb565 bits (for checks).
pub fn raw(c: Rgb565) -> u16 {
    c.into_storage()
}

//! Per-pixel shading: a material applied to interpolated attributes.

use super::clip::NATTR;
use super::material::{Filter, RefMaterial, RefTexture};
use super::solid::{arg_boundary_dist, marble, sphere_uv, stripes};
use super::texture::{boundary_dist, round8, sample_2d, volume_coords};

/// What shading one fragment gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shaded {
    /// Unrounded colour.
    pub color: [f64; 3],
    /// Rounded colour.
    pub rgb: [u8; 3],
    /// The uv a 2-D texture was sampled at.
    pub uv: Option<[f64; 2]>,
    /// That uv in texel space.
    pub texel: Option<[f64; 2]>,
    /// Distance of the texel-space point to a texel boundary.
    pub texel_dist: f64,
    /// Distance of a stripe sine's argument to a multiple of pi.
    pub stripe_dist: f64,
}

impl Shaded {
    fn plain(color: [f64; 3]) -> Self {
        Shaded {
            color,
            rgb: color.map(round8),
            uv: None,
            texel: None,
            texel_dist: f64::INFINITY,
            stripe_dist: f64::INFINITY,
        }
    }
}

fn textured(tex: &RefTexture, uv: [f64; 2], k: [f64; 3]) -> Shaded {
    let (w, h) = tex.size();
    let texel = [uv[0] * w as f64, uv[1] * h as f64];
    let c = sample_2d(tex, uv[0], uv[1]);
    let (color, rgb) = if tex.modulate {
        let mut color = [0.0; 3];
        let mut rgb = [0u8; 3];
        for i in 0..3 {
            color[i] = c[i] * k[i] / 255.0;
            rgb[i] = round8(f64::from(round8(c[i])) * k[i] / 255.0);
        }
        (color, rgb)
    } else {
        (c, c.map(round8))
    };
    Shaded {
        color,
        rgb,
        uv: Some(uv),
        texel: Some(texel),
        texel_dist: boundary_dist(texel[0]).min(boundary_dist(texel[1])),
        stripe_dist: f64::INFINITY,
    }
}

/// Shades a fragment with interpolated attributes `a = [u, v, r, g, b, px, py, pz]`.
pub fn shade(material: &RefMaterial, a: &[f64; NATTR]) -> Shaded {
    let k = [a[2], a[3], a[4]];
    let p = [a[5], a[6], a[7]];
    match material {
        RefMaterial::Flat(c) => Shaded::plain(c.map(f64::from)),
        RefMaterial::VertexColor => Shaded::plain(k),
        RefMaterial::Texture(tex) => textured(tex, [a[0], a[1]], k),
        RefMaterial::SphereMap(tex) => textured(tex, sphere_uv(p), k),
        RefMaterial::Volume(vol) => {
            let mut s = Shaded::plain(super::texture::sample_3d(vol, vol.filter, p));
            let q = volume_coords(vol, p);
            s.texel_dist = q
                .iter()
                .map(|&c| boundary_dist(c))
                .fold(f64::INFINITY, f64::min);
            s
        }
        RefMaterial::Stripes {
            kind,
            dir,
            w,
            c0,
            c1,
        } => {
            let (c, arg) = stripes(*kind, *dir, *w, *c0, *c1, p);
            let mut s = Shaded::plain(c);
            s.stripe_dist = arg_boundary_dist(arg);
            s
        }
        RefMaterial::Marble {
            dir,
            w,
            amplitude,
            noise,
            c0,
            c1,
        } => {
            let (c, arg) = marble(*dir, *w, *amplitude, noise, *c0, *c1, p);
            let mut s = Shaded::plain(c);
            s.stripe_dist = arg_boundary_dist(arg);
            s
        }
    }
}

/// The filter a material samples with, if it samples a table.
pub fn material_filter(material: &RefMaterial) -> Option<Filter> {
    match material {
        RefMaterial::Texture(t) | RefMaterial::SphereMap(t) => Some(t.filter),
        RefMaterial::Volume(v) => Some(v.filter),
        RefMaterial::Marble { .. } => Some(Filter::Hermite),
        _ => None,
    }
}

//! Running a case: the core's frame, the reference's, their comparison and
//! the contract's checks.

use super::bounds::{PixelInfo, UvStats, max_abs_magnified, pixel_info, uv_stats};
use super::scenes::{
    C0, C1, Case, MARBLE_OFFSET, MARBLE_SCALE, NOISE_OFFSET, NOISE_SCALE, STRIPE_DIR, Scene,
    all_cases, core_wrap, f64s, geometry, ref_material, rgb, texture, wraps,
};
use crate::core_frame::{Geometry, render, uv_from_texel_varyings};
use crate::metrics::{Candidate, Comparison, Tolerances, compare};
use crate::reference::clip::NATTR;
use crate::reference::{Filter, RefImage, RefMaterial, RefTexture, Wrap};
use embedded_graphics_core::pixelcolor::{Gray8, Rgb888};
use fixel::material::{
    self, Bilinear, Hermite, Marble, Nearest, Sampler, SmoothStripes, SphereMap, Stripes, Texture,
    Textured, ValueNoise, Volume, VolumeSampler, VolumeShader,
};
use fixel::{Interp, Shader};

/// What a case measured.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The case.
    pub case: Case,
    /// Core against the reference in the same mode (coverage, colour, uv).
    pub comparison: Comparison,
    /// Perspective and span modes, 2-D textures: uv against exact
    /// perspective, with the span bound.
    pub uv: Option<UvStats>,
    /// Largest colour difference per channel against the same-mode
    /// reference over pixels not excused and (2-D textures) not minified.
    pub max_abs_contract: [f64; 3],
    /// Where it is.
    pub worst_contract: Option<(u32, u32)>,
    /// The reference frame in the same mode.
    pub reference: RefImage,
    /// The core's frame.
    pub candidate: Candidate,
    /// The core's draw statistics.
    pub stats: fixel::Stats,
}

/// The core's frame of a case as a candidate (uv from the probe where the
/// material samples a 2-D texture; the sphere map's uv from `sphere_uv` of
/// the interpolated point).
pub fn core_candidate(case: &Case) -> (Candidate, fixel::Stats) {
    let mut g = geometry(case.scene);
    g.int_vertices = case.int;
    let f = case.filter.unwrap_or(Filter::Nearest);
    let mode = case.mode;
    if let Some((size, texels)) = texture(case.scene) {
        let texels: Vec<Rgb888> = texels.into_iter().map(rgb).collect();
        let [wu, wv] = wraps(case.scene);
        let s = Sampler::new(Texture::new(&texels, size[0], size[1]).expect("texture"))
            .wrap(core_wrap(wu), core_wrap(wv));
        if case.scene == Scene::Globe {
            let uv = |v: &[i32; 3]| material::sphere_uv(v.map(|c| c as f32)).map(f64::from);
            return match f {
                Filter::Nearest => {
                    run_core(&g, &SphereMap::<_, Nearest, Rgb888>::new(s), mode, &uv)
                }
                Filter::Bilinear => {
                    run_core(&g, &SphereMap::<_, Bilinear, Rgb888>::new(s), mode, &uv)
                }
                Filter::Hermite => {
                    run_core(&g, &SphereMap::<_, Hermite, Rgb888>::new(s), mode, &uv)
                }
            };
        }
        let shift = if f == Filter::Nearest { 0.0 } else { 0.5 };
        let uv = move |v: &[i32; 2]| uv_from_texel_varyings(v, size, shift);
        return match f {
            Filter::Nearest => run_core(&g, &Textured::<_, Nearest, Rgb888>::new(s), mode, &uv),
            Filter::Bilinear => run_core(&g, &Textured::<_, Bilinear, Rgb888>::new(s), mode, &uv),
            Filter::Hermite => run_core(&g, &Textured::<_, Hermite, Rgb888>::new(s), mode, &uv),
        };
    }
    match case.scene {
        Scene::Stripes => {
            let st = Stripes::new(STRIPE_DIR, 0.23, rgb(C0), rgb(C1)).expect("stripes");
            run_core_plain(&g, &st, mode)
        }
        Scene::SmoothStripes => {
            let st =
                SmoothStripes::<Rgb888>::new(STRIPE_DIR, 0.37, rgb(C0), rgb(C1)).expect("stripes");
            run_core_plain(&g, &st, mode)
        }
        Scene::Marble => {
            let noise = ValueNoise::new(Volume::new(&material::NOISE_16, 16, 16, 16).expect("vol"))
                .transform(MARBLE_SCALE, MARBLE_OFFSET)
                .expect("noise");
            let m = Marble::<Rgb888>::new(STRIPE_DIR, 0.3, 0.8, noise, rgb(C0), rgb(C1))
                .expect("marble");
            run_core_plain(&g, &m, mode)
        }
        Scene::Noise => {
            let v: Volume<'_, Gray8> = Volume::new(&material::NOISE_16, 16, 16, 16).expect("vol");
            let s = VolumeSampler::new(v)
                .transform(NOISE_SCALE, NOISE_OFFSET)
                .expect("volume");
            match f {
                Filter::Nearest => {
                    run_core_plain(&g, &VolumeShader::<_, Nearest, Rgb888>::new(s), mode)
                }
                Filter::Bilinear => {
                    run_core_plain(&g, &VolumeShader::<_, Bilinear, Rgb888>::new(s), mode)
                }
                Filter::Hermite => {
                    run_core_plain(&g, &VolumeShader::<_, Hermite, Rgb888>::new(s), mode)
                }
            }
        }
        _ => unreachable!(),
    }
}

fn run_core<S: Shader<N, Color = Rgb888>, const N: usize>(
    g: &Geometry,
    shader: &S,
    mode: Interp,
    uv: &dyn Fn(&[i32; N]) -> [f64; 2],
) -> (Candidate, fixel::Stats) {
    let f = render(g, shader, mode);
    (f.candidate(g.width, g.height, Some(uv)), f.stats)
}

fn run_core_plain<S: Shader<N, Color = Rgb888>, const N: usize>(
    g: &Geometry,
    shader: &S,
    mode: Interp,
) -> (Candidate, fixel::Stats) {
    let f = render(g, shader, mode);
    (f.candidate(g.width, g.height, None), f.stats)
}

/// A map from the interpolated attributes `[u, v, r, g, b, px, py, pz]` to
/// texel space.
pub type TexelFn = Box<dyn Fn(&[f64; NATTR]) -> [f64; 2] + Send + Sync>;

/// Texel-space coordinates of a scene's 2-D texture (the sphere map's from
/// the point), see [`TexelFn`].
pub fn texel_fn(scene: Scene) -> Option<TexelFn> {
    let (size, _) = texture(scene)?;
    let (w, h) = (size[0] as f64, size[1] as f64);
    Some(if scene == Scene::Globe {
        Box::new(move |a: &[f64; NATTR]| {
            let uv = crate::reference::solid::sphere_uv([a[5], a[6], a[7]]);
            [uv[0] * w, uv[1] * h]
        })
    } else {
        Box::new(move |a: &[f64; NATTR]| [a[0] * w, a[1] * h])
    })
}

/// For the noise-based solids, the interpolated point in noise texels (x and
/// y of the volume): lets [`pixel_info`] measure how far the 1/256 px snap
/// moves the point, as it does for uv on textured scenes.
fn solid_texel_fn(scene: Scene) -> Option<TexelFn> {
    let (scale, offset) = match scene {
        Scene::Noise => (NOISE_SCALE, NOISE_OFFSET),
        Scene::Marble => (MARBLE_SCALE, MARBLE_OFFSET),
        _ => return None,
    };
    let (s, o) = (f64s(scale), f64s(offset));
    Some(Box::new(move |a: &[f64; NATTR]| {
        [(a[5] * s[0] + o[0]) * 16.0, (a[6] * s[1] + o[1]) * 16.0]
    }))
}

/// Renders a case with the core and with the reference (in the same mode,
/// and for span modes also exactly perspective-correct) and measures it.
pub fn run(case: &Case) -> Outcome {
    let g = geometry(case.scene);
    let material = ref_material(case.scene, case.filter);
    let reference = g.ref_scene(material.clone(), case.mode).render();
    let (candidate, stats) = core_candidate(case);
    let comparison = compare(&reference, &candidate, &Tolerances::default());
    let mut uv = None;
    let mut info = None;
    if let (Some((size, _)), Some(texel_of)) = (texture(case.scene), texel_fn(case.scene)) {
        let exact = if case.mode == Interp::Perspective {
            reference.clone()
        } else {
            g.ref_scene(material, Interp::Perspective).render()
        };
        let n = match case.mode {
            Interp::Perspective | Interp::Affine => None,
            m => m.span_len(),
        };
        let wr = wraps(case.scene);
        let period = [0, 1].map(|k| wr[k].period(size[k]));
        let pi = pixel_info(&g, n, &exact, &*texel_of, period);
        if case.mode != Interp::Affine {
            uv = Some(uv_stats(&exact, &candidate, &pi, size, wr));
        }
        info = Some(pi);
    } else if let Some(texel_of) = solid_texel_fn(case.scene) {
        // Solids: the colour line applies where the noise is not minified
        // (at most 1 noise texel per pixel), as for textures.
        if case.mode == Interp::Perspective {
            info = Some(pixel_info(&g, None, &reference, &*texel_of, [None, None]));
        }
    }
    let (max_abs_contract, worst_contract) =
        max_abs_magnified(&reference, &candidate, info.as_deref(), false);
    Outcome {
        case: *case,
        comparison,
        uv,
        max_abs_contract,
        worst_contract,
        reference,
        candidate,
        stats,
    }
}

/// A 2-D texture draw measured like a [`Case`]: `g` drawn with a
/// `size` texture of `texels`, wraps `wrap`, filter `filter`, in `mode`, by
/// the core (`Textured`, Rgb888) and the reference; `name` labels it.
pub fn run_texture(
    name: &str,
    g: &Geometry,
    size: [usize; 2],
    texels: &[[u8; 3]],
    wrap: [Wrap; 2],
    filter: Filter,
    mode: Interp,
) -> (Outcome, Vec<Option<PixelInfo>>) {
    let t: Vec<Rgb888> = texels.iter().copied().map(rgb).collect();
    let s = Sampler::new(Texture::new(&t, size[0], size[1]).expect("texture"))
        .wrap(core_wrap(wrap[0]), core_wrap(wrap[1]));
    let shift = if filter == Filter::Nearest { 0.0 } else { 0.5 };
    let uvf = move |v: &[i32; 2]| uv_from_texel_varyings(v, size, shift);
    let (candidate, stats) = match filter {
        Filter::Nearest => run_core(g, &Textured::<_, Nearest, Rgb888>::new(s), mode, &uvf),
        Filter::Bilinear => run_core(g, &Textured::<_, Bilinear, Rgb888>::new(s), mode, &uvf),
        Filter::Hermite => run_core(g, &Textured::<_, Hermite, Rgb888>::new(s), mode, &uvf),
    };
    let material = RefMaterial::Texture(
        RefTexture::from_rgb(size[0] as u32, size[1] as u32, texels, filter)
            .with_wrap(wrap[0], wrap[1]),
    );
    let reference = g.ref_scene(material.clone(), mode).render();
    let exact = if mode == Interp::Perspective {
        reference.clone()
    } else {
        g.ref_scene(material, Interp::Perspective).render()
    };
    let n = match mode {
        Interp::Perspective | Interp::Affine => None,
        m => m.span_len(),
    };
    let period = [0, 1].map(|k| wrap[k].period(size[k]));
    let (w, h) = (size[0] as f64, size[1] as f64);
    let texel_of = move |a: &[f64; NATTR]| [a[0] * w, a[1] * h];
    let info = pixel_info(g, n, &exact, &texel_of, period);
    let uv = (mode != Interp::Affine).then(|| uv_stats(&exact, &candidate, &info, size, wrap));
    let comparison = compare(&reference, &candidate, &Tolerances::default());
    let (max_abs_contract, worst_contract) =
        max_abs_magnified(&reference, &candidate, Some(&info), false);
    let _ = name;
    let o = Outcome {
        case: Case {
            scene: Scene::FarUv,
            filter: Some(filter),
            mode,
            int: g.int_vertices,
        },
        comparison,
        uv,
        max_abs_contract,
        worst_contract,
        reference,
        candidate,
        stats,
    };
    (o, info)
}

/// The contract lines an outcome breaks (empty if none): unexcused coverage
/// mismatches; uv over bound + 2^-8 (perspective and span modes);
/// in perspective mode, colour over 0 (nearest) or 1 LSB (other filters and
/// materials) on the pixels the colour lines apply to.
pub fn contract_failures(o: &Outcome) -> Vec<String> {
    let mut f = Vec::new();
    let c = &o.comparison;
    if c.coverage_mismatch_unexcused > 0 {
        f.push(format!(
            "{} unexcused coverage mismatches, first {:?}",
            c.coverage_mismatch_unexcused, c.first_coverage_mismatch
        ));
    }
    if let Some(u) = o.uv
        && (u.max_excess > 0.0 || u.max_excess.is_nan())
    {
        f.push(format!(
            "uv {:.5} texel, {:+.5} over bound + 2^-8 at {:?}",
            u.max_err, u.max_excess, u.worst
        ));
    }
    if o.case.mode == Interp::Perspective {
        let bound = if o.case.filter == Some(Filter::Nearest) {
            0.0
        } else {
            1.0
        };
        let m = o.max_abs_contract.iter().copied().fold(0.0, f64::max);
        if m > bound {
            f.push(format!(
                "colour {m} > {bound} LSB at {:?}",
                o.worst_contract
            ));
        }
    }
    f
}

/// Runs every case (in parallel on the available cores).
pub fn run_all() -> Vec<Outcome> {
    let cases = all_cases();
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(4);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut out: Vec<Option<Outcome>> = vec![None; cases.len()];
    let results = std::sync::Mutex::new(&mut out);
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(c) = cases.get(i) else { break };
                    let o = run(c);
                    results.lock().expect("lock")[i] = Some(o);
                }
            });
        }
    });
    out.into_iter()
        .map(|o| o.expect("every case ran"))
        .collect()
}

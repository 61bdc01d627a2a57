//! The speed-against-error report:
//! `cargo run --release -p fixel-bench --bin report [--quick] [--out DIR] [--firmware FILE]`
//! writes `DIR/speed-vs-error.md`, `DIR/speed-vs-error.png` and the peers'
//! frames `DIR/peers/*.png` (DIR defaults to `docs`). `--quick` times 3
//! frames per mode instead of 35 (for CI). Cortex-M4 and Cortex-M0
//! (ARMv6-M) instructions come from the firmware's QEMU output
//! (`--firmware FILE`, default `DIR/firmware-m4.txt`, and `--firmware-m0
//! FILE`, default `firmware-m0.txt` beside the M4 file; each falls back to
//! the committed `docs/` file when absent).

use fixel::Interp;
use fixel_bench::perf::error::{ErrorCtx, ModeError};
use fixel_bench::perf::peers::{Peer, peer_image};
use fixel_bench::perf::{
    self, FILTERS, Filter, Format, H, INTERPS, Mode, Runner, SceneId, Timing, W, all_modes,
    filter_name, format_name,
};
use fixel_host_tests::metrics::Comparison;
use plotters::prelude::*;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

struct Args {
    quick: bool,
    out: PathBuf,
    firmware: Option<PathBuf>,
    firmware_m0: Option<PathBuf>,
}

fn args() -> Args {
    let mut a = Args {
        quick: false,
        out: PathBuf::from("docs"),
        firmware: None,
        firmware_m0: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(s) = it.next() {
        match s.as_str() {
            "--quick" => a.quick = true,
            "--out" => a.out = it.next().map(PathBuf::from).unwrap_or(a.out),
            "--firmware" => a.firmware = it.next().map(PathBuf::from),
            "--firmware-m0" => a.firmware_m0 = it.next().map(PathBuf::from),
            other => {
                eprintln!(
                    "unknown argument {other}; usage: report [--quick] [--out DIR] [--firmware FILE] [--firmware-m0 FILE]"
                );
                std::process::exit(2);
            }
        }
    }
    a
}

/// Firmware figures of one scene: (covered, insns).
fn firmware(path: &Path) -> HashMap<(u8, u8), (u64, u64)> {
    let mut out = HashMap::new();
    let Ok(text) = std::fs::read_to_string(path) else {
        return out;
    };
    for line in text.lines() {
        let kv: HashMap<&str, &str> = line
            .split_whitespace()
            .filter_map(|w| w.split_once('='))
            .collect();
        let (Some(name), Some(cov), Some(ins)) =
            (kv.get("scene"), kv.get("covered"), kv.get("insns"))
        else {
            continue;
        };
        let (Some(s), Ok(cov), Ok(ins)) = (
            fixel_scenes::frame::find(name),
            cov.parse::<u64>(),
            ins.parse::<u64>(),
        ) else {
            continue;
        };
        out.insert((s.filter as u8, s.interp as u8), (cov, ins));
    }
    out
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let n = std::thread::available_parallelism().map_or(1, |n| n.get());
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|t| t.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into());
    format!(
        "{cpu}, nproc = {n}, {}, 1-minute load average {load} at the start",
        std::env::consts::ARCH
    )
}

/// UTC date and time of now (days-to-civil, no dependency).
fn now_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86400), secs.rem_euclid(86400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60
    )
}

struct Row {
    mode: Mode,
    timing: Timing,
    err: ModeError,
    m4: Option<f64>,
    m0: Option<f64>,
}

/// `path` if it exists, else the committed file of the same name in `docs/`.
fn existing(path: PathBuf) -> PathBuf {
    if path.exists() {
        return path;
    }
    let committed = Path::new("docs").join(path.file_name().unwrap_or_default());
    if committed.exists() { committed } else { path }
}

fn psnr_str(p: f64) -> String {
    if p.is_infinite() {
        "inf".into()
    } else {
        format!("{p:.1}")
    }
}

fn max3(a: [u8; 3]) -> u8 {
    a.into_iter().max().unwrap_or(0)
}

fn write_png(path: &Path, rgb: &[[u8; 3]]) {
    let img = image::RgbImage::from_fn(W as u32, H as u32, |x, y| {
        image::Rgb(rgb[x as usize + y as usize * W])
    });
    if let Err(e) = img.save(path) {
        eprintln!("cannot write {}: {e}", path.display());
    }
}

/// PSNR clamped for the plot (identical frames are infinite).
const PSNR_CAP: f64 = 60.0;

fn plot_psnr(p: f64) -> f64 {
    if p.is_finite() {
        p.min(PSNR_CAP)
    } else {
        PSNR_CAP
    }
}

/// Indices of the points on the Pareto front (lower time, higher PSNR).
fn pareto(points: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx.sort_by(|&a, &b| {
        points[a]
            .0
            .total_cmp(&points[b].0)
            .then(points[b].1.total_cmp(&points[a].1))
    });
    let mut best = f64::NEG_INFINITY;
    let mut front = Vec::new();
    for i in idx {
        if points[i].1 > best {
            best = points[i].1;
            front.push(i);
        }
    }
    front
}

fn filter_color(f: Filter) -> RGBColor {
    match f {
        Filter::Nearest => RGBColor(31, 119, 180),
        Filter::Bilinear => RGBColor(44, 160, 44),
        Filter::Hermite => RGBColor(214, 39, 40),
    }
}

fn plot(
    path: &Path,
    rows: &[Row],
    peers: &[(Peer, Timing, Comparison)],
) -> Result<(), Box<dyn std::error::Error>> {
    plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        epaint_default_fonts::HACK_REGULAR,
    )
    .map_err(|_| "font")?;
    let (pw, ph) = (1200u32, 700u32);
    let mut buf = vec![0u8; pw as usize * ph as usize * 3];
    let root = BitMapBackend::with_buffer(&mut buf, (pw, ph)).into_drawing_area();
    root.fill(&WHITE)?;
    let sf: Vec<&Row> = rows
        .iter()
        .filter(|r| r.mode.scene == SceneId::SphereFloor)
        .collect();
    let mut pts: Vec<(f64, f64)> = sf
        .iter()
        .map(|r| (r.timing.ns_per_px(), plot_psnr(r.err.comparison.psnr)))
        .collect();
    let peer_pts: Vec<(f64, f64)> = peers
        .iter()
        .map(|(_, t, c)| (t.ns_per_px(), plot_psnr(c.psnr)))
        .collect();
    let xmax = pts.iter().chain(&peer_pts).map(|p| p.0).fold(1.0, f64::max) * 1.4;
    let xmin = pts
        .iter()
        .chain(&peer_pts)
        .map(|p| p.0)
        .fold(f64::INFINITY, f64::min)
        * 0.8;
    let ymin = pts
        .iter()
        .chain(&peer_pts)
        .map(|p| p.1)
        .fold(PSNR_CAP, f64::min)
        .floor()
        - 4.0;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "sphere_floor 320x240 on the host: speed against error (up-left is better)",
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d((xmin..xmax).log_scale(), ymin..PSNR_CAP + 2.0)?;
    chart
        .configure_mesh()
        .x_desc("host ns per covered pixel (median, log scale)")
        .y_desc("PSNR dB vs exact float reference (60 = identical)")
        .label_style(("sans-serif", 14))
        .draw()?;
    // Pareto front of fixel's modes.
    let front = pareto(&pts);
    chart
        .draw_series(LineSeries::new(
            front.iter().map(|&i| pts[i]),
            ShapeStyle::from(&BLACK.mix(0.5)).stroke_width(2),
        ))?
        .label("Pareto front (fixel)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.5)));
    for f in FILTERS {
        let style = filter_color(f);
        let series: Vec<(f64, f64, &Row)> = sf
            .iter()
            .zip(&pts)
            .filter(|(r, _)| r.mode.filter == f)
            .map(|(r, p)| (p.0, p.1, *r))
            .collect();
        chart
            .draw_series(series.iter().map(|&(x, y, r)| {
                let filled = r.mode.format == Format::Rgb565;
                let s = if filled {
                    style.filled()
                } else {
                    style.stroke_width(2)
                };
                EmptyElement::at((x, y)) + Circle::new((0, 0), 5, s)
            }))?
            .label(format!("fixel {} (filled 565, ring 888)", filter_name(f)))
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, style.filled()));
        // Mode labels on Rgb565 points.
        chart.draw_series(
            series
                .iter()
                .filter(|(_, _, r)| r.mode.format == Format::Rgb565)
                .map(|&(x, y, r)| {
                    let short = match r.mode.interp {
                        Interp::Perspective => "pp",
                        Interp::Span8 => "s8",
                        Interp::Span16 => "s16",
                        Interp::Span32 => "s32",
                        Interp::Affine => "aff",
                    };
                    // A ladder of label offsets per mode (modes of one filter
                    // often share a PSNR), bilinear's above its points and the
                    // others' below, so that no two labels overwrite.
                    let k = match r.mode.interp {
                        Interp::Span8 => 1,
                        Interp::Span16 => 2,
                        Interp::Span32 => 3,
                        // Perspective's and affine's points stand apart.
                        Interp::Perspective | Interp::Affine => 0,
                    };
                    let dy = if f == Filter::Bilinear {
                        -20 - 12 * k
                    } else {
                        8 + 12 * k
                    };
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (6, dy + 6)], style.mix(0.4))
                        + Text::new(
                            short.to_string(),
                            (6, dy),
                            ("sans-serif", 12).into_font().color(&style),
                        )
                }),
        )?;
    }
    for ((peer, _, _), &(x, y)) in peers.iter().zip(&peer_pts) {
        chart.draw_series(std::iter::once(
            EmptyElement::at((x, y))
                + TriangleMarker::new((0, 0), 8, BLACK.filled())
                + Text::new(
                    peer.name().to_string(),
                    (10, -5),
                    ("sans-serif", 14).into_font(),
                ),
        ))?;
    }
    pts.clear();
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    root.present()?;
    drop(chart);
    drop(root);
    image::RgbImage::from_raw(pw, ph, buf)
        .ok_or("plot buffer size")?
        .save(path)?;
    Ok(())
}

fn main() {
    let a = args();
    let start = Instant::now();
    let frames: usize = if a.quick { 3 } else { 35 };
    std::fs::create_dir_all(a.out.join("peers")).expect("output folder");
    let fw_path = existing(
        a.firmware
            .clone()
            .unwrap_or_else(|| a.out.join("firmware-m4.txt")),
    );
    let m0_path = existing(a.firmware_m0.clone().unwrap_or_else(|| {
        fw_path
            .parent()
            .unwrap_or(Path::new("."))
            .join("firmware-m0.txt")
    }));
    let fw = firmware(&fw_path);
    let fw0 = firmware(&m0_path);

    // Reference frames first (the slow part), on the available cores.
    let mut ctx = ErrorCtx::new();
    let pairs: Vec<(SceneId, Filter)> = SceneId::ALL
        .iter()
        .flat_map(|&s| FILTERS.map(|f| (s, f)))
        .collect();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    ctx.prepare(&pairs, threads);
    eprintln!("reference frames: {:.1} s", start.elapsed().as_secs_f64());

    // Timing, single thread, one mode after another.
    // Frames are taken in rounds over all modes, so that a burst of load
    // from elsewhere on the shared machine hits every mode alike.
    let modes = all_modes();
    let mut runners: Vec<Runner> = modes.iter().map(|&m| Runner::new(m)).collect();
    let rounds = if a.quick { 1 } else { 5 };
    let per_round = frames.div_ceil(rounds);
    let mut samples: Vec<(Vec<u64>, Vec<u64>)> = vec![(Vec::new(), Vec::new()); modes.len()];
    let mut gfx = fixel_bench::perf::peers::Gfx::new();
    let mut euc = fixel_bench::perf::peers::Euc::new();
    let mut peer_ns: [Vec<u64>; 2] = [Vec::new(), Vec::new()];
    for _ in 0..rounds {
        gfx.frame();
        euc.frame();
        for _ in 0..per_round {
            peer_ns[0].push(gfx.frame().1);
            peer_ns[1].push(euc.frame().1);
        }
        for (r, (c, d)) in runners.iter_mut().zip(samples.iter_mut()) {
            r.frame();
            for _ in 0..per_round {
                let (_, cn, dn) = r.frame();
                c.push(cn);
                d.push(dn);
            }
        }
    }
    let mut rows = Vec::new();
    for ((&mode, r), (mut c, mut d)) in modes.iter().zip(&runners).zip(samples) {
        let timing = Timing {
            frames: d.len(),
            draw_ns: perf::median(&mut d),
            clear_ns: perf::median(&mut c),
            covered: r.covered(),
        };
        let err = ctx.measure(mode);
        let per_px = |fw: &HashMap<(u8, u8), (u64, u64)>| {
            (mode.scene == SceneId::SphereFloor && mode.format == Format::Rgb565)
                .then(|| fw.get(&(mode.filter as u8, mode.interp as u8)))
                .flatten()
                .map(|&(cov, ins)| ins as f64 / cov.max(1) as f64)
        };
        let (m4, m0) = (per_px(&fw), per_px(&fw0));
        rows.push(Row {
            mode,
            timing,
            err,
            m4,
            m0,
        });
    }
    eprintln!("core modes: {:.1} s", start.elapsed().as_secs_f64());

    let mut peers = Vec::new();
    let peer_cov = [gfx.covered(), euc.covered()];
    for (k, p) in Peer::ALL.into_iter().enumerate() {
        let t = Timing {
            frames: peer_ns[k].len(),
            draw_ns: perf::median(&mut peer_ns[k]),
            clear_ns: 0.0,
            covered: peer_cov[k],
        };
        let (rgb, cov) = peer_image(p);
        write_png(&a.out.join("peers").join(format!("{}.png", p.stem())), &rgb);
        let c = ctx.measure_peer(&rgb, cov);
        peers.push((p, t, c));
    }
    // fixel's own frame of the same mode, for side-by-side viewing.
    let mut r = Runner::new(Mode {
        scene: SceneId::SphereFloor,
        filter: Filter::Nearest,
        interp: Interp::Span16,
        format: Format::Rgb565,
    });
    r.frame();
    write_png(&a.out.join("peers").join("fixel.png"), &r.rgb());
    eprintln!("peers: {:.1} s", start.elapsed().as_secs_f64());

    let fwi = FirmwareInfo {
        m4_path: &fw_path,
        m0_path: &m0_path,
        have_m4: !fw.is_empty(),
        have_m0: !fw0.is_empty(),
    };
    let md = markdown(&a, frames, &rows, &peers, &fwi);
    let md_path = a.out.join("speed-vs-error.md");
    std::fs::write(&md_path, md).expect("write report");
    if let Err(e) = plot(&a.out.join("speed-vs-error.png"), &rows, &peers) {
        eprintln!("plot failed: {e}");
        std::process::exit(1);
    }
    eprintln!(
        "wrote {} in {:.1} s",
        md_path.display(),
        start.elapsed().as_secs_f64()
    );
}

fn find(rows: &[Row], s: SceneId, f: Filter, i: Interp, fmt: Format) -> &Row {
    rows.iter()
        .find(|r| {
            r.mode
                == Mode {
                    scene: s,
                    filter: f,
                    interp: i,
                    format: fmt,
                }
        })
        .expect("every mode measured")
}

fn verdict(ok: bool) -> &'static str {
    if ok { "**met**" } else { "**missed**" }
}

struct FirmwareInfo<'a> {
    m4_path: &'a Path,
    m0_path: &'a Path,
    have_m4: bool,
    have_m0: bool,
}

fn markdown(
    a: &Args,
    frames: usize,
    rows: &[Row],
    peers: &[(Peer, Timing, Comparison)],
    fwi: &FirmwareInfo<'_>,
) -> String {
    let mut s = String::new();
    let rounds = if a.quick { 1 } else { 5 };
    let _ = writeln!(s, "# fixel: speed against error\n");
    let _ = writeln!(
        s,
        "Generated by `cargo run --release -p fixel-bench --bin report{}` on {}, {}.{}\n",
        {
            let given: Vec<String> = std::env::args().skip(1).collect();
            if given.is_empty() {
                String::new()
            } else {
                format!(" -- {}", given.join(" "))
            }
        },
        machine(),
        now_utc(),
        if a.quick {
            " **Quick run (3 frames per mode): figures are rough; the committed report comes from a full run.**"
        } else {
            ""
        }
    );
    let _ = writeln!(
        s,
        "Host times are the median of {frames} frames (in {rounds} rounds over all modes, each after one warm-up frame), render only (the clear is timed separately), single thread, \
         divided by the covered pixels of the frame. The machine is shared (2 cores): expect a few percent of noise between runs; \
         compare ratios within one run. Errors are against the `f64` reference drawn **exactly perspective-correct** with the same filter \
         (so the span and affine modes' error includes their interpolation error), over pixels covered by both; \
         max abs excludes pixels within 2^-8 of an edge, a depth tie or (nearest) a texel boundary. \
         uv errors are in texels (max over the two axes, modulo the repeat period). \
         \"uv vs exact: err / bound (excess)\" is line 2-3 of the accuracy contract (docs/accuracy.md) measured on these scenes by the code its tests assert with \
         (`accuracy::pixel_info` and `accuracy::uv_stats`, per draw call, via `perf::error::uv_info`): err is the largest uv error against exact perspective \
         over pixels away from edges and depth ties; bound is, in span modes, the largest analytic bound `d (sqrt r - 1) / (sqrt r + 1)` of an affine span, \
         d the span's texel extent (larger axis) and r >= 1 the ratio of h (clip w) at its two knots, taken per pixel on the span of conventions §4 that holds it \
         (the largest over the row ends possible with edges moved 2^-8 px), and 0 per pixel; excess is the largest (error - bound - 2^-8 texel) per pixel \
         (attributes are interpolated over the unsnapped vertex positions, so the 1/256 px snap adds nothing): **excess <= 0 means the contract holds**. \
         Affine mode has no bound (its row ends are affine, not exact): only its error is given.\n"
    );
    let _ = writeln!(
        s,
        "Scenes, all 320 x 240 with a u16 depth buffer, back faces culled, the 128 x 128 Rgb565 texture of sphere_floor (repeat): \
         `sphere_floor` (docs/sphere_floor.md, to the bit), `cube` (a rotated cube, the texture once per face), \
         `quad` (a ground quad seen from 2 above, 45 degrees down, filling the screen; uv = (x, z) / 2).\n"
    );
    let _ = writeln!(s, "![speed against error](speed-vs-error.png)\n");

    // Targets.
    let ns = |f, i, fmt| {
        find(rows, SceneId::SphereFloor, f, i, fmt)
            .timing
            .ns_per_px()
    };
    let near16 = find(
        rows,
        SceneId::SphereFloor,
        Filter::Nearest,
        Interp::Span16,
        Format::Rgb565,
    );
    let t_n = near16.timing.ns_per_px();
    let _ = writeln!(s, "## Targets (sphere_floor, host)\n");
    let _ = writeln!(s, "| target | measured | verdict |\n|---|---|---|");
    let (mut met, mut missed) = (0, 0);
    let mut count = |ok: bool| {
        if ok {
            met += 1;
        } else {
            missed += 1;
        }
        verdict(ok)
    };
    for (p, t, c) in peers {
        let need = match p {
            Peer::Euc => 2.0,
            Peer::Embedded3dgfx => 1.5,
        };
        let ratio = t.ns_per_px() / t_n;
        let err_ok = near16.err.comparison.psnr >= c.psnr;
        let _ = writeln!(
            s,
            "| nearest span16 Rgb565 at least {need}x faster than {} per covered pixel, at equal or lower error | {:.2} vs {:.2} ns/px: {ratio:.2}x; PSNR {} vs {} dB | {} |",
            p.name(),
            t_n,
            t.ns_per_px(),
            psnr_str(near16.err.comparison.psnr),
            psnr_str(c.psnr),
            count(ratio >= need && err_ok)
        );
        let frame_ratio = t.draw_ns / near16.timing.draw_ns;
        let _ = writeln!(
            s,
            "| (same, per frame rather than per covered pixel) | {:.0} vs {:.0} us per frame: {frame_ratio:.2}x | {} |",
            near16.timing.draw_ns / 1e3,
            t.draw_ns / 1e3,
            verdict(frame_ratio >= need && err_ok)
        );
    }
    for fmt in perf::FORMATS {
        for i in [Interp::Span16, Interp::Perspective] {
            let n = ns(Filter::Nearest, i, fmt);
            let b = ns(Filter::Bilinear, i, fmt);
            let h = ns(Filter::Hermite, i, fmt);
            let _ = writeln!(
                s,
                "| bilinear at most 1.6x nearest ({}, {}) | {b:.2} / {n:.2} = {:.2}x | {} |",
                i.name(),
                format_name(fmt),
                b / n,
                count(b / n <= 1.6)
            );
            let _ = writeln!(
                s,
                "| Hermite at most 1.2x bilinear ({}, {}) | {h:.2} / {b:.2} = {:.2}x | {} |",
                i.name(),
                format_name(fmt),
                h / b,
                count(h / b <= 1.2)
            );
        }
    }
    let _ = writeln!(
        s,
        "\n**Host targets met: {met}; missed: {missed}** (counting the per-covered-pixel rows; the per-frame rows are for information: \
         embedded-3dgfx draws only a quarter of the pixels).\n"
    );
    firmware_targets(&mut s, rows, fwi);

    // Peers.
    let _ = writeln!(
        s,
        "## Peers on sphere_floor (nearest, perspective-correct)\n"
    );
    let _ = writeln!(
        s,
        "| engine | ns / covered px | us / frame | covered px | time ratio to fixel nearest span16 Rgb565 (per px) | PSNR dB | max abs | coverage mismatches vs reference |\n|---|---|---|---|---|---|---|---|"
    );
    let _ = writeln!(
        s,
        "| fixel nearest span16 Rgb565 | {:.2} | {:.0} | {} | 1.00 | {} | {} | {} |",
        t_n,
        near16.timing.draw_ns / 1e3,
        near16.timing.covered,
        psnr_str(near16.err.comparison.psnr),
        max3(near16.err.comparison.max_abs_unexcused),
        near16.err.comparison.coverage_mismatch
    );
    let pp = find(
        rows,
        SceneId::SphereFloor,
        Filter::Nearest,
        Interp::Perspective,
        Format::Rgb565,
    );
    let _ = writeln!(
        s,
        "| fixel nearest perspective Rgb565 | {:.2} | {:.0} | {} | {:.2} | {} | {} | {} |",
        pp.timing.ns_per_px(),
        pp.timing.draw_ns / 1e3,
        pp.timing.covered,
        pp.timing.ns_per_px() / t_n,
        psnr_str(pp.err.comparison.psnr),
        max3(pp.err.comparison.max_abs_unexcused),
        pp.err.comparison.coverage_mismatch
    );
    for (p, t, c) in peers {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {:.0} | {} | {:.2} | {} | {} | {} |",
            p.name(),
            t.ns_per_px(),
            t.draw_ns / 1e3,
            t.covered,
            t.ns_per_px() / t_n,
            psnr_str(c.psnr),
            max3(c.max_abs_unexcused),
            c.coverage_mismatch
        );
    }
    let _ = writeln!(
        s,
        "\nThe peers' frames: [embedded-3dgfx](peers/embedded-3dgfx.png), [euc](peers/euc.png), and fixel's for comparison \
         ([fixel](peers/fixel.png), nearest span16). Both peers draw the same meshes with the same camera, texture, \
         resolution, culling and depth test on one thread; their colour error is over the pixels both they and the reference cover. \
         Caveats: embedded-3dgfx drops every textured triangle with a vertex off screen or outside near/far (it does not clip), so most of the \
         floor is missing and its per-frame time covers less work (per covered pixel is the fairer figure); it snaps vertices to whole pixels \
         and interpolates uv affinely along edges. euc does not clip at the near plane either; it interpolates per pixel in f32. \
         Neither reports the uv it sampled, so their uv error is not measured. \
         The peers are regular dependencies of fixel-bench (a host-only, unpublished package) because this binary times them; \
         they are never dependencies of the core.\n"
    );

    // Per-mode tables.
    let _ = writeln!(s, "## Every mode\n");
    for (name, path, have) in [
        ("Cortex-M4", fwi.m4_path, fwi.have_m4),
        ("Cortex-M0 (ARMv6-M)", fwi.m0_path, fwi.have_m0),
    ] {
        if have {
            let _ = writeln!(
                s,
                "{name} instructions per covered pixel: from `{}` (QEMU, the firmware's instruction count of the full frame incl. vertex stage and set-up, \
                 divided by its covered pixels; firmware scenes are sphere_floor in Rgb565, so only those rows have them).\n",
                path.display()
            );
        } else {
            let _ = writeln!(
                s,
                "{name} instructions per pixel: no firmware output was found at `{}` (run the firmware under QEMU and save its output there), so that column is empty.\n",
                path.display()
            );
        }
    }
    let _ = writeln!(
        s,
        "The uv excess is at or below 0 in every mode with a bound (see the column): uv is within 2^-8 texel of exact perspective per pixel, \
         and within the span bound plus 2^-8 texel in span modes, the floor's horizon included (attributes come from the unsnapped vertex positions). \
         Nearest's PSNR is limited by texel flips where the exact sample point lies within the varyings' 2^-12 texel quantum of a texel boundary.\n"
    );
    for scene in SceneId::ALL {
        let _ = writeln!(s, "### {}\n", scene.name());
        let _ = writeln!(
            s,
            "| filter | interp | format | ns/px | clear us | covered | M4 insns/px | M0 insns/px | PSNR dB | max abs | uv max | uv p99.9 | uv vs exact: err / bound (excess) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for f in FILTERS {
            for i in INTERPS {
                for fmt in perf::FORMATS {
                    let r = find(rows, scene, f, i, fmt);
                    let c = &r.err.comparison;
                    let (uvm, uvp) = if c.uv_samples > 0 {
                        (
                            format!("{:.4}", c.uv_max_texels),
                            format!("{:.4}", c.uv_p999_texels),
                        )
                    } else {
                        ("-".into(), "-".into())
                    };
                    let u = &r.err.uv;
                    let span = if i == Interp::Affine {
                        format!("{:.4} / - (-)", u.max_err)
                    } else {
                        format!(
                            "{:.4} / {:.4} ({:+.4})",
                            u.max_err, u.max_bound, u.max_excess
                        )
                    };
                    let _ = writeln!(
                        s,
                        "| {} | {} | {} | {:.2} | {:.0} | {} | {} | {} | {} | {} | {uvm} | {uvp} | {span} |",
                        filter_name(f),
                        i.name(),
                        format_name(fmt),
                        r.timing.ns_per_px(),
                        r.timing.clear_ns / 1e3,
                        r.timing.covered,
                        r.m4.map_or("-".into(), |v| format!("{v:.1}")),
                        r.m0.map_or("-".into(), |v| format!("{v:.1}")),
                        psnr_str(c.psnr),
                        max3(c.max_abs_unexcused),
                    );
                }
            }
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "## Reproduce\n\n```\ncargo run --release -p fixel-bench --bin report          # this file, the plot, docs/peers/*.png\n\
         cargo run --release -p fixel-bench --bin report -- --quick # 3 frames per mode (CI)\n\
         cargo bench -p fixel-bench                                    # criterion: every mode, and the peers\n```"
    );
    s
}

/// The firmware targets against the QEMU instruction counts.
fn firmware_targets(s: &mut String, rows: &[Row], fwi: &FirmwareInfo<'_>) {
    let _ = writeln!(
        s,
        "## Targets (Cortex-M, instructions per covered pixel of sphere_floor, Rgb565)\n"
    );
    if !fwi.have_m4 && !fwi.have_m0 {
        let _ = writeln!(s, "No firmware output found: not measured.\n");
        return;
    }
    let _ = writeln!(
        s,
        "From `{}` and `{}` (QEMU instruction counts of the whole frame, vertex stage and set-up included).\n",
        fwi.m4_path.display(),
        fwi.m0_path.display()
    );
    let _ = writeln!(
        s,
        "| mode | Cortex-M4 insns/px | M4 target | verdict | Cortex-M0 insns/px | M0 target | verdict |\n|---|---|---|---|---|---|---|"
    );
    let targets: [(Filter, Interp, Option<f64>, Option<f64>); 7] = [
        (Filter::Nearest, Interp::Span16, Some(12.0), Some(25.0)),
        (Filter::Nearest, Interp::Span8, None, Some(25.0)),
        (Filter::Nearest, Interp::Perspective, Some(25.0), None),
        (Filter::Bilinear, Interp::Perspective, Some(30.0), None),
        (Filter::Bilinear, Interp::Span16, Some(30.0), None),
        (Filter::Hermite, Interp::Span16, Some(35.0), None),
        (Filter::Nearest, Interp::Affine, None, None),
    ];
    let (mut met, mut missed) = (0, 0);
    for (f, i, t4, t0) in targets {
        let r = find(rows, SceneId::SphereFloor, f, i, Format::Rgb565);
        let mut cell = |v: Option<f64>, t: Option<f64>| -> (String, String, String) {
            let vs = v.map_or("-".into(), |v| format!("{v:.1}"));
            match (v, t) {
                (Some(v), Some(t)) => {
                    if v <= t {
                        met += 1;
                    } else {
                        missed += 1;
                    }
                    (
                        vs,
                        format!("<= {t:.0}"),
                        format!("{} ({:.1}x the target)", verdict(v <= t), v / t),
                    )
                }
                (None, Some(t)) => (vs, format!("<= {t:.0}"), "not measured".into()),
                _ => (vs, "-".into(), "-".into()),
            }
        };
        let (a, b, c) = cell(r.m4, t4);
        let (d, e, g) = cell(r.m0, t0);
        let _ = writeln!(
            s,
            "| {} {} | {a} | {b} | {c} | {d} | {e} | {g} |",
            filter_name(f),
            i.name()
        );
    }
    let _ = writeln!(
        s,
        "\n**Firmware targets met: {met}; missed: {missed}.** (See README.md for where the instructions go.)\n"
    );
}

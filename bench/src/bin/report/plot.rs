//! The speed-against-error plot and the peers' frames as PNG.

use super::Row;
use fixel::Interp;
use fixel_bench::perf::peers::Peer;
use fixel_bench::perf::{FILTERS, Filter, Format, H, SceneId, Timing, W, filter_name};
use fixel_host_tests::metrics::Comparison;
use plotters::prelude::*;
use std::path::Path;

/// Writes a `W x H` frame as PNG.
pub(super) fn write_png(path: &Path, rgb: &[[u8; 3]]) {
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

/// The plot colour of a filter.
fn filter_color(f: Filter) -> RGBColor {
    match f {
        Filter::Nearest => RGBColor(31, 119, 180),
        Filter::Bilinear => RGBColor(44, 160, 44),
        Filter::Hermite => RGBColor(214, 39, 40),
    }
}

/// The plot: host time against PSNR for every mode, and the peers.
pub(super) fn plot(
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

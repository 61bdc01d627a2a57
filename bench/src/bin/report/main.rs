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
use fixel_bench::perf::{self, FILTERS, Filter, Format, Mode, Runner, SceneId, Timing, all_modes};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

mod machine;
mod markdown;
mod plot;

use machine::firmware;
use markdown::{FirmwareInfo, markdown};
use plot::{plot, write_png};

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

/// One mode of one scene: its host timing and error, and the firmware's
/// instructions per covered pixel where the firmware draws it.
pub(crate) struct Row {
    pub(crate) mode: Mode,
    pub(crate) timing: Timing,
    pub(crate) err: ModeError,
    pub(crate) m4: Option<f64>,
    pub(crate) m0: Option<f64>,
}

/// `path` if it exists, else the committed file of the same name in `docs/`.
fn existing(path: PathBuf) -> PathBuf {
    if path.exists() {
        return path;
    }
    let committed = Path::new("docs").join(path.file_name().unwrap_or_default());
    if committed.exists() { committed } else { path }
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

/// The row of a mode (every mode has one).
pub(crate) fn find(rows: &[Row], s: SceneId, f: Filter, i: Interp, fmt: Format) -> &Row {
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

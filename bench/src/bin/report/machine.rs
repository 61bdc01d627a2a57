//! What the report says about where it ran, and the firmware's figures.

use std::collections::HashMap;
use std::path::Path;

/// Firmware figures of one scene on the float vertex path: (covered, insns).
pub(super) fn firmware(path: &Path) -> HashMap<(u8, u8), (u64, u64)> {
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
        // The report's figures are the default (float) vertex path's; the
        // `*_int` scenes share a filter and mode with them.
        if s.int {
            continue;
        }
        out.insert((s.filter as u8, s.interp as u8), (cov, ins));
    }
    out
}

/// The CPU model, core count, architecture and load of this machine.
pub(super) fn machine() -> String {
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
pub(super) fn now_utc() -> String {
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

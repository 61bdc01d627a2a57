//! Two configuration flags:
//! - `fixel_mul16`: the target's only multiply is 32 x 32 -> 32 bits
//!   (ARMv6-M, ARMv8-M Baseline), so `formats::mul_*` build widening
//!   products from 16-bit halves instead of calling a 64-bit library
//!   routine. The products are exact either way: the same bits.
//!   Any target may set it with `RUSTFLAGS="--cfg fixel_mul16"`: the
//!   host then runs the ARMv6-M arithmetic, which CI tests that way.
//! - `fixel_small`: fixel is built for size (`opt-level = "s"` or `"z"`),
//!   so those products are called rather than inlined at every use.
fn main() {
    println!("cargo:rustc-check-cfg=cfg(fixel_mul16)");
    println!("cargo:rustc-check-cfg=cfg(fixel_small)");
    println!("cargo:rerun-if-env-changed=TARGET");
    println!("cargo:rerun-if-env-changed=OPT_LEVEL");
    let target = std::env::var("TARGET").unwrap_or_default();
    if target.starts_with("thumbv6m") || target.starts_with("thumbv8m.base") {
        println!("cargo:rustc-cfg=fixel_mul16");
    }
    let opt = std::env::var("OPT_LEVEL").unwrap_or_default();
    if opt == "s" || opt == "z" {
        println!("cargo:rustc-cfg=fixel_small");
    }
}

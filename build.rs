//! Link options of the `slidecheck` binary.
//!
//! On Linux with GNU ld, the binary's relative relocations are packed
//! (`-z pack-relative-relocs`, DT_RELR: glibc 2.36 and binutils 2.38 on):
//! the 33,000 pointers a position-independent executable of this size
//! fixes up at every start then take the loader about a tenth of the
//! instructions (docs/benchmarks.md, "Start"). Elsewhere nothing changes.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let linux_gnu = std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux")
        && std::env::var("CARGO_CFG_TARGET_ENV").as_deref() == Ok("gnu");
    if linux_gnu && linker_packs_relocations() {
        println!("cargo:rustc-link-arg-bins=-Wl,-z,pack-relative-relocs");
    }
}

/// Whether the system linker knows `-z pack-relative-relocs` (binutils
/// 2.38 on); an older one would fail the link.
fn linker_packs_relocations() -> bool {
    std::process::Command::new("ld")
        .arg("--help")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("pack-relative-relocs"))
}

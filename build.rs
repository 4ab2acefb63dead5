//! Build steps of the `slidecheck` binary.
//!
//! The built-in rule sets are converted from TOML to JSON into `OUT_DIR`:
//! every process that judges a ride reads its set once, and serde_json
//! reads the same set in about a tenth of the instructions the TOML parser
//! takes (docs/benchmarks.md, "Start"). The TOML files stay the sources
//! users read and override; a unit test holds both forms equal.
//!
//! On Linux with GNU ld, the binary's relative relocations are packed
//! (`-z pack-relative-relocs`, DT_RELR: glibc 2.36 and binutils 2.38 on):
//! the 33,000 pointers a position-independent executable of this size
//! fixes up at every start then take the loader about a tenth of the
//! instructions (docs/benchmarks.md, "Start"). Elsewhere nothing changes.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    rules_as_json();
    let linux_gnu = std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux")
        && std::env::var("CARGO_CFG_TARGET_ENV").as_deref() == Ok("gnu");
    if linux_gnu && linker_packs_relocations() {
        println!("cargo:rustc-link-arg-bins=-Wl,-z,pack-relative-relocs");
    }
}

/// `rules/ID.toml` to `OUT_DIR/rules/ID.json`, for each built-in set.
fn rules_as_json() {
    let out =
        std::path::Path::new(&std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("rules");
    std::fs::create_dir_all(&out).expect("OUT_DIR is writable");
    for id in ["en1069-1", "astm-f2291"] {
        let source = format!("rules/{id}.toml");
        println!("cargo:rerun-if-changed={source}");
        let text = std::fs::read_to_string(&source).unwrap_or_else(|e| panic!("{source}: {e}"));
        let table: toml::Table = toml::from_str(&text).unwrap_or_else(|e| panic!("{source}: {e}"));
        let json = serde_json::to_string(&table).expect("a TOML table is JSON");
        std::fs::write(out.join(format!("{id}.json")), json).expect("OUT_DIR is writable");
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

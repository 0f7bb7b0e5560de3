//! Generates the Rust declarations of Spring's Skirmish AI ABI from our own C declaration in
//! `spring-headers/` (bindgen, which needs libclang: Debian's `libclang-dev`).

use std::env;
use std::path::PathBuf;

fn main() {
    let headers =
        PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("set by cargo")).join("spring-headers");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed={}", headers.display());
    for entry in std::fs::read_dir(&headers)
        .expect("spring-headers/ exists")
        .flatten()
    {
        println!("cargo:rerun-if-changed={}", entry.path().display());
    }

    let bindings = bindgen::Builder::default()
        .header(headers.join("spring_ai.h").display().to_string())
        .clang_arg(format!("-I{}", headers.display()))
        // The callback table, the event and command structs and their topic numbers; nothing
        // from the system headers.
        .allowlist_type("SSkirmishAICallback|SSkirmishAILibrary")
        .allowlist_type("S.*Event")
        .allowlist_type("S.*Command")
        .allowlist_type("EventTopic|CommandTopic|UnitCommandOptions|LevelOfSupport")
        .allowlist_var("COMMAND_TO_ID_ENGINE|UNIT_COMMAND_BUILD_NO_FACING")
        .prepend_enum_name(false)
        .derive_default(true)
        .layout_tests(true)
        .generate_comments(false)
        .generate()
        .unwrap_or_else(|e| panic!("bindgen could not read {}: {e}", headers.display()));

    let out = PathBuf::from(env::var("OUT_DIR").expect("set by cargo")).join("spring_ai.rs");
    bindings
        .write_to_file(&out)
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", out.display()));
}

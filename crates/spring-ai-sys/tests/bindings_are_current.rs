//! The checked-in bindings are what bindgen makes of `spring-headers/` today (needs the feature
//! `bindgen` and libclang; `cargo xtask test` turns both on).

#![cfg(feature = "bindgen")]

use std::path::Path;

#[test]
fn bindings_are_current() {
    let fresh = spring_ai_sys::generate().expect("bindgen reads spring-headers/");
    let checked_in = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/bindings.rs");
    if std::env::var_os("SPRING_AI_SYS_BLESS").is_some() {
        std::fs::write(&checked_in, &fresh).expect("write src/bindings.rs");
        return;
    }
    let old = std::fs::read_to_string(&checked_in).expect("src/bindings.rs is readable");
    assert!(
        old == fresh,
        "src/bindings.rs differs from what bindgen makes of spring-headers/; regenerate it with \
         SPRING_AI_SYS_BLESS=1 cargo test -p spring-ai-sys --features bindgen"
    );
}

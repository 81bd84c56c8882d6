//! The committed C header is what cbindgen generates from the crate now (issue 16: "CI checks
//! the generated header against the committed one"). `STRAPDOWN_BLESS=1 cargo test -p
//! strapdown-ffi --test header` rewrites it after an intended change of the ABI.

use std::path::Path;

#[test]
fn committed_header_is_what_cbindgen_generates() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("config");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(crate_dir)
        // The instruments' structs, which build.rs generates and src/params.rs includes.
        .with_src(Path::new(env!("OUT_DIR")).join("instruments.rs"))
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header")
        .write(&mut generated);
    let path = crate_dir.join("include/strapdown.h");
    if std::env::var_os("STRAPDOWN_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write the header");
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/strapdown.h differs from what cbindgen generates; if the ABI change is \
         intended, run STRAPDOWN_BLESS=1 cargo test -p strapdown-ffi --test header"
    );
}

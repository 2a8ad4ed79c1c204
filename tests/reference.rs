//! The field reference in `docs/` is the checker's own schema: regenerated here, it must equal
//! the committed file (`SHOVEL_BLESS=1 cargo test --test reference` rewrites it after a change).

use std::path::Path;

#[test]
fn field_reference_in_docs_is_what_the_checker_reads() {
    let generated = shovel::check::reference::field_reference().expect("the reference script checks");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/fields.md");
    if std::env::var_os("SHOVEL_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write docs/fields.md");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "docs/fields.md is out of date with the checker; run `SHOVEL_BLESS=1 cargo test --test reference` and review the diff"
    );
}

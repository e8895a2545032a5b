//! `schemas/` must match the message types; regenerate with `cargo run --release -- schemas`.

#[test]
fn schema_files_are_up_to_date() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas");
    for (file, text) in undulate::record::topics::files() {
        let path = dir.join(file);
        let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            on_disk == text,
            "{} is stale: run `cargo run --release -- schemas`",
            path.display()
        );
    }
}

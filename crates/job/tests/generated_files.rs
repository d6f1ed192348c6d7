//! The files generated from the option schema and the report types are current: the README's
//! option table (between `<!-- options:begin -->` and `<!-- options:end -->`) and
//! `web/lib/*.generated.ts`. `REGRADE_UPDATE_GENERATED=1` rewrites them.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn updating() -> bool {
    std::env::var_os("REGRADE_UPDATE_GENERATED").is_some()
}

/// Compares (or, when updating, rewrites) a whole generated file.
fn check_file(relative: &str, generated: &str) {
    let path = root().join(relative);
    if updating() {
        std::fs::write(&path, generated).expect("write the generated file");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(committed == generated, "{relative} is stale: run REGRADE_UPDATE_GENERATED=1 cargo test -p regrade-job --test generated_files");
}

#[test]
fn the_readme_option_table_is_the_schema() {
    const BEGIN: &str = "<!-- options:begin (generated from the option schema) -->\n";
    const END: &str = "<!-- options:end -->";
    let path = root().join("README.md");
    let readme = std::fs::read_to_string(&path).expect("README.md");
    let (Some(start), Some(end)) = (readme.find(BEGIN), readme.find(END)) else {
        panic!("README.md has no option table between {BEGIN:?} and {END:?}");
    };
    let table = regrade_job::schema::options_markdown();
    let current = &readme[start + BEGIN.len()..end];
    if updating() {
        let rewritten = format!("{}{table}{}", &readme[..start + BEGIN.len()], &readme[end..]);
        std::fs::write(&path, rewritten).expect("write README.md");
        return;
    }
    assert!(current == table, "the README's option table is stale: run REGRADE_UPDATE_GENERATED=1 cargo test -p regrade-job --test generated_files");
}

#[test]
fn the_typescript_option_types_are_the_schema() {
    check_file("web/lib/options.generated.ts", &regrade_job::schema::options_typescript());
}

#[test]
fn the_typescript_report_types_are_the_report_structs() {
    check_file("web/lib/report.generated.ts", &regrade_job::schema::report_typescript());
}

//! The binding copies in `docs/` of the project's shared files (outside this repository) must not
//! diverge from them: `docs/scenario-contract.md`, `docs/scenario-contract-3d.md`,
//! `docs/scenario-contract-multirotor.md` and `docs/paper-notes.md` are each a short header, a marker line, then the shared file verbatim.
//! When the shared directory (`../shared` beside the workspace root) is present, the body after
//! the marker must equal the shared file byte for byte; when it is absent (a plain clone of the
//! repository) the comparison is skipped with a note.

use std::path::{Path, PathBuf};

/// The line that ends the added header; everything after it is the verbatim copy.
const MARKER: &str = "<!-- end of header: everything below this line is a verbatim copy of the shared file -->";

/// (copy in the repository, relative to the workspace root; source, relative to the shared dir)
const COPIES: [(&str, &str); 4] = [
    ("docs/scenario-contract.md", "scenario-contract.md"),
    ("docs/scenario-contract-3d.md", "scenario-contract-3d.md"),
    ("docs/scenario-contract-multirotor.md", "scenario-contract-multirotor.md"),
    ("docs/paper-notes.md", "paper/NOTES.md"),
];

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The copy's body: what follows the marker line. Panics if the header or marker is missing.
fn body(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: cannot read: {e}", path.display()));
    let start = text.find(MARKER).unwrap_or_else(|| panic!("{}: no header marker line `{MARKER}`", path.display()));
    let rest = &text[start + MARKER.len()..];
    rest.strip_prefix("\r\n").or_else(|| rest.strip_prefix('\n')).unwrap_or(rest).to_string()
}

/// The first line where `a` and `b` differ (1-based), for the failure message.
fn first_difference(a: &str, b: &str) -> usize {
    a.lines().zip(b.lines()).position(|(x, y)| x != y).unwrap_or(a.lines().count().min(b.lines().count())) + 1
}

#[test]
fn binding_copies_have_a_header_and_a_body() {
    for (copy, _) in COPIES {
        let path = workspace_root().join(copy);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("> **Binding copy.**"), "{copy}: missing the binding-copy header");
        assert!(!body(&path).trim().is_empty(), "{copy}: empty body");
    }
}

#[test]
fn binding_copies_equal_the_shared_files_when_present() {
    let shared = workspace_root().join("../shared");
    for (copy, source) in COPIES {
        let source_path = shared.join(source);
        if !source_path.is_file() {
            println!(
                "note: {} not found; {copy} not compared (the shared directory is outside the repository)",
                source_path.display()
            );
            continue;
        }
        let want = std::fs::read_to_string(&source_path).unwrap();
        let got = body(&workspace_root().join(copy));
        assert!(
            got == want,
            "{copy} has diverged from {} (first difference at body line {}); copy the shared file \
             below the header again",
            source_path.display(),
            first_difference(&got, &want)
        );
    }
}

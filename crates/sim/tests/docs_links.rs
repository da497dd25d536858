//! Every relative markdown link in `README.md` and `docs/*.md` points to a file or directory that
//! exists inside the repository. Links of the form `[text](target)` and `![alt](target)` are
//! checked (an optional `"title"` and a `#anchor` are stripped); `http(s)://`, `mailto:` and
//! pure `#anchor` links are skipped, as is everything inside fenced code blocks.

use std::path::{Path, PathBuf};

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// The markdown files checked: README.md and every docs/*.md.
fn markdown_files(root: &Path) -> Vec<PathBuf> {
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

/// (line number, target) of every inline link outside fenced code blocks.
fn links(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut in_fence = false;
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") || line.trim_start().starts_with("~~~") {
            in_fence = !in_fence;
            continue;
        }
        if in_fence {
            continue;
        }
        let mut rest = line;
        while let Some(start) = rest.find("](") {
            let after = &rest[start + 2..];
            let Some(end) = after.find(')') else { break };
            out.push((i + 1, after[..end].to_string()));
            rest = &after[end + 1..];
        }
    }
    out
}

/// The path part of a link target, or None if it is not a relative file link.
fn relative_path(target: &str) -> Option<&str> {
    let target = target.trim();
    // `path "title"` -> `path`; `<path>` -> `path`.
    let target = target.split_whitespace().next().unwrap_or("");
    let target = target.trim_start_matches('<').trim_end_matches('>');
    if target.is_empty()
        || target.starts_with('#')
        || target.starts_with("http://")
        || target.starts_with("https://")
        || target.starts_with("mailto:")
    {
        return None;
    }
    Some(target.split('#').next().unwrap())
}

/// Every broken relative link, as `file:line: (target) why`.
fn broken_links(root: &Path) -> Vec<String> {
    let mut broken = Vec::new();
    for file in markdown_files(root) {
        let text = std::fs::read_to_string(&file).unwrap();
        let dir = file.parent().unwrap();
        let shown = file.strip_prefix(root).unwrap().display().to_string();
        for (line, target) in links(&text) {
            let Some(path) = relative_path(&target) else { continue };
            let resolved = dir.join(path);
            match resolved.canonicalize() {
                Err(_) => broken.push(format!("{shown}:{line}: ({target}) does not exist")),
                Ok(p) if !p.starts_with(root) => {
                    broken.push(format!("{shown}:{line}: ({target}) is outside the repository"))
                }
                Ok(_) => {}
            }
        }
    }
    broken
}

#[test]
fn relative_markdown_links_point_to_files_in_the_repository() {
    let root = workspace_root();
    let broken = broken_links(&root);
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn the_link_parser_finds_what_it_should() {
    let text = "see [a](docs/a.md) and ![b](img/b.png \"t\"), [c](https://x.org) [d](#top)\n\
                ```\n[e](not/checked.md)\n```\n[f](g.md#sec)";
    let found = links(text);
    let got: Vec<Option<&str>> = found.iter().map(|(_, t)| relative_path(t)).collect();
    assert_eq!(got, vec![Some("docs/a.md"), Some("img/b.png"), None, None, Some("g.md")]);
}

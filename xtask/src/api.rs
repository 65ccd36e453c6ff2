//! The public-API snapshot: `cargo xtask api [--bless]`.
//!
//! Stable rustdoc has no JSON output, so the public surface of every library crate
//! (each `crates/*/src/lib.rs`) is read back from the HTML of `cargo doc --no-deps`:
//! `all.html` lists every public item by path; each item's page gives its declaration
//! (`pub struct …`, a function's signature, a trait with its methods, an enum with its
//! variants, public fields), the signatures of its inherent methods, and the traits it
//! implements (auto traits included: losing `Send` is a break; blanket impls are left
//! out); each module page gives its re-exports (`pub use …`). Tags are stripped, so a
//! line is the Rust text a reader sees, and lines are sorted by item path, so a diff of
//! `docs/api/<crate>.txt` reads as the API change itself. The check fails on any
//! difference and says how to refresh the snapshot; the refresh is the review.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The refresh command, named in every failure message.
pub const BLESS: &str = "cargo xtask api --bless";

/// The snapshot of one crate: the text written to `docs/api/<crate>.txt`.
pub fn snapshot(doc_root: &Path, krate: &str) -> Result<String, String> {
    let dir = doc_root.join(krate.replace('-', "_"));
    let all = read(&dir.join("all.html"))?;
    let mut items: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for href in hrefs(&all) {
        let Some(kind) = item_kind(&href) else {
            continue;
        };
        let page = read(&dir.join(&href))?;
        let path = item_path(krate, &href);
        let mut lines = Vec::new();
        if let Some(decl) = between(&page, "<pre class=\"rust item-decl\">", "</pre>") {
            lines.push(format!("  {}", text(decl)));
        }
        if matches!(kind, "struct" | "enum" | "union" | "type" | "primitive") {
            if let Some(list) = section(&page, "implementations-list") {
                for header in headers(list) {
                    lines.push(format!("  {}", header));
                }
            }
            for id in [
                "trait-implementations-list",
                "synthetic-implementations-list",
            ] {
                if let Some(list) = section(&page, id) {
                    for header in impl_headers(list) {
                        lines.push(format!("  {}", header));
                    }
                }
            }
        }
        items.insert(format!("{kind} {path}"), lines);
    }
    for (module, reexports) in reexports(&dir, krate)? {
        items.insert(format!("re-exports of {module}"), reexports);
    }
    let mut out =
        format!("# Public API of {krate}, from its rustdoc pages. Refresh with `{BLESS}`.\n");
    for (item, lines) in items {
        out.push('\n');
        out.push_str(&item);
        out.push('\n');
        for l in lines {
            let _ = writeln!(out, "{l}");
        }
    }
    Ok(out)
}

/// The library crates: directories under `crates/` with a `src/lib.rs`, sorted.
pub fn library_crates(root: &Path) -> Result<Vec<String>, String> {
    let dir = root.join("crates");
    let mut out = Vec::new();
    let entries = std::fs::read_dir(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for entry in entries {
        let entry = entry.map_err(|e| format!("{}: {e}", dir.display()))?;
        if entry.path().join("src").join("lib.rs").is_file() {
            out.push(entry.file_name().to_string_lossy().into_owned());
        }
    }
    out.sort();
    Ok(out)
}

/// The first line that differs between a snapshot and a fresh listing, for the message.
pub fn first_difference(old: &str, new: &str) -> String {
    let (mut a, mut b) = (old.lines(), new.lines());
    let mut n = 1;
    loop {
        match (a.next(), b.next()) {
            (Some(x), Some(y)) if x == y => n += 1,
            (x, y) => {
                return format!(
                    "line {n}:\n  snapshot: {}\n  now:      {}",
                    x.unwrap_or("(end)"),
                    y.unwrap_or("(end)")
                );
            }
        }
    }
}

fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| {
        format!(
            "cannot read {}: {e} (build the docs first: cargo doc --workspace --no-deps)",
            path.display()
        )
    })
}

/// Every `href="…"` of the item lists of `all.html`, in page order.
fn hrefs(all: &str) -> Vec<String> {
    let body = between(all, "<section id=\"main-content\"", "</section>").unwrap_or(all);
    let mut out = Vec::new();
    let mut rest = body;
    while let Some(i) = rest.find("<li><a href=\"") {
        rest = &rest[i + 13..];
        if let Some(j) = rest.find('"') {
            out.push(rest[..j].to_owned());
            rest = &rest[j..];
        }
    }
    out
}

/// `struct` for `a/b/struct.X.html`, and so on; `None` for anything else.
fn item_kind(href: &str) -> Option<&'static str> {
    let file = href.rsplit('/').next()?;
    const KINDS: [&str; 12] = [
        "struct",
        "enum",
        "trait",
        "fn",
        "type",
        "constant",
        "static",
        "macro",
        "union",
        "traitalias",
        "derive",
        "attr",
    ];
    let prefix = file.split('.').next()?;
    KINDS.iter().copied().find(|k| *k == prefix)
}

/// `mortar_model::paper::PaperLaw` for `paper/struct.PaperLaw.html`.
fn item_path(krate: &str, href: &str) -> String {
    let mut parts: Vec<&str> = href.split('/').collect();
    let file = parts.pop().unwrap_or_default();
    let name = file.split('.').nth(1).unwrap_or(file);
    let mut path = krate.replace('-', "_");
    for p in parts {
        path.push_str("::");
        path.push_str(p);
    }
    path.push_str("::");
    path.push_str(name);
    path
}

/// The text between the first `start` and the next `end` after it.
fn between<'a>(s: &'a str, start: &str, end: &str) -> Option<&'a str> {
    let i = s.find(start)? + start.len();
    let j = s[i..].find(end)?;
    Some(&s[i..i + j])
}

/// The HTML from `<div id="{id}">` up to the next section heading.
fn section<'a>(page: &'a str, id: &str) -> Option<&'a str> {
    let start = format!("<div id=\"{id}\"");
    let i = page.find(&start)?;
    let rest = &page[i + start.len()..];
    let j = rest.find("<h2 ").unwrap_or(rest.len());
    Some(&rest[..j])
}

/// The `impl …` block headers and method signatures (`<h3|h4 class="code-header">`).
fn headers(list: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = list;
    while let Some(i) = rest.find(" class=\"code-header\">") {
        let tag = &rest[..i];
        let is_impl = tag.ends_with("<h3");
        rest = &rest[i + 21..];
        let close = if is_impl { "</h3>" } else { "</h4>" };
        let j = rest.find(close).unwrap_or(rest.len());
        let t = text(&rest[..j]);
        out.push(if is_impl { t } else { format!("  {t}") });
        rest = &rest[j..];
    }
    out
}

/// Only the `impl Trait for Type` headers of a trait-implementation list.
fn impl_headers(list: &str) -> Vec<String> {
    headers(list)
        .into_iter()
        .filter(|h| !h.starts_with(' '))
        .collect()
}

/// The `pub use …;` lines of every module page, keyed by module path.
fn reexports(dir: &Path, krate: &str) -> Result<BTreeMap<String, Vec<String>>, String> {
    let mut out = BTreeMap::new();
    let mut stack: Vec<PathBuf> = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let entries = std::fs::read_dir(&d).map_err(|e| format!("{}: {e}", d.display()))?;
        for entry in entries {
            let entry = entry.map_err(|e| format!("{}: {e}", d.display()))?;
            if entry.path().is_dir() {
                stack.push(entry.path());
            }
        }
        let index = d.join("index.html");
        if !index.is_file() {
            continue;
        }
        let page = read(&index)?;
        let mut lines = Vec::new();
        let mut rest = page.as_str();
        while let Some(i) = rest.find("<dt id=\"reexport.") {
            rest = &rest[i..];
            if let Some(code) = between(rest, "<code>", "</code>") {
                lines.push(format!("  {}", text(code)));
            }
            rest = &rest[17..];
        }
        if !lines.is_empty() {
            let rel = d.strip_prefix(dir).unwrap_or(Path::new(""));
            let mut module = krate.replace('-', "_");
            for c in rel.components() {
                module.push_str("::");
                module.push_str(&c.as_os_str().to_string_lossy());
            }
            out.insert(module, lines);
        }
    }
    Ok(out)
}

/// The text of an HTML fragment: tags (and `<summary>` toggles) removed, entities
/// decoded, whitespace collapsed.
fn text(html: &str) -> String {
    let mut out = String::new();
    let mut rest = html;
    while !rest.is_empty() {
        if rest.starts_with("<summary") {
            let j = rest.find("</summary>").map_or(rest.len(), |j| j + 10);
            rest = &rest[j..];
        } else if rest.starts_with('<') {
            let j = rest.find('>').map_or(rest.len(), |j| j + 1);
            rest = &rest[j..];
        } else {
            let j = rest.find('<').unwrap_or(rest.len());
            out.push_str(&rest[..j]);
            rest = &rest[j..];
        }
    }
    let decoded = out
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&nbsp;", " ")
        .replace("&amp;", "&");
    decoded.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_strips_tags_and_decodes_entities() {
        let h = "pub fn <a href=\"#m\" class=\"fn\">new</a>(x: &amp;<a>T</a>) -&gt; <wbr>Self";
        assert_eq!(text(h), "pub fn new(x: &T) -> Self");
        let t = "pub enum E {<details><summary>Show 2 variants</summary> A,\n B, </details>}";
        assert_eq!(text(t), "pub enum E { A, B, }");
    }

    #[test]
    fn item_paths_and_kinds_come_from_the_file_names() {
        assert_eq!(item_kind("paper/struct.PaperLaw.html"), Some("struct"));
        assert_eq!(item_kind("fn.step.html"), Some("fn"));
        assert_eq!(item_kind("paper/index.html"), None);
        assert_eq!(
            item_path("mortar-model", "paper/struct.PaperLaw.html"),
            "mortar_model::paper::PaperLaw"
        );
    }

    #[test]
    fn trait_impl_lists_keep_headers_not_methods() {
        let list = "<section><h3 class=\"code-header\">impl Clone for X</h3></section>\
                    <section><h4 class=\"code-header\">fn clone(&amp;self) -&gt; X</h4></section>";
        assert_eq!(impl_headers(list), vec!["impl Clone for X".to_owned()]);
        assert_eq!(
            headers(list),
            vec![
                "impl Clone for X".to_owned(),
                "  fn clone(&self) -> X".to_owned()
            ]
        );
    }

    #[test]
    fn first_difference_names_the_line() {
        let d = first_difference("a\nb\nc\n", "a\nx\nc\n");
        assert!(d.starts_with("line 2:"), "{d}");
        assert!(
            d.contains("snapshot: b") && d.contains("now:      x"),
            "{d}"
        );
    }
}

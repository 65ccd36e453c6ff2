//! The equations of a crate guide render as mathematics in a real browser.
//!
//! Builds the docs of `mortar-model` (its guide holds eqs. (1)–(12) in a ```` ```math ````
//! fence and inline `$…$`), puts the bundled KaTeX beside them as `cargo xtask doc`
//! does, loads the front page in headless Chromium with no network, and checks the DOM
//! after the scripts ran: the loader reports success, the display block became KaTeX
//! whose TeX annotation is the README's own source, inline maths rendered, and no
//! expression failed to parse. A screenshot is kept at
//! `<target>/katex-render/mortar_model.png` for a person to look at.
//!
//! Skipped, with the reason printed, when no Chromium is installed (CI has none; on
//! Debian `apt-get install chromium`). Set `CHROMIUM` to use another binary.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|d| ["chromium", "chromium-browser", "google-chrome"].map(|n| d.join(n)))
        .find(|p| p.is_file())
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let dest = to.join(e.file_name());
        if e.path().is_dir() {
            copy_dir(&e.path(), &dest);
        } else {
            std::fs::copy(e.path(), dest).unwrap();
        }
    }
}

/// The first line of the README's ```` ```math ```` fence.
fn first_math_line(readme: &str) -> String {
    let start = readme
        .find("```math\n")
        .expect("the guide has a ```math fence")
        + 8;
    readme[start..]
        .lines()
        .find(|l| !l.trim().is_empty() && !l.starts_with("\\begin"))
        .unwrap()
        .trim()
        .to_owned()
}

#[test]
fn mortar_model_guide_equations_render_in_chromium() {
    let Some(browser) = chromium() else {
        eprintln!(
            "skipped: no chromium on PATH (apt-get install chromium, or set CHROMIUM) \
             to check that the guides' equations render"
        );
        return;
    };
    let root = root();
    // A target directory of its own: the outer `cargo test` holds the build lock of
    // the shared one while its tests run.
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|t| if t.is_absolute() { t } else { root.join(t) })
        .unwrap_or_else(|| root.join("target"))
        .join("katex-render");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(&root)
        .args(["doc", "-p", "mortar-model", "--no-deps", "--quiet"])
        .env("CARGO_TARGET_DIR", &target)
        .env("RUSTDOCFLAGS", "-D warnings")
        .status()
        .expect("cargo runs");
    assert!(status.success(), "cargo doc -p mortar-model failed");
    let doc = target.join("doc");
    copy_dir(&root.join("assets").join("katex"), &doc.join("katex"));
    let page = doc.join("mortar_model").join("index.html");
    let url = format!("file://{}", page.display());
    let headless = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--hide-scrollbars",
        // no network: everything must come from the bundle
        "--proxy-server=127.0.0.1:9",
        // let the loader's scripts finish before the DOM is read
        "--virtual-time-budget=15000",
    ];
    let out = Command::new(&browser)
        .args(headless)
        .arg("--dump-dom")
        .arg(&url)
        .output()
        .expect("chromium runs");
    let dom = String::from_utf8_lossy(&out.stdout);
    assert!(
        dom.contains("data-katex=\"rendered\""),
        "the KaTeX loader did not finish on {url}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        !dom.contains("katex-error"),
        "an expression failed to parse"
    );
    assert!(
        dom.matches("class=\"katex-display\"").count() >= 1,
        "the ```math block of eqs. (1)-(12) was not typeset"
    );
    // inline $…$ of the guide: T, n_c, \bar n_c, tau_c, c, E_0, alpha, zeta_0, s, ...
    let inline = dom.matches("<span class=\"katex\">").count();
    assert!(inline >= 10, "only {inline} inline expressions typeset");
    let readme = std::fs::read_to_string(root.join("crates/mortar-model/README.md")).unwrap();
    let line = first_math_line(&readme);
    let tex = line.split("&&").next().unwrap().trim();
    let escaped = tex
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    assert!(
        dom.contains(&escaped),
        "the typeset block does not carry the README's TeX `{tex}`"
    );

    let shot = target.join("mortar_model.png");
    let _ = std::fs::remove_file(&shot);
    let status = Command::new(&browser)
        .args(headless)
        .arg("--window-size=1100,1900")
        .arg(format!("--screenshot={}", shot.display()))
        .arg(&url)
        .output()
        .expect("chromium runs")
        .status;
    assert!(status.success(), "chromium --screenshot failed");
    let png = std::fs::read(&shot).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    // a blank 1100 x 1900 page compresses to a few kB; rendered text and maths to far more
    assert!(png.len() > 50_000, "screenshot of {} bytes", png.len());
    eprintln!("screenshot of the rendered equations: {}", shot.display());
}

//! The one driver of `cargo xtask verify` and `cargo xtask bench`: selects cases, runs
//! them at full fidelity, writes one JSON record per case and refreshes the human table.
//!
//! This is the only module of the crate that does I/O; cases themselves return rows.

use crate::case::{Case, Context, Fidelity, Kind};
use crate::record::{Check, Record};
use crate::registry;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Command-line options of the `verify` and `bench` binaries.
#[derive(Debug, Clone)]
pub struct Options {
    /// Where records go (`target/verify` or `target/bench`).
    pub out: PathBuf,
    /// The markdown table to refresh (`docs/verification.md` or `docs/benchmarks.md`).
    pub table: Option<PathBuf>,
    /// The command line to print in the table (what a reader types to reproduce it).
    pub command: String,
    /// Case names or prefixes to run; empty runs every case of the kind.
    pub selected: Vec<String>,
    /// Run at quick fidelity (a smoke run of the driver itself).
    pub quick: bool,
    /// Let benchmarks run peer programs.
    pub peers: bool,
    /// Thread counts for benchmarks.
    pub threads: Vec<usize>,
    /// Run no case; only re-render the table from the records already in `out` (e.g.
    /// after records from several runs were gathered in one directory).
    pub render_only: bool,
}

impl Options {
    /// Parses `--out DIR --table FILE --command STR [--quick] [--no-peers]
    /// [--threads 1,2] [--render-only] [CASE…]`.
    pub fn parse(kind: Kind, args: impl IntoIterator<Item = String>) -> Result<Options, String> {
        let sub = match kind {
            Kind::Verify => "verify",
            Kind::Bench => "bench",
        };
        let mut o = Options {
            out: PathBuf::from(format!("target/{sub}")),
            table: None,
            command: format!("cargo xtask {sub}"),
            selected: Vec::new(),
            quick: false,
            peers: true,
            threads: vec![1, 2],
            render_only: false,
        };
        let mut it = args.into_iter();
        while let Some(a) = it.next() {
            let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value"));
            match a.as_str() {
                "--out" => o.out = PathBuf::from(value("--out")?),
                "--table" => o.table = Some(PathBuf::from(value("--table")?)),
                "--command" => o.command = value("--command")?,
                "--quick" => o.quick = true,
                "--no-peers" => o.peers = false,
                "--render-only" => o.render_only = true,
                "--threads" => {
                    let v = value("--threads")?;
                    o.threads = v
                        .split(',')
                        .map(|t| match t.trim().parse::<usize>() {
                            Ok(n) if n > 0 => Ok(n),
                            _ => Err(format!("--threads: '{t}' is not a positive integer")),
                        })
                        .collect::<Result<_, _>>()?;
                }
                s if s.starts_with('-') => return Err(format!("unknown option '{s}'")),
                _ => o.selected.push(a),
            }
        }
        Ok(o)
    }
}

/// The cases of `kind` selected by exact names or by prefixes (`chung-ooi-` selects all
/// Chung & Ooi cases). An unknown name is an error that lists what exists.
pub fn select(kind: Kind, selected: &[String]) -> Result<Vec<Case>, String> {
    let all: Vec<Case> = registry::cases()
        .into_iter()
        .filter(|c| c.kind == kind)
        .collect();
    if selected.is_empty() {
        return Ok(all);
    }
    let mut chosen = Vec::new();
    for s in selected {
        let hits: Vec<Case> = all
            .iter()
            .filter(|c| c.name == s || c.name.starts_with(s.as_str()))
            .copied()
            .collect();
        if hits.is_empty() {
            let names: Vec<&str> = all.iter().map(|c| c.name).collect();
            return Err(format!("no case named '{s}'; known: {}", names.join(", ")));
        }
        for h in hits {
            if !chosen.iter().any(|c: &Case| c.name == h.name) {
                chosen.push(h);
            }
        }
    }
    Ok(chosen)
}

/// Runs the selected cases, writes their records, refreshes the table; returns the
/// process exit code (0 when every case ran and every check passed).
pub fn run(kind: Kind, opts: &Options) -> i32 {
    let cases = match select(kind, &opts.selected) {
        Ok(_) if opts.render_only => Vec::new(),
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    if let Err(e) = std::fs::create_dir_all(&opts.out) {
        eprintln!("error: cannot create {}: {e}", opts.out.display());
        return 1;
    }
    let ctx = Context {
        fidelity: if opts.quick {
            Fidelity::Quick
        } else {
            Fidelity::Full
        },
        threads: opts.threads.clone(),
        peers: opts.peers,
        scratch: opts.out.join("scratch"),
    };
    let mut failed = 0usize;
    for case in &cases {
        eprint!("{:<32} ", case.name);
        match case.record(&ctx) {
            Ok(rec) => {
                let bad: Vec<&str> = rec
                    .rows
                    .iter()
                    .filter(|r| !r.ok())
                    .map(|r| r.quantity.as_str())
                    .collect();
                eprintln!(
                    "{} ({} rows, {:.2} s){}",
                    if rec.pass { "ok" } else { "FAIL" },
                    rec.rows.len(),
                    rec.elapsed_s,
                    if bad.is_empty() {
                        String::new()
                    } else {
                        format!(": {}", bad.join(", "))
                    }
                );
                if !rec.pass {
                    failed += 1;
                }
                let path = opts.out.join(format!("{}.json", rec.case));
                if let Err(e) = write_atomic(&path, &to_json(&rec)) {
                    eprintln!("error: cannot write {}: {e}", path.display());
                    return 1;
                }
            }
            Err(e) => {
                eprintln!("ERROR: {e}");
                failed += 1;
            }
        }
    }
    if let Some(table) = &opts.table {
        let records = load_records(&opts.out);
        let mut md = render_table(kind, &records, &opts.command);
        // Cases of the existing table without a local record (run on another machine or
        // in another checkout) keep their section: a subset run refreshes its own cases.
        if let Ok(old) = std::fs::read_to_string(table) {
            md = merge_tables(&old, &md, kind);
        }
        if kind == Kind::Bench {
            md.push_str(&speed_accuracy_links(
                table.parent().unwrap_or(Path::new(".")),
            ));
        }
        if let Err(e) = write_atomic(table, &md) {
            eprintln!("error: cannot write {}: {e}", table.display());
            return 1;
        }
        eprintln!("refreshed {}", table.display());
    }
    if failed > 0 {
        eprintln!("{failed} of {} cases failed", cases.len());
        1
    } else {
        0
    }
}

/// The case sections (`## \`name\` …` up to the next `## `) of a rendered table, by
/// name, and the text before the first.
fn sections(md: &str) -> (String, Vec<(String, String)>) {
    let mut head = String::new();
    let mut out: Vec<(String, String)> = Vec::new();
    let mut in_case = false;
    for line in md.lines() {
        if let Some(rest) = line.strip_prefix("## `") {
            let name = rest.split('`').next().unwrap_or("").to_string();
            out.push((name, String::new()));
            in_case = true;
        } else if line.starts_with("## ") {
            // Another kind of section (the speed–accuracy links): not a case.
            in_case = false;
            continue;
        }
        if in_case {
            let last = out.last_mut().map(|s| &mut s.1);
            if let Some(text) = last {
                text.push_str(line);
                text.push('\n');
            }
        } else if out.is_empty() {
            head.push_str(line);
            head.push('\n');
        }
    }
    (head, out)
}

/// `fresh` (a rendered table of the local records) with the case sections of `old` that
/// `fresh` lacks, in name order; the pass count recomputed over all of them.
pub fn merge_tables(old: &str, fresh: &str, kind: Kind) -> String {
    let (head, new_cases) = sections(fresh);
    let (_, old_cases) = sections(old);
    let mut all: std::collections::BTreeMap<String, String> = old_cases.into_iter().collect();
    for (name, text) in new_cases {
        all.insert(name, text);
    }
    let mut md = String::new();
    for line in head.lines() {
        if kind == Kind::Verify && line.ends_with("cases pass.") {
            let failing = all
                .values()
                .filter(|t| t.lines().any(|l| l.trim_end().ends_with("| no |")))
                .count();
            let _ = writeln!(md, "{} of {} cases pass.", all.len() - failing, all.len());
        } else {
            md.push_str(line);
            md.push('\n');
        }
    }
    for text in all.values() {
        md.push_str(text);
    }
    md
}

/// A section linking the hand-refreshed speed–accuracy pages (`speed-accuracy-*.md`)
/// that sit beside the benchmark table, so the one page reaches every trade-off table.
fn speed_accuracy_links(docs: &Path) -> String {
    let mut pages: Vec<String> = std::fs::read_dir(docs)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| n.starts_with("speed-accuracy-") && n.ends_with(".md"))
        .collect();
    if pages.is_empty() {
        return String::new();
    }
    pages.sort();
    let mut md = String::from(
        "## Speed against accuracy\n\nEach page tabulates one crate's knobs (error against a converged reference beside the time), refreshed by hand from the benchmark record it names:\n\n",
    );
    for p in pages {
        let _ = writeln!(md, "- [{p}]({p})");
    }
    md
}

fn to_json(rec: &Record) -> String {
    // Serialising plain data with finite or non-finite f64s cannot fail for serde_json
    // except on non-finite numbers, which it writes as null.
    serde_json::to_string_pretty(rec).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}

/// Writes a file through a temporary sibling and a rename, so a reader never sees half.
pub fn write_atomic(path: &Path, contents: &str) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, contents)?;
    std::fs::rename(&tmp, path)
}

/// Every record in `dir` that parses, sorted by crate and case.
pub fn load_records(dir: &Path) -> Vec<Record> {
    let mut out: Vec<Record> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "json"))
        .filter_map(|e| std::fs::read_to_string(e.path()).ok())
        .filter_map(|s| serde_json::from_str::<Record>(&s).ok())
        .collect();
    out.sort_by(|a, b| (&a.krate, &a.case).cmp(&(&b.krate, &b.case)));
    out
}

/// A short description of this machine: CPU model, logical cores, memory.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_owned())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_owned());
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let mem_gib = proc_kib("/proc/meminfo", "MemTotal").unwrap_or(0.0) / 1024.0 / 1024.0;
    format!(
        "{cpu}, {cores} logical cores, {mem_gib:.0} GiB, {}",
        std::env::consts::OS
    )
}

/// Peak resident memory of this process so far, in bytes (Linux `VmHWM`; 0 elsewhere).
pub fn peak_rss_bytes() -> f64 {
    proc_kib("/proc/self/status", "VmHWM").unwrap_or(0.0) * 1024.0
}

/// Resident memory of this process now, in bytes (Linux `VmRSS`; 0 elsewhere).
pub fn rss_bytes() -> f64 {
    proc_kib("/proc/self/status", "VmRSS").unwrap_or(0.0) * 1024.0
}

/// The value of a `Key:   1234 kB` line of a Linux `/proc` file, in KiB.
fn proc_kib(file: &str, key: &str) -> Option<f64> {
    std::fs::read_to_string(file).ok().and_then(|s| {
        s.lines()
            .find(|l| l.starts_with(key))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|kb| kb.parse::<f64>().ok())
    })
}

/// The markdown page of all records: machine, command, date, then one table per case.
pub fn render_table(kind: Kind, records: &[Record], command: &str) -> String {
    let title = match kind {
        Kind::Verify => "Verification",
        Kind::Bench => "Benchmarks",
    };
    let mut md = String::new();
    let _ = writeln!(md, "# {title}\n");
    let _ = writeln!(
        md,
        "Rendered by `{command}` from the records in `target/{}/`; do not edit by hand. Each case gives the date of its own run.\n",
        match kind {
            Kind::Verify => "verify",
            Kind::Bench => "bench",
        }
    );
    let _ = writeln!(md, "- machine: {}", machine());
    let _ = writeln!(md, "- refreshed: {}\n", crate::clock::utc_now());
    if kind == Kind::Verify {
        let passed = records.iter().filter(|r| r.pass).count();
        let _ = writeln!(md, "{passed} of {} cases pass.\n", records.len());
    }
    for r in records {
        let _ = writeln!(md, "## `{}` ({})\n", r.case, r.krate);
        let _ = writeln!(
            md,
            "{} Ran {} in {:.3} s.\n",
            r.summary, r.date, r.elapsed_s
        );
        match kind {
            Kind::Verify => {
                let _ = writeln!(md, "| quantity | value | reference | check | unit | pass |");
                let _ = writeln!(md, "|---|---|---|---|---|---|");
            }
            Kind::Bench => {
                let _ = writeln!(md, "| quantity | value | unit | threads |");
                let _ = writeln!(md, "|---|---|---|---|");
            }
        }
        for row in &r.rows {
            match kind {
                Kind::Verify => {
                    let (reference, check) = describe(row.check.as_ref());
                    let _ = writeln!(
                        md,
                        "| {} | {} | {} | {} | {} | {} |",
                        row.quantity,
                        fmt_num(row.value),
                        reference,
                        check,
                        row.unit,
                        match row.pass {
                            Some(true) => "yes",
                            Some(false) => "**no**",
                            None => "",
                        }
                    );
                }
                Kind::Bench => {
                    let _ = writeln!(
                        md,
                        "| {} | {} | {} | {} |",
                        row.quantity,
                        fmt_num(row.value),
                        row.unit,
                        row.threads.map(|t| t.to_string()).unwrap_or_default()
                    );
                }
            }
        }
        md.push('\n');
    }
    md
}

fn describe(check: Option<&Check>) -> (String, String) {
    match check {
        None => (String::new(), String::new()),
        Some(Check::Relative {
            reference,
            tolerance,
        }) => (
            fmt_num(*reference),
            format!("rel ≤ {}", fmt_num(*tolerance)),
        ),
        Some(Check::Absolute {
            reference,
            tolerance,
        }) => (
            fmt_num(*reference),
            format!("abs ≤ {}", fmt_num(*tolerance)),
        ),
        Some(Check::Range { low, high }) => (
            String::new(),
            format!(
                "in [{}, {}]",
                low.map(fmt_num).unwrap_or_else(|| "−∞".into()),
                high.map(fmt_num).unwrap_or_else(|| "∞".into())
            ),
        ),
    }
}

/// Four significant digits, scientific outside [1e-3, 1e5).
pub fn fmt_num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1e-3 && x.abs() < 1e5 {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

/// Entry point shared by the `verify` and `bench` binaries.
pub fn main(kind: Kind) -> ! {
    let opts = match Options::parse(kind, std::env::args().skip(1)) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    std::process::exit(run(kind, &opts))
}

//! Parses command lines as `ihc` does, without running them: what a script that builds
//! `ihc` invocations can check first (`ihc::cli`).
//!
//! `cargo run -p ihc --example parse_args -- run scenes/paper.toml --case 2`
//! (without arguments it parses a few examples).

use clap::Parser;
use ihc::cli::{Cli, Command};

fn describe(args: &[String]) -> String {
    match Cli::try_parse_from(args) {
        Ok(cli) => match cli.command {
            Command::Run(a) => format!(
                "run: scene {:?}, out {}, case {:?}, resume {:?}, max cycles {:?}",
                a.scene,
                a.out.display(),
                a.case,
                a.resume,
                a.max_cycles
            ),
            Command::Pack(a) => format!(
                "pack: scene {:?}, out {}, json {}, check {}",
                a.scene,
                a.out.display(),
                a.json,
                a.check
            ),
            Command::Scene(a) => format!(
                "scene: print default {}, check {:?}",
                a.print_default, a.check
            ),
            Command::Calibrate(a) => format!(
                "calibrate: scene {:?}, rise {:?} K, speed {:?} m/s, json {}",
                a.scene, a.rise, a.speed, a.json
            ),
            Command::Mortar(a) => format!(
                "mortar: {} to {} °C by {} °C, out {}",
                a.from,
                a.to,
                a.step,
                a.out.display()
            ),
        },
        Err(e) => format!(
            "refused: {}",
            e.render().to_string().lines().next().unwrap_or("")
        ),
    }
}

fn main() {
    let given: Vec<String> = std::env::args().skip(1).collect();
    let lines: Vec<Vec<String>> = if given.is_empty() {
        [
            "run scenes/paper.toml --case 2 --out out-paper",
            "pack --print-default",
            "mortar --from 20 --to 140 --step 40",
            "calibrate --rise 30",
            "run --max-cycles ten",
        ]
        .iter()
        .map(|l| l.split(' ').map(String::from).collect())
        .collect()
    } else {
        vec![given]
    };
    for l in lines {
        let mut argv = vec!["ihc".to_string()];
        argv.extend(l.iter().cloned());
        println!("ihc {}\n  -> {}", l.join(" "), describe(&argv));
    }
}

//! `ihc`: the command line of the induction-heating-assisted compaction workspace.
//!
//! `ihc run [SCENE.toml] [--out DIR] [--case N] [--resume DIR]` runs the compaction
//! cases (default: the embedded reduced scene with the four cases of §4) and writes
//! everything to `DIR` ([`compaction`]); `ihc scene --print-default` prints the default
//! scene; `ihc scene --check FILE` validates a scene.
//!
//! `ihc pack [SCENE.toml] [--out DIR] [--json]` packs one specimen (default: the
//! embedded 15 × 15 × 8 cm slab of PA 0/16) and writes it with its VTK and a measured
//! summary ([`specimen_pack`]); `ihc pack --print-default` prints the default packing
//! scene, `ihc pack SCENE --check` validates one.
//!
//! `ihc calibrate [SCENE.toml] [--rise K] [--speed M_PER_S] [--json]` fixes the coil
//! current that gives a target surface rise ([`calibration`]).
//!
//! `ihc mortar [--from -10 --to 160 --step 10] [--out DIR]` tabulates the mortar laws of
//! Zhou et al. (2018) over temperature and writes `mortar.csv` and `mortar.png`. A bad
//! argument gets a one-line error and exit code 2; an I/O failure exit code 1.

mod calibration;
mod compaction;
mod compaction_plot;
mod findings;
mod mortar_report;
mod plot;
mod specimen_pack;

use clap::Parser;
use ihc::cli;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // clap's first line is the error itself; the usage lines follow
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: invalid arguments");
            eprintln!("{first} (see `ihc --help`)");
            return ExitCode::from(2);
        }
    };
    // The command runs on a worker of one thread pool (its size from
    // RAYON_NUM_THREADS, else one thread per core). A parallel loop started on a worker
    // runs in place; one started from outside the pool is queued to it and waited for,
    // a wake-up and a hand-back per loop, and a DEM cycle runs dozens of loops.
    let pool = match rayon::ThreadPoolBuilder::new().build() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot start the thread pool: {e}");
            return ExitCode::from(1);
        }
    };
    pool.install(|| match cli.command {
        cli::Command::Mortar(args) => mortar(&args),
        cli::Command::Run(args) => run(&args),
        cli::Command::Scene(args) => scene(&args),
        cli::Command::Pack(args) => pack(&args),
        cli::Command::Calibrate(args) => calibrate(&args),
    })
}

fn calibrate(args: &cli::CalibrateArgs) -> ExitCode {
    let scene = match &args.scene {
        None => coupling::Scene::default(),
        Some(p) => match std::fs::read_to_string(p)
            .map_err(|e| e.to_string())
            .and_then(|t| coupling::Scene::from_toml(&t).map_err(|e| e.to_string()))
        {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {}: {e}", p.display());
                return ExitCode::from(2);
            }
        },
    };
    let rows = match calibration::calibrate(&scene, args.rise, args.speed) {
        Ok(r) => r,
        Err(calibration::CalibrationFailure::Usage(msg)) => {
            eprintln!("error: {msg}");
            return ExitCode::from(2);
        }
        Err(calibration::CalibrationFailure::Solve(e)) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    if args.json {
        match serde_json::to_string_pretty(&rows) {
            Ok(t) => println!("{t}"),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        }
    } else {
        print!("{}", calibration::table(&rows));
    }
    ExitCode::SUCCESS
}

fn pack(args: &cli::PackArgs) -> ExitCode {
    if args.print_default {
        print!("{}", pavement_gen::PackScene::default().to_toml());
        return ExitCode::SUCCESS;
    }
    let request = specimen_pack::PackRequest {
        scene: args.scene.clone(),
        out: args.out.clone(),
        json: args.json,
        quiet: args.quiet,
    };
    let outcome = if args.check {
        specimen_pack::scene(&request).map(|s| {
            println!(
                "{}: valid, {} x {} x {} m, {}",
                args.scene
                    .as_deref()
                    .unwrap_or(std::path::Path::new("-"))
                    .display(),
                s.slab.length,
                s.slab.width,
                s.slab.thickness,
                if s.pebbles == 0 {
                    "spheres".to_string()
                } else {
                    format!("clumps of {} pebbles", s.pebbles)
                }
            );
        })
    } else {
        specimen_pack::run(&request).map(|_| ())
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(specimen_pack::PackFailure::Scene(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(specimen_pack::PackFailure::Run(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn run(args: &cli::RunArgs) -> ExitCode {
    let opts = compaction::RunOptions {
        scene: args.scene.clone(),
        out: args.out.clone(),
        case: args.case.clone(),
        resume: args.resume.clone(),
        max_cycles: args.max_cycles,
        quiet: args.quiet,
    };
    match compaction::run(&opts) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn scene(args: &cli::SceneArgs) -> ExitCode {
    if args.print_default {
        print!("{}", coupling::Scene::default().to_toml());
        return ExitCode::SUCCESS;
    }
    if let Some(p) = &args.check {
        let text = match std::fs::read_to_string(p) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("error: {}: {e}", p.display());
                return ExitCode::from(2);
            }
        };
        return match coupling::Scene::from_toml(&text) {
            Ok(s) => {
                println!("{}: valid, {} cases", p.display(), s.cases.len());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {}: {e}", p.display());
                ExitCode::from(2)
            }
        };
    }
    eprintln!("error: say --print-default or --check FILE (see `ihc scene --help`)");
    ExitCode::from(2)
}

fn mortar(args: &cli::MortarArgs) -> ExitCode {
    let params_text = match &args.params {
        None => None,
        Some(p) => match std::fs::read_to_string(p) {
            Ok(t) => Some(t),
            Err(e) => {
                eprintln!("error: cannot read --params {}: {e}", p.display());
                return ExitCode::from(2);
            }
        },
    };
    let built = mortar_report::law_from_toml(params_text.as_deref()).and_then(|law| {
        Ok((
            mortar_report::build(args, &law)?,
            mortar_report::build_dense(args, &law)?,
        ))
    });
    let (report, dense) = match built {
        Ok(r) => r,
        Err(mortar_report::UsageError(msg)) => {
            eprintln!("error: {msg}");
            return ExitCode::from(2);
        }
    };
    print!("{}", mortar_report::table(&report));
    if let Err(e) = std::fs::create_dir_all(&args.out) {
        eprintln!("error: cannot create --out {}: {e}", args.out.display());
        return ExitCode::from(1);
    }
    let csv_path = args.out.join("mortar.csv");
    if let Err(e) = std::fs::write(&csv_path, mortar_report::csv(&report)) {
        eprintln!("error: cannot write {}: {e}", csv_path.display());
        return ExitCode::from(1);
    }
    let png_path = args.out.join("mortar.png");
    if let Err(e) = plot::mortar_png(&dense, &png_path) {
        eprintln!("error: {e}");
        return ExitCode::from(1);
    }
    println!("wrote {} and {}", csv_path.display(), png_path.display());
    ExitCode::SUCCESS
}

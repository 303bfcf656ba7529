//! The `sightline` command: thin glue over the library. Every error prints its chain and exits
//! with code 2; nothing is written on error beyond whole files already finished.
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "sightline",
    version,
    about = "Line-of-sight smoke visibility from fire-CFD results"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render every selected frame of a scene: images, float arrays, frames.csv, plots, summary.
    Render {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar, no summary line.
        #[arg(long, short)]
        quiet: bool,
        /// Print the wall time of each stage, one line each (`frames: 0.123 s`).
        #[arg(long)]
        timings: bool,
        /// Replace the output folder even when it holds files sightline did not write.
        #[arg(long)]
        force: bool,
    },
    /// Describe a case: meshes, obstructions, vents, slices, SMOKE3D and Plot3D entries, times.
    Inspect {
        /// An FDS `.smv`, an OpenFOAM case folder, or a VTK file.
        path: PathBuf,
        /// Machine-readable JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// On SIGINT or SIGTERM: remove the unpublished staging folders (the output folder keeps its
/// previous run), say so in one line and exit with 128 + the signal number.
fn handle_signals() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            sightline_report::abandon_all();
            let name = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
            eprintln!("sightline: stopped by {name}; the output folder keeps its previous run");
            std::process::exit(128 + sig);
        }
    });
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    handle_signals();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            let mut source = e.source();
            while let Some(s) = source {
                eprintln!("  caused by: {s}");
                source = s.source();
            }
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Render {
            scene,
            threads,
            quiet,
            timings,
            force,
        } => {
            if let Some(n) = threads {
                rayon::ThreadPoolBuilder::new().num_threads(n.max(1)).build_global()?;
            }
            let plan = sightline::scene::plan_from_file(&scene)?;
            let summary = sightline::render_with(&plan, &sightline::RunOptions { quiet, force })?;
            for w in &summary.warnings {
                eprintln!("warning: {w}");
            }
            if !quiet {
                eprintln!(
                    "rendered {} frame(s) from {} into {}{}",
                    summary.frames,
                    summary.source,
                    summary.out_dir.display(),
                    if summary.table_reused {
                        " (ray table reused)"
                    } else {
                        ""
                    }
                );
            }
            if timings {
                let mut last = 0.0;
                for (stage, t) in &summary.stages {
                    eprintln!("{stage}: {:.3} s", t - last);
                    last = *t;
                }
                eprintln!("total: {last:.3} s");
            }
            Ok(())
        }
        Command::Inspect { path, json } => {
            let report = sightline_job::inspect(&path)?;
            if json {
                println!("{}", report.to_json());
            } else {
                print!("{report}");
            }
            Ok(())
        }
    }
}

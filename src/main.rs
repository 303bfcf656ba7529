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
        /// Print the wall time of each stage.
        #[arg(long)]
        timings: bool,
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

fn main() -> ExitCode {
    let cli = Cli::parse();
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
        } => {
            if let Some(n) = threads {
                rayon::ThreadPoolBuilder::new().num_threads(n.max(1)).build_global()?;
            }
            let plan = sightline::scene::plan_from_file(&scene)?;
            let summary = sightline::render(&plan, quiet)?;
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
                    eprintln!("{stage:>10}: {:8.3} s", t - last);
                    last = *t;
                }
                eprintln!("{:>10}: {last:8.3} s", "total");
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

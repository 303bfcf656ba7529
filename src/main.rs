//! The `sightline` command: thin glue over the library. Every error prints its chain and exits
//! with code 2; nothing is written on error beyond whole files already finished.
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicI32, Ordering};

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
        /// Memory budget of the run, e.g. `8G`, `512M` or bytes (default: half the physical
        /// memory). A ray table that would not fit is not kept: every frame is traced instead.
        #[arg(long, value_parser = parse_size)]
        memory_limit: Option<u64>,
        /// Do only shard I of N (`--shard 0/4`): the I-th of N equal, contiguous parts of the
        /// (frame × camera) work, written to `<output dir>.shard-I-of-N` beside the run folder
        /// and nothing else; `sightline merge` makes the run folder of all N.
        #[arg(long, value_parser = sightline_job::Shard::parse)]
        shard: Option<sightline_job::Shard>,
    },
    /// Merge the shard folders of a split run (`render --shard I/N`, all N of them) into the run
    /// folder OUT, equal to an unsplit run's but for `run.json`'s `merged_from`.
    Merge {
        /// The run folder to write.
        out: PathBuf,
        /// The shard folders (`<dir>.shard-I-of-N`), in any order.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// No summary line.
        #[arg(long, short)]
        quiet: bool,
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
    /// Walk through a case in the browser: a local server (127.0.0.1) shows the clear scene in
    /// 3-D with the exact line-of-sight smoke image over it. Its first line on stdout is the
    /// page's address, with the run's token.
    View {
        /// A scene file (TOML), or a case: FDS `.smv`, OpenFOAM case folder, VTK file.
        input: PathBuf,
        /// Port on 127.0.0.1 (0: any free port).
        #[arg(long, default_value_t = 0)]
        port: u16,
        /// Do not open the page in a browser.
        #[arg(long)]
        no_browser: bool,
    },
}

/// The signal that stopped the run, 0 while none has.
static STOPPED_BY: AtomicI32 = AtomicI32::new(0);

/// On SIGINT or SIGTERM: remove the unpublished staging folders (an output folder keeps its
/// previous run), say `what_is_left` in one line and exit with 128 + the signal number.
fn handle_signals(what_is_left: &'static str) {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            STOPPED_BY.store(sig, Ordering::SeqCst);
            sightline_report::abandon_all();
            let name = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
            eprintln!("sightline: stopped by {name}; {what_is_left}");
            std::process::exit(128 + sig);
        }
    });
}

/// A size in bytes: a number with an optional K, M, G or T suffix (powers of 1024).
fn parse_size(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let (digits, unit) = match t.char_indices().find(|(_, c)| c.is_ascii_alphabetic()) {
        Some((i, _)) => t.split_at(i),
        None => (t, ""),
    };
    let shift = match unit.to_ascii_uppercase().trim_end_matches(['B', 'I']) {
        "" => 0,
        "K" => 10,
        "M" => 20,
        "G" => 30,
        "T" => 40,
        _ => return Err(format!("unknown unit in '{text}'; use K, M, G or T")),
    };
    let value: f64 = digits
        .trim()
        .parse()
        .map_err(|_| format!("'{text}' is not a size such as 8G or 512M"))?;
    if !(value.is_finite() && value > 0.0) {
        return Err(format!("'{text}' must be a positive size"));
    }
    Ok((value * (1u64 << shift) as f64) as u64)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    handle_signals(match cli.command {
        Command::View { .. } => "the viewer has stopped",
        _ => "the output folder keeps its previous run",
    });
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(_) if STOPPED_BY.load(Ordering::SeqCst) != 0 => {
            // The run failed because a signal removed its staging folder: the signal thread
            // says so and exits with 128 + the signal.
            loop {
                std::thread::park();
            }
        }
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
            memory_limit,
            shard,
        } => {
            if let Some(n) = threads {
                rayon::ThreadPoolBuilder::new().num_threads(n.max(1)).build_global()?;
            }
            let mut plan = sightline::scene::plan_from_file(&scene)?;
            plan.memory_limit_bytes = memory_limit.or(plan.memory_limit_bytes);
            if let Some(shard) = shard {
                let s = sightline::render_shard(&plan, shard, &sightline::RunOptions { quiet, force })?;
                for w in &s.warnings {
                    eprintln!("warning: {w}");
                }
                if !quiet {
                    eprintln!(
                        "rendered shard {} (units {}..{} of {}) into {}",
                        s.shard,
                        s.units.start,
                        s.units.end,
                        s.total,
                        s.dir.display()
                    );
                }
                return Ok(());
            }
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
                if let Some(mb) = peak_memory_mb() {
                    eprintln!("peak memory: {mb:.0} MB");
                }
            }
            Ok(())
        }
        Command::Merge {
            out,
            shards,
            threads,
            quiet,
            force,
        } => {
            if let Some(n) = threads {
                rayon::ThreadPoolBuilder::new().num_threads(n.max(1)).build_global()?;
            }
            let s = sightline::merge(&out, &shards, &sightline::RunOptions { quiet, force })?;
            if !quiet {
                eprintln!("merged {} shard(s) into {}", s.shards, s.out_dir.display());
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
        Command::View {
            input,
            port,
            no_browser,
        } => {
            sightline::view::run(&sightline::view::ViewOptions {
                input,
                port,
                open_browser: !no_browser,
            })?;
            Ok(())
        }
    }
}

/// The process's peak resident memory (MB, 10^6 bytes), where the system reports it (Linux's
/// `VmHWM`).
fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0 / 1e6)
}

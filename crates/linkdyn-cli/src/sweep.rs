//! `linkdyn sweep` and `linkdyn sweep merge`: the command-line layer over
//! [`linkdyn_sweep`].

use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use linkdyn_sweep::{parse_sampling, parse_shard, parse_vary, plan, Sampling, Sweep};
use std::path::PathBuf;

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub merge: Option<SweepCommand>,
    /// Scenario file (TOML); its keys override the baseline.
    pub scenario: Option<PathBuf>,
    /// Override one key for every run: KEY=VALUE with a TOML value.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// A varied key: KEY=[v1, v2, …] (a TOML array), KEY=START:STOP:COUNT or
    /// KEY=START:STOP:COUNTlog. Several make a full grid, the last varying fastest.
    #[arg(long = "vary", value_name = "KEY=VALUES")]
    pub varies: Vec<String>,
    /// Draw N points instead of the grid: random:N (uniform) or lhs:N (Latin hypercube).
    #[arg(long, value_name = "random:N|lhs:N")]
    pub sample: Option<String>,
    /// Seed of --sample.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder: sweep.csv, sweep.parquet, rows/ (and runs/ with --keep-series).
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Run the K-th of N deterministic slices (runs with index ≡ K−1 mod N), e.g. from a
    /// batch array job; `linkdyn sweep merge` joins the slices.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Also write each run's time series as runs/<run>.parquet.
    #[arg(long)]
    pub keep_series: bool,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Subcommand)]
pub enum SweepCommand {
    /// Join the folders of a sweep's shards into one table, identical to the unsharded
    /// sweep's.
    Merge {
        /// The shards' output folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder of the merged table.
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
    },
}

pub fn sweep(args: SweepArgs) -> Result<(), Box<dyn std::error::Error>> {
    if let Some(SweepCommand::Merge { dirs, out }) = args.merge {
        let o = linkdyn_sweep::merge(&dirs, &out)?;
        println!(
            "merged {} runs ({} failed) from {} folders into {}",
            o.runs,
            o.failed,
            dirs.len(),
            out.display()
        );
        return Ok(());
    }
    let varies = args
        .varies
        .iter()
        .map(|v| parse_vary(v))
        .collect::<Result<Vec<_>, _>>()?;
    let sampling = match &args.sample {
        Some(s) => parse_sampling(s)?,
        None => Sampling::Grid,
    };
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    let (scenario_text, scenario_origin) = match &args.scenario {
        Some(path) => (
            std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?,
            path.display().to_string(),
        ),
        None => (String::new(), String::new()),
    };
    // The shared part of every run must be valid before anything runs.
    linkdyn_io::parse_scenario(&scenario_text, &scenario_origin, &args.sets)?;
    let sweep = Sweep {
        scenario_text,
        scenario_origin,
        sets: args.sets,
        plan: plan(&varies, sampling, args.seed)?,
        out: args.out,
        shard,
        keep_series: args.keep_series,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.map_or(0, usize::from))
        .build()?;
    let target = if args.quiet {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let bar = ProgressBar::with_draw_target(Some(0), target);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs, eta {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let start = std::time::Instant::now();
    let outcome = pool.install(|| {
        linkdyn_sweep::run_sweep(&sweep, &|done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        })
    });
    bar.finish_and_clear();
    let o = outcome?;
    if !args.quiet {
        println!(
            "{} runs ({} reused, {} failed) in {:.2} s on {} threads",
            o.runs,
            o.reused,
            o.failed,
            start.elapsed().as_secs_f64(),
            pool.current_num_threads()
        );
        for f in &o.files {
            println!("  wrote {}", f.display());
        }
    }
    Ok(())
}

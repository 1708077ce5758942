//! `linkdyn sweep` and `linkdyn sweep merge`: the command-line layer over
//! [`linkdyn_sweep`].

use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use linkdyn_sweep::{parse_shard, parse_vary, plan, Sampling, Sweep};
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
    /// Draw a heat map of STAT over the grid of the keys X and Y (e.g.
    /// joint.clearance,drive.speed,current.max), as map_<STAT>.png and .svg.
    #[arg(long, value_name = "X,Y,STAT")]
    pub plot: Option<String>,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

/// `linkdyn bifurcation`: a sweep of one key whose figure is the bifurcation diagram.
#[derive(Args)]
pub struct BifurcationArgs {
    /// Scenario file (TOML); its keys override the baseline.
    pub scenario: Option<PathBuf>,
    /// Override one key for every run: KEY=VALUE with a TOML value.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// The varied key: KEY=START:STOP:COUNT (or COUNTlog, or a TOML array).
    #[arg(long = "vary", value_name = "KEY=VALUES", required = true)]
    pub vary: String,
    /// The section quantity on the diagram: an output column or eccentricity (|e|/c);
    /// by default eccentricity with the contact joint, the current otherwise.
    #[arg(long)]
    pub observe: Option<String>,
    /// Revolutions of each run (the first half is the transient, analysis.discard_cycles).
    #[arg(long, default_value_t = 150.0)]
    pub cycles: f64,
    /// Output folder: bifurcation.png/.svg, bifurcation.csv and the sweep's tables.
    #[arg(long, default_value = "out/bifurcation")]
    pub out: PathBuf,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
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
        /// Write the table of the rows present even when shards or runs are missing (it
        /// names them).
        #[arg(long)]
        partial: bool,
    },
}

fn read_scenario(path: &Option<PathBuf>) -> Result<(String, String), Box<dyn std::error::Error>> {
    Ok(match path {
        Some(path) => (
            std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?,
            path.display().to_string(),
        ),
        None => (String::new(), String::new()),
    })
}

/// Run `sweep` on `jobs` threads with a progress bar; print the outcome unless quiet.
fn execute(
    sweep: &Sweep,
    jobs: Option<u16>,
    quiet: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let threads = crate::worker_threads(jobs, linkdyn_sweep::shard_runs(sweep), "runs");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let target = if quiet {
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
        linkdyn_sweep::run_sweep(sweep, &|done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        })
    });
    bar.finish_and_clear();
    let o = outcome?;
    if !quiet {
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
        if o.removed > 0 {
            println!(
                "  removed {} rows of an earlier plan from {}",
                o.removed,
                sweep.out.display()
            );
        }
    }
    Ok(())
}

/// A varied key that is not a scenario key, or a value of the wrong type, fails every
/// run the same way: refuse the sweep before it starts (a value that fails the model's
/// validation is a run's error row instead).
fn check_first_run(sweep: &Sweep) -> Result<(), Box<dyn std::error::Error>> {
    linkdyn_sweep::resolve(sweep, 0)?;
    Ok(())
}

pub fn sweep(args: SweepArgs) -> Result<(), Box<dyn std::error::Error>> {
    if let Some(SweepCommand::Merge { dirs, out, partial }) = args.merge {
        let o = linkdyn_sweep::merge(&dirs, &out, partial)?;
        println!(
            "merged {} runs ({} failed) from {} folders into {}",
            o.runs,
            o.failed,
            dirs.len(),
            out.display()
        );
        if !o.missing.is_empty() {
            eprintln!(
                "warning: a partial table: {} runs of the sweep are missing (runs {})",
                o.missing.len(),
                linkdyn_sweep::list_runs(&o.missing)
            );
        }
        if o.removed > 0 {
            println!(
                "  removed {} rows of another plan from {}",
                o.removed,
                out.display()
            );
        }
        return Ok(());
    }
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    let plot = args
        .plot
        .as_deref()
        .map(
            |p| match p.split(',').map(str::trim).collect::<Vec<_>>().as_slice() {
                [x, y, stat] => Ok((x.to_string(), y.to_string(), stat.to_string())),
                _ => Err(format!(
                    "--plot {p}: expected X,Y,STAT (two varied keys and a column)"
                )),
            },
        )
        .transpose()?;
    let (scenario_text, scenario_origin) = read_scenario(&args.scenario)?;
    let sweep = Sweep {
        out: args.out,
        shard,
        keep_series: args.keep_series,
        ..Sweep::build(
            scenario_text,
            scenario_origin,
            args.sets,
            &args.varies,
            args.sample.as_deref(),
            args.seed,
        )?
    };
    execute(&sweep, args.jobs, args.quiet)?;
    if let Some((x, y, stat)) = plot {
        let table = linkdyn_io::read_table_parquet(&sweep.out.join("sweep.parquet"))?;
        let safe: String = stat
            .chars()
            .map(|c| if c.is_alphanumeric() { c } else { '_' })
            .collect();
        let files = linkdyn_sweep::figures::response_map(
            &table,
            &x,
            &y,
            &stat,
            &sweep.out.join(format!("map_{safe}")),
        )?;
        if !args.quiet {
            for f in files {
                println!("  wrote {}", f.display());
            }
        }
    }
    Ok(())
}

pub fn bifurcation(args: BifurcationArgs) -> Result<(), Box<dyn std::error::Error>> {
    let vary = parse_vary(&args.vary)?;
    if !vary.values.all_numbers() {
        return Err(format!(
            "--vary {}: a bifurcation diagram needs numbers (a range START:STOP:COUNT or an array of numbers)",
            args.vary.chars().take(200).collect::<String>()
        )
        .into());
    }
    let (scenario_text, scenario_origin) = read_scenario(&args.scenario)?;
    let mut sets = args.sets;
    sets.push(format!("simulation.cycles={}", args.cycles));
    let base = linkdyn_io::parse_scenario(&scenario_text, &scenario_origin, &sets)?;
    if let Some(duration) = base.simulation.duration {
        return Err(format!(
            "simulation.duration = {duration} s would override --cycles {} (a duration wins over revolutions): remove simulation.duration, and give the length as --cycles",
            args.cycles
        )
        .into());
    }
    let observe = args
        .observe
        .unwrap_or_else(|| linkdyn_sweep::default_observable(&base).to_string());
    linkdyn_sweep::check_observable(&observe, &base)?;
    let key = vary.key.clone();
    let sweep = Sweep {
        scenario_text,
        scenario_origin,
        sets,
        plan: plan(&[vary], Sampling::Grid, 0)?,
        out: args.out,
        shard: None,
        keep_series: false,
        observe: Some(observe.clone()),
    };
    check_first_run(&sweep)?;
    execute(&sweep, args.jobs, args.quiet)?;
    let mut rows = Vec::new();
    for i in 0..sweep.plan.points.len() {
        let text = std::fs::read_to_string(linkdyn_sweep::row::row_path(&sweep.out, i))?;
        rows.push(serde_json::from_str::<linkdyn_sweep::row::Row>(&text)?);
    }
    let files =
        linkdyn_sweep::figures::bifurcation(&rows, &key, &observe, &sweep.out.join("bifurcation"))?;
    let csv = sweep.out.join("bifurcation.csv");
    linkdyn_sweep::write_section_table(&csv, &rows, &key, &observe)?;
    if !args.quiet {
        for f in files.iter().chain([&csv]) {
            println!("  wrote {}", f.display());
        }
    }
    Ok(())
}

//! The command-line interface (`../shared/CONTRACT.md`): parsing, parameter resolution, and
//! JSON output. Every command returns a JSON object; `--json` prints it, otherwise a short
//! human summary is printed.

mod commands;
pub use commands::observe_progress;
mod shards;

use crate::error::{Error, Result};
use crate::params::{Inputs, Overrides, Params};
use clap::{Args, Parser, Subcommand};
use serde_json::Value;

/// rollerscrew: dynamic stiffness analyser for planetary roller screws.
#[derive(Debug, Parser)]
#[command(name = "rollerscrew", version, about, allow_negative_numbers = true)]
pub struct Cli {
    #[command(flatten)]
    common: Common,
    #[command(subcommand)]
    command: Command,
}

/// Flags shared by every command.
#[derive(Debug, Args)]
pub struct Common {
    /// TOML config overriding the embedded default.
    #[arg(long, global = true)]
    config: Option<std::path::PathBuf>,
    /// Unilateral clearance per flank (m; suffix m, mm, um).
    #[arg(long, global = true, allow_hyphen_values = true)]
    clearance: Option<String>,
    /// Internal preload force (N; suffix N, kN); replaces the clearance.
    #[arg(long, global = true, allow_hyphen_values = true)]
    preload: Option<String>,
    /// Machining-error standard deviation (m, or IT5 ... IT9).
    #[arg(long, global = true, allow_hyphen_values = true)]
    sd: Option<String>,
    /// Seed of the machining-error generator.
    #[arg(long, global = true, allow_hyphen_values = true)]
    seed: Option<String>,
    /// Slide-roll ratio at the screw-roller contact.
    #[arg(long = "slide-roll", global = true, allow_hyphen_values = true)]
    slide_roll: Option<String>,
    /// Print one JSON object on stdout.
    #[arg(long, global = true)]
    json: bool,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print the resolved parameter set.
    Params,
    /// Kinematic velocities for a screw speed.
    Kinematics {
        /// Screw speed (rad/s).
        #[arg(allow_hyphen_values = true, long, default_value = "62.8")]
        omega: String,
    },
    /// Step (or ramp) of screw speed under an axial load.
    Step {
        /// Screw speed (rad/s).
        #[arg(long, allow_hyphen_values = true)]
        omega: String,
        /// Axial load (N; suffix N, kN).
        #[arg(long, allow_hyphen_values = true)]
        load: String,
        /// Simulated time (s); default: the ramp plus 20 ringing decay times of the operating
        /// point (docs/model.md, run lengths).
        #[arg(allow_hyphen_values = true, long = "t-end")]
        t_end: Option<String>,
        /// Speed ramp duration (s).
        #[arg(allow_hyphen_values = true, long, default_value = "0")]
        ramp: String,
    },
    /// Friction force after a step of screw speed.
    Friction {
        /// Screw speed (rad/s).
        #[arg(long, allow_hyphen_values = true)]
        omega: String,
        /// Axial load (N; suffix N, kN).
        #[arg(long, allow_hyphen_values = true)]
        load: String,
        /// Simulated time (s); default 4 response times (the longer of the bristle law and the
        /// mechanical ringing).
        #[arg(allow_hyphen_values = true, long = "t-end")]
        t_end: Option<String>,
    },
    /// Dynamic stiffness under harmonic axial force, screw held.
    Stiffness {
        /// Frequencies (Hz), comma-separated.
        #[arg(long, allow_hyphen_values = true)]
        freqs: String,
        /// Force amplitude F0 (N; suffix N, kN).
        #[arg(long, allow_hyphen_values = true)]
        amplitude: String,
        /// Mean axial force (N; suffix N, kN).
        #[arg(allow_hyphen_values = true, long = "mean-load", default_value = "0")]
        mean_load: String,
        /// Cycle limit per frequency; default: 14 ringing decay times of the held screw at
        /// each frequency, plus 12 cycles.
        #[arg(allow_hyphen_values = true, long = "max-cycles")]
        max_cycles: Option<String>,
        /// Compute only shard I of N (0-based, I < N) and print its part (docs/cluster.md).
        #[arg(long, allow_hyphen_values = true)]
        shard: Option<String>,
        /// Write the shard's part to this file (a temporary file renamed into place).
        #[arg(long)]
        part: Option<std::path::PathBuf>,
        /// Run the frequencies in ascending (`up`) or descending (`down`) order, each point
        /// from the previous point's final state (hysteresis across coexisting solutions).
        #[arg(long)]
        sweep: Option<String>,
    },
    /// Nonlinear frequency response by harmonic balance: a branch traced over a frequency
    /// range with folds and Floquet stability, screw held (docs/hb.md).
    Frf {
        /// The branch's range LO:HI (Hz).
        #[arg(long, allow_hyphen_values = true)]
        freqs: String,
        /// Force amplitude F0 (N; suffix N, kN).
        #[arg(long, allow_hyphen_values = true)]
        amplitude: String,
        /// Mean axial force (N; suffix N, kN).
        #[arg(allow_hyphen_values = true, long = "mean-load", default_value = "0")]
        mean_load: String,
        /// Harmonic count H (1 to 32); default: chosen by convergence.
        #[arg(long, allow_hyphen_values = true)]
        harmonics: Option<String>,
        /// Frequencies (Hz, comma-separated) at which every solution on the branch is reported.
        #[arg(long, allow_hyphen_values = true)]
        at: Option<String>,
        /// Skip the Floquet multipliers (for timing; `stable` and
        /// `max_multiplier` are then null).
        #[arg(long = "no-stability")]
        no_stability: bool,
    },
    /// Linearise around the static equilibrium under a mean load: modes and static stiffness.
    Linearise {
        /// Mean axial force (N; suffix N, kN).
        #[arg(allow_hyphen_values = true, long = "mean-load")]
        mean_load: String,
        /// Steady screw speed of the operating point (rad/s); 0 holds the screw.
        #[arg(allow_hyphen_values = true, long, default_value = "0")]
        omega: String,
    },
    /// Linear against nonlinear dynamic stiffness on the same frequencies.
    Compare {
        /// Frequencies (Hz), comma-separated.
        #[arg(long, allow_hyphen_values = true)]
        freqs: String,
        /// Force amplitude F0 (N; suffix N, kN).
        #[arg(long, allow_hyphen_values = true)]
        amplitude: String,
        /// Mean axial force (N; suffix N, kN).
        #[arg(allow_hyphen_values = true, long = "mean-load")]
        mean_load: String,
    },
    /// Design-review report: index.html, SVG figures, CSV data and summary.json.
    Report {
        /// Output directory (replaced whole at the end of the run); default `reports`, or
        /// `reports/compare` with `--compare`.
        #[arg(long)]
        out: Option<std::path::PathBuf>,
        /// Two designs side by side instead of the report of one: configs A and B (TOML), each
        /// at its own operating point, on common axes (one page, CSVs, figures); the override
        /// flags apply to both.
        #[arg(long, num_args = 2, value_names = ["A", "B"])]
        compare: Option<Vec<std::path::PathBuf>>,
        /// Compute every study even when the result cache holds a report of the same inputs and
        /// program (src/report/cache.rs), and store nothing there.
        #[arg(long)]
        no_cache: bool,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Across a clearance, trace the continuation branch of periodic orbits (shooting, with
        /// folds and stability) from the lowest shot study frequency (at or above a tenth of the
        /// lowest ringing mode) up, instead of solving the orbits at the study frequencies alone:
        /// the default's report takes about 165 s instead of 30 (docs/hb.md, "Report").
        #[arg(long)]
        frf_branches: bool,
    },
    /// Machining-error study: delta_emax / delta_max over Monte Carlo draws.
    Errors {
        /// Axial load (N; suffix N, kN).
        #[arg(long, allow_hyphen_values = true)]
        load: String,
        /// Monte Carlo draws.
        #[arg(allow_hyphen_values = true, long, default_value = "200")]
        samples: String,
        /// Compute only shard I of N (0-based, I < N) and print its part (docs/cluster.md).
        #[arg(long, allow_hyphen_values = true)]
        shard: Option<String>,
        /// Write the shard's part to this file (a temporary file renamed into place).
        #[arg(long)]
        part: Option<std::path::PathBuf>,
    },
    /// Monte Carlo of the design metrics over machining-error draws (docs/robust.md).
    Robust {
        /// Monte Carlo draws M (at least 100: p05 and p95 are quantile claims).
        #[arg(allow_hyphen_values = true, long, default_value = "200")]
        samples: String,
        /// Write one CSV row per draw to this file.
        #[arg(long)]
        out: Option<std::path::PathBuf>,
        /// Compute only shard I of N (0-based, I < N) and print its part (docs/cluster.md).
        #[arg(long, allow_hyphen_values = true)]
        shard: Option<String>,
        /// Write the shard's part to this file (a temporary file renamed into place).
        #[arg(long)]
        part: Option<std::path::PathBuf>,
    },
    /// Recombine the parts of a sharded run into the unsharded run's output.
    Merge {
        /// The part files, in any order.
        #[arg(required = true)]
        parts: Vec<std::path::PathBuf>,
    },
    /// Write an FMI 2.0 co-simulation FMU of the nonlinear model (docs/fmu.md).
    Fmu {
        /// The FMU file to write (whole or not at all).
        #[arg(long)]
        out: std::path::PathBuf,
        /// The model's shared library to pack; default: beside this executable.
        #[arg(long)]
        library: Option<std::path::PathBuf>,
    },
    /// Thread-resolved load distribution of the thread network at one axial load.
    Loads {
        /// Axial load (N; suffix N, kN).
        #[arg(long, allow_hyphen_values = true)]
        load: String,
        /// Load-deflection curve LO:HI:N (N; N loads evenly spaced, LO and HI included): the
        /// deflection from the unloaded assembly, stiffness and lift-off at each (`curve`).
        #[arg(long, allow_hyphen_values = true)]
        curve: Option<String>,
    },
    /// Ratings and checks a design review signs: life under a duty cycle, load ratings, peak
    /// contact pressure, static safety, buckling, critical speed and efficiency.
    Ratings {
        /// Axial load (N; suffix N, kN): a duty cycle of one step (with --speed).
        #[arg(long, allow_hyphen_values = true)]
        load: Option<String>,
        /// Duty cycle: a TOML file of [[step]] tables with load_n, share, speed_rpm.
        #[arg(long)]
        duty: Option<std::path::PathBuf>,
        /// Screw speed (rpm) of the one-step duty; [design_limits] speed when absent.
        #[arg(long, allow_hyphen_values = true)]
        speed: Option<String>,
    },
    /// Stiffest clearance or preload under the config's [design_limits] (Clarabel), verified on
    /// the nonlinear model.
    Optimise {
        /// Skip the nonlinear verification (verified_stiffness is then null).
        #[arg(long = "no-verify")]
        no_verify: bool,
        /// Chance-constrained optimum over machining-error draws (docs/robust.md).
        #[arg(long)]
        robust: bool,
        /// Quantile q of the band stiffness maximised, in (0, 0.5] (with --robust).
        #[arg(allow_hyphen_values = true, long)]
        quantile: Option<String>,
        /// Monte Carlo draws M of the robust optimiser (at least 100).
        #[arg(allow_hyphen_values = true, long)]
        samples: Option<String>,
        /// Target q-quantile stiffness (N/m): the coarsest grade IT5-IT9 meeting it.
        #[arg(allow_hyphen_values = true, long = "target-stiffness")]
        target_stiffness: Option<String>,
    },
}

/// Resolves the parameter set from `--config` and the override flags.
fn resolve(common: &Common) -> Result<Params> {
    resolve_config(common.config.as_deref(), common)
}

/// Resolves the parameter set from the config at `config` and the override flags of `common`.
fn resolve_config(config: Option<&std::path::Path>, common: &Common) -> Result<Params> {
    let inputs = match config {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| Error::bad("--config", format!("{}: {e}", path.display())))?;
            Inputs::from_toml(&text)?
        }
        None => Inputs::default(),
    };
    resolve_inputs(inputs, common)
}

/// Resolves `inputs` with the override flags of `common` applied.
fn resolve_inputs(mut inputs: Inputs, common: &Common) -> Result<Params> {
    let o = Overrides {
        clearance: opt(&common.clearance, "--clearance", crate::units::parse_length)?,
        preload: opt(&common.preload, "--preload", crate::units::parse_force)?,
        sd: opt(&common.sd, "--sd", crate::params::parse_error_sd)?,
        seed: common
            .seed
            .as_deref()
            .map(|s| {
                s.trim().parse::<u64>().map_err(|_| {
                    Error::bad("--seed", format!("`{s}` is not a non-negative integer"))
                })
            })
            .transpose()?,
        slide_roll: opt(
            &common.slide_roll,
            "--slide-roll",
            crate::units::parse_plain,
        )?,
    };
    inputs.apply(&o)?;
    Params::resolve(inputs)
}

fn opt(
    v: &Option<String>,
    field: &str,
    parse: fn(&str, &str) -> Result<f64>,
) -> Result<Option<f64>> {
    v.as_deref().map(|s| parse(field, s)).transpose()
}

/// Parses a positive plain number flag.
fn positive(field: &str, s: &str) -> Result<f64> {
    let v = crate::units::parse_plain(field, s)?;
    if v <= 0.0 {
        return Err(Error::bad(field, format!("{v} must be positive")));
    }
    Ok(v)
}

/// Parses `--freqs`: a non-empty list of positive frequencies (Hz).
/// A log range is written `LO:HI:N` (Hz, Hz, count).
fn frequencies(s: &str) -> Result<Vec<f64>> {
    let freqs = if s.contains(':') {
        let parts: Vec<&str> = s.split(':').collect();
        if parts.len() != 3 {
            return Err(Error::bad("--freqs", "a log range is LO:HI:N"));
        }
        let lo = crate::units::parse_plain("--freqs", parts[0])?;
        let hi = crate::units::parse_plain("--freqs", parts[1])?;
        let n = count("--freqs", parts[2])?;
        if !(lo > 0.0 && hi > lo) {
            return Err(Error::bad("--freqs", "a log range needs 0 < LO < HI"));
        }
        crate::experiments::stiffness::log_range(lo, hi, n)
    } else {
        crate::units::parse_list("--freqs", s)?
    };
    if let Some(f) = freqs.iter().find(|f| !(0.1..=1e5).contains(*f)) {
        return Err(Error::bad(
            "--freqs",
            format!("{} Hz must lie in [0.1, 1e5]", crate::params::fmt_num(*f)),
        ));
    }
    Ok(freqs)
}

/// Parses the `--freqs LO:HI` of `frf`: a branch's range (Hz) in [0.1, 1e5]; the grid form
/// `LO:HI:N` and lists are refused.
fn frequency_range(s: &str) -> Result<(f64, f64)> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 2 {
        return Err(Error::bad(
            "--freqs",
            format!("`{s}`: frf takes the branch's range LO:HI (Hz), not a list or a grid LO:HI:N"),
        ));
    }
    let lo = crate::units::parse_plain("--freqs", parts[0])?;
    let hi = crate::units::parse_plain("--freqs", parts[1])?;
    if !(lo > 0.0 && hi > lo) {
        return Err(Error::bad(
            "--freqs",
            format!("`{s}`: the range LO:HI needs 0 < LO < HI"),
        ));
    }
    if !(0.1..=1e5).contains(&lo) || !(0.1..=1e5).contains(&hi) {
        return Err(Error::bad(
            "--freqs",
            format!("`{s}` must lie in [0.1, 1e5] Hz"),
        ));
    }
    Ok((lo, hi))
}

/// Largest force a flag accepts (N): far above any roller screw's rating.
pub const MAX_FORCE_N: f64 = 1e7;
/// Largest screw speed a flag accepts (rad/s): about 100 000 rpm.
pub const MAX_SPEED_RAD_S: f64 = 1e4;
/// Longest simulated time a flag accepts (s).
pub const MAX_T_END_S: f64 = 100.0;

/// A force flag (N, suffix N or kN) within +-MAX_FORCE_N.
fn force_flag(field: &str, s: &str) -> Result<f64> {
    let v = crate::units::parse_force(field, s)?;
    if v.abs() > MAX_FORCE_N {
        return Err(Error::bad(
            field,
            format!(
                "{} N is beyond +-{MAX_FORCE_N:e} N",
                crate::params::fmt_num(v)
            ),
        ));
    }
    Ok(v)
}

/// The `--amplitude` flag: a positive force (N) within MAX_FORCE_N.
fn amplitude_flag(s: &str) -> Result<f64> {
    let amp = force_flag("--amplitude", s)?;
    if amp <= 0.0 {
        return Err(Error::bad(
            "--amplitude",
            format!("{amp} N must be positive"),
        ));
    }
    Ok(amp)
}

/// The `--omega` flag (rad/s) within +-MAX_SPEED_RAD_S.
fn speed_flag(s: &str) -> Result<f64> {
    let v = crate::units::parse_plain("--omega", s)?;
    if v.abs() > MAX_SPEED_RAD_S {
        return Err(Error::bad(
            "--omega",
            format!(
                "{} rad/s is beyond +-{MAX_SPEED_RAD_S:e} rad/s",
                crate::params::fmt_num(v)
            ),
        ));
    }
    Ok(v)
}

/// The `--t-end` flag (s), positive and at most MAX_T_END_S.
fn duration_flag(s: &str) -> Result<f64> {
    let v = positive("--t-end", s)?;
    if v > MAX_T_END_S {
        return Err(Error::bad(
            "--t-end",
            format!("{v} s is longer than {MAX_T_END_S} s"),
        ));
    }
    Ok(v)
}

/// Parses a positive integer flag.
fn count(field: &str, s: &str) -> Result<usize> {
    match s.trim().parse::<usize>() {
        Ok(n) if n > 0 && n <= 1_000_000 => Ok(n),
        _ => Err(Error::bad(
            field,
            format!("`{s}` must be an integer in 1..=1000000"),
        )),
    }
}

/// Runs the command line `args`; returns the process exit status.
pub fn main_with(args: impl IntoIterator<Item = std::ffi::OsString>) -> i32 {
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                print!("{e}");
                return 0;
            }
            eprintln!("rollerscrew: {}", clap_line(&e));
            return 2;
        }
    };
    match run(&cli) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("rollerscrew: {}", e.to_string().replace('\n', " "));
            2
        }
    }
}

fn run(cli: &Cli) -> Result<()> {
    let text = output(cli, None)?;
    // A closed pipe (`| head`) ends the output quietly; it is not an error of the run.
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    let _ = writeln!(stdout, "{text}").and_then(|_| stdout.flush());
    Ok(())
}

/// What the command `cli` prints: its JSON object with `--json`, else its summary line. The
/// parameters come from `config_text` when given (a config's text, in place of the file of
/// `--config`), else as `--config` and the override flags say.
fn output(cli: &Cli, config_text: Option<&str>) -> Result<String> {
    let (params, (mut out, summary)) = match &cli.command {
        Command::Merge { parts } => {
            let (o, p) = shards::merge(parts)?;
            (p, o)
        }
        _ => {
            let params = match config_text {
                Some(text) => resolve_inputs(Inputs::from_toml(text)?, &cli.common)?,
                None => resolve(&cli.common)?,
            };
            let o = dispatch(cli, &params)?;
            (params, o)
        }
    };
    Ok(finish(cli, &params, &mut out, summary))
}

/// How a run of [`run_json`] failed: the kind (for the caller's exception type) and the one
/// line the binary prints after `rollerscrew: `.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFailure {
    /// What failed.
    pub kind: FailureKind,
    /// The binary's error line, without its `rollerscrew: ` prefix.
    pub line: String,
}

/// The kinds of [`RunFailure`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailureKind {
    /// A flag or config field is unusable (the binary's exit status 2, naming the field).
    BadInput,
    /// A solver or an analysis failed (where and why).
    Solver,
    /// An output file could not be written.
    Io,
    /// The run was asked to stop ([`crate::cancel`]).
    Interrupted,
}

/// Runs the command line `args` (the program name first, as `std::env::args`) as the binary
/// does, `--json` added when missing, with `config_text` (a config's TOML text) in place of a
/// `--config` file when given, and returns the JSON text the binary prints: the same bytes,
/// from the same code (the Python package's entry point, issue 30).
pub fn run_json(
    args: &[String],
    config_text: Option<&str>,
) -> std::result::Result<String, RunFailure> {
    let mut args = args.to_vec();
    if !args.iter().any(|a| a == "--json") {
        args.push("--json".into());
    }
    let cli = Cli::try_parse_from(&args).map_err(|e| RunFailure {
        kind: FailureKind::BadInput,
        line: clap_line(&e),
    })?;
    output(&cli, config_text).map_err(|e| RunFailure {
        kind: if e.is_interrupted() {
            FailureKind::Interrupted
        } else {
            match e {
                Error::BadInput { .. } => FailureKind::BadInput,
                Error::Io { .. } => FailureKind::Io,
                _ => FailureKind::Solver,
            }
        },
        line: e.to_string().replace('\n', " "),
    })
}

/// The first line of a clap error, as the binary prints it.
fn clap_line(e: &clap::Error) -> String {
    let text = e.to_string();
    text.lines()
        .next()
        .unwrap_or("error")
        .trim_start_matches("error: ")
        .to_string()
}

fn dispatch(cli: &Cli, params: &Params) -> Result<commands::Out> {
    let params = params.clone();
    Ok(match &cli.command {
        Command::Params => commands::params(&params)?,
        Command::Kinematics { omega } => commands::kinematics(&params, speed_flag(omega)?)?,
        Command::Step {
            omega,
            load,
            t_end,
            ramp,
        } => {
            let ramp = crate::units::parse_plain("--ramp", ramp)?;
            if ramp < 0.0 {
                return Err(Error::bad("--ramp", format!("{ramp} must not be negative")));
            }
            let t_end = t_end.as_deref().map(duration_flag).transpose()?;
            commands::step(
                &params,
                speed_flag(omega)?,
                force_flag("--load", load)?,
                t_end,
                ramp,
            )?
        }
        Command::Friction { omega, load, t_end } => commands::friction(
            &params,
            speed_flag(omega)?,
            force_flag("--load", load)?,
            t_end.as_deref().map(duration_flag).transpose()?,
        )?,
        Command::Stiffness {
            freqs,
            amplitude,
            mean_load,
            max_cycles,
            shard,
            part,
            sweep,
        } => {
            let freqs = frequencies(freqs)?;
            let amp = amplitude_flag(amplitude)?;
            let mean = force_flag("--mean-load", mean_load)?;
            let cycles = max_cycles
                .as_deref()
                .map(|s| count("--max-cycles", s))
                .transpose()?;
            let sweep = match sweep.as_deref() {
                None => None,
                Some("up") => Some(crate::experiments::stiffness::SweepDirection::Up),
                Some("down") => Some(crate::experiments::stiffness::SweepDirection::Down),
                Some(other) => {
                    return Err(Error::bad(
                        "--sweep",
                        format!("`{other}` must be `up` or `down`"),
                    ))
                }
            };
            match shards::part_target(shard.as_deref(), part.as_deref())? {
                Some(_) if sweep.is_some() => {
                    return Err(Error::bad(
                        "--shard",
                        "a swept run (--sweep) is sequential, each point starting from the previous one: it cannot be sharded",
                    ))
                }
                Some(t) => shards::stiffness_part(&params, &freqs, amp, mean, cycles, t)?,
                None => commands::stiffness(&params, &freqs, amp, mean, cycles, sweep)?,
            }
        }
        Command::Frf {
            freqs,
            amplitude,
            mean_load,
            harmonics,
            at,
            no_stability,
        } => {
            let (f_lo, f_hi) = frequency_range(freqs)?;
            let at = match at {
                Some(s) => crate::units::parse_list("--at", s)?,
                None => Vec::new(),
            };
            let setup = crate::hb::prs::FrfSetup {
                amplitude_n: amplitude_flag(amplitude)?,
                mean_n: force_flag("--mean-load", mean_load)?,
                f_lo,
                f_hi,
                harmonics: harmonics
                    .as_deref()
                    .map(|s| count("--harmonics", s))
                    .transpose()?,
                at,
                stability: !no_stability,
                ..Default::default()
            };
            commands::frf(&params, &setup)?
        }
        Command::Linearise { mean_load, omega } => commands::linearise(
            &params,
            force_flag("--mean-load", mean_load)?,
            speed_flag(omega)?,
        )?,
        Command::Compare {
            freqs,
            amplitude,
            mean_load,
        } => {
            let freqs = frequencies(freqs)?;
            let amp = amplitude_flag(amplitude)?;
            commands::compare(&params, &freqs, amp, force_flag("--mean-load", mean_load)?)?
        }
        Command::Report {
            out,
            quiet,
            frf_branches,
            compare,
            no_cache,
        } => match compare {
            Some(paths) => {
                let designs = paths
                    .iter()
                    .map(|path| {
                        let name = path
                            .file_stem()
                            .map_or("design".into(), |s| s.to_string_lossy().into_owned());
                        // A design's config errors name `--compare` and the file.
                        let p = resolve_config(Some(path), &cli.common).map_err(|e| match e {
                            Error::BadInput { field, reason } if field == "--config" => {
                                Error::bad("--compare", reason)
                            }
                            Error::BadInput { field, reason } => Error::bad(
                                "--compare",
                                format!("{}: {field}: {reason}", path.display()),
                            ),
                            other => other,
                        })?;
                        Ok((name, p))
                    })
                    .collect::<Result<Vec<_>>>()?;
                let out = out
                    .clone()
                    .unwrap_or_else(|| std::path::Path::new("reports").join("compare"));
                commands::report_compare(&designs, &out)?
            }
            None => commands::report(
                &params,
                out.as_deref()
                    .unwrap_or_else(|| std::path::Path::new("reports")),
                *quiet,
                *frf_branches,
                !*no_cache,
            )?,
        },
        Command::Errors {
            load,
            samples,
            shard,
            part,
        } => {
            let (load, samples) = (force_flag("--load", load)?, count("--samples", samples)?);
            match shards::part_target(shard.as_deref(), part.as_deref())? {
                Some(t) => shards::errors_part(&params, load, samples, t)?,
                None => commands::errors(&params, load, samples)?,
            }
        }
        Command::Robust {
            samples,
            out,
            shard,
            part,
        } => shards::robust(
            &at_operating_point(&params)?.0,
            count("--samples", samples)?,
            out.as_deref(),
            shards::part_target(shard.as_deref(), part.as_deref())?,
        )?,
        Command::Merge { .. } => unreachable!("merge is dispatched before the parameters"),
        Command::Loads { load, curve } => commands::loads(
            &params,
            force_flag("--load", load)?,
            curve.as_deref().map(load_curve).transpose()?,
        )?,
        Command::Ratings { load, duty, speed } => {
            let duty = match (duty, load) {
                (Some(path), None) => {
                    let text = std::fs::read_to_string(path).map_err(|e| {
                        Error::bad("--duty", format!("cannot read {}: {e}", path.display()))
                    })?;
                    crate::ratings::duty::Duty::from_toml(&text)?
                }
                (Some(_), Some(_)) => {
                    return Err(Error::bad(
                        "--load",
                        "give either --load (one step) or --duty (a cycle), not both",
                    ))
                }
                (None, Some(l)) => {
                    let rpm = match speed {
                        Some(v) => {
                            let v = crate::units::parse_plain("--speed", v)?;
                            if !(v.is_finite() && v > 0.0 && v <= 1e6) {
                                return Err(Error::bad(
                                    "--speed",
                                    format!("{v} rpm must lie in (0, 1e6]"),
                                ));
                            }
                            v
                        }
                        None => {
                            crate::optimise::limits_of(&params).speed * 60.0 / std::f64::consts::TAU
                        }
                    };
                    crate::ratings::duty::Duty::single(force_flag("--load", l)?, rpm)?
                }
                (None, None) => return Err(Error::bad("--load", "ratings needs --load or --duty")),
            };
            commands::ratings(&params, &duty)?
        }
        Command::Optimise {
            no_verify,
            robust,
            quantile,
            samples,
            target_stiffness,
        } => {
            let (params, op) = at_operating_point(&params)?;
            let (mut m, text) = optimise_command(
                &params,
                *no_verify,
                *robust,
                quantile.as_deref(),
                samples.as_deref(),
                target_stiffness.as_deref(),
            )?;
            m.insert(
                "operating_point".into(),
                serde_json::to_value(&op).unwrap_or(Value::Null),
            );
            (m, text)
        }
        Command::Fmu { out, library } => commands::fmu(&params, out, library.as_deref())?,
    })
}

/// `--curve LO:HI:N`: loads in N (suffixes N, kN), 2 to 200 points.
fn load_curve(text: &str) -> Result<(f64, f64, usize)> {
    let parts: Vec<&str> = text.split(':').collect();
    if parts.len() != 3 {
        return Err(Error::bad("--curve", format!("{text:?} is not LO:HI:N")));
    }
    let lo = force_flag("--curve", parts[0])?;
    let hi = force_flag("--curve", parts[1])?;
    let n = count("--curve", parts[2])?;
    if !(2..=200).contains(&n) {
        return Err(Error::bad(
            "--curve",
            format!("N = {n} must lie in 2..=200"),
        ));
    }
    if hi <= lo {
        return Err(Error::bad(
            "--curve",
            format!("HI {hi} N is not above LO {lo} N"),
        ));
    }
    Ok((lo, hi, n))
}

/// The parameters with the operating point of docs/model.md A56 (its load, speed and band in
/// `[design_limits]`), and that operating point; its warnings go to stderr.
fn at_operating_point(p: &Params) -> Result<(Params, crate::optimise::operating::OperatingPoint)> {
    let op = crate::optimise::operating::resolve(p)?;
    for w in &op.warnings {
        eprintln!("warning: {w}");
    }
    Ok((op.apply(p)?, op))
}

/// `optimise` and `optimise --robust` on parameters at their operating point.
fn optimise_command(
    params: &Params,
    no_verify: bool,
    robust: bool,
    quantile: Option<&str>,
    samples: Option<&str>,
    target_stiffness: Option<&str>,
) -> Result<commands::Out> {
    if !robust {
        for (flag, given) in [
            ("--quantile", quantile.is_some()),
            ("--samples", samples.is_some()),
            ("--target-stiffness", target_stiffness.is_some()),
        ] {
            if given {
                return Err(Error::bad(flag, "needs --robust"));
            }
        }
        return commands::optimise(params, !no_verify);
    }
    if no_verify {
        return Err(Error::bad(
            "--no-verify",
            "the robust optimum is always verified by a fresh Monte Carlo",
        ));
    }
    let mut st = crate::robust::cvar::RobustSettings::default();
    if let Some(q) = quantile {
        st.quantile = crate::units::parse_plain("--quantile", q)?;
    }
    if let Some(m) = samples {
        st.samples = count("--samples", m)?;
    }
    let target = target_stiffness
        .map(|k| positive("--target-stiffness", k))
        .transpose()?;
    shards::optimise_robust(params, &st, target)
}

fn finish(
    cli: &Cli,
    params: &Params,
    out: &mut serde_json::Map<String, Value>,
    summary: String,
) -> String {
    // Every object echoes the run's values; where a command's own result uses an echo key
    // (optimise: `clearance`, `preload` of the optimum), the run's value is under `run_<key>`.
    for (k, v) in params.echo().to_map() {
        if out.contains_key(&k) && out[&k] != v {
            out.insert(format!("run_{k}"), v);
        } else {
            out.insert(k, v);
        }
    }
    if cli.common.json {
        Value::Object(std::mem::take(out)).to_string()
    } else {
        summary
    }
}

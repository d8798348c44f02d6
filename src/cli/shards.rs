//! The tolerance-robust commands and shardable runs: `robust`, the `--shard` / `--part`
//! variants of `robust`, `errors` and `stiffness`, `merge`, and `optimise --robust`.

use super::commands::{errors_out, object, stiffness_out, Out};
use crate::error::{Error, Result};
use crate::experiments::{errors as er, stiffness as st};
use crate::params::Params;
use crate::robust::shard::{self, Merged, Part, Shard};
use crate::robust::{self, cvar};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Where a shard's part goes: the shard, and the file (`--part`) or stdout.
#[derive(Debug, Clone)]
pub struct PartTarget {
    /// The shard.
    pub shard: Shard,
    /// `--part FILE`: written through a temporary file and a rename.
    pub file: Option<PathBuf>,
}

/// Reads `--shard` and `--part`: a part needs a shard.
pub fn part_target(shard: Option<&str>, part: Option<&Path>) -> Result<Option<PartTarget>> {
    match (shard, part) {
        (None, None) => Ok(None),
        (None, Some(_)) => Err(Error::bad("--part", "needs --shard I/N")),
        (Some(s), f) => Ok(Some(PartTarget {
            shard: Shard::parse("--shard", s)?,
            file: f.map(Path::to_path_buf),
        })),
    }
}

/// The part on stdout, or written to its file (then a short description on stdout).
fn emit(part: Part, target: &PartTarget) -> Result<Out> {
    let text = format!(
        "shard {}/{} of `{}`: items {}..{} of {}",
        part.shard,
        part.shards,
        part.command,
        part.first,
        part.first + part.items.len(),
        part.total
    );
    let value = serde_json::to_value(&part).map_err(|e| Error::bad("--part", e.to_string()))?;
    match &target.file {
        None => Ok((object(value), text)),
        Some(f) => {
            let mut bytes = value.to_string().into_bytes();
            bytes.push(b'\n');
            crate::report::io::write_atomic(f, &bytes)?;
            Ok((
                object(json!({
                    "part": f.display().to_string(),
                    "shard": part.shard,
                    "shards": part.shards,
                    "first": part.first,
                    "items": part.items.len(),
                    "total": part.total,
                })),
                format!("{text} written to {}", f.display()),
            ))
        }
    }
}

/// `robust`: the Monte Carlo of the design metrics (or one shard of it).
pub fn robust(
    p: &Params,
    samples: usize,
    out: Option<&Path>,
    target: Option<PartTarget>,
) -> Result<Out> {
    if let Some(t) = target {
        if out.is_some() {
            return Err(Error::bad(
                "--out",
                "a shard writes its part (--part), not the CSV: give --out to merge's run",
            ));
        }
        return emit(robust::study_part(p, samples, t.shard)?, &t);
    }
    let r = robust::study(p, samples)?;
    if let Some(f) = out {
        crate::report::io::write_atomic(f, r.csv().as_bytes())?;
    }
    Ok((r.to_json(), r.text()))
}

/// One shard of `errors`.
pub fn errors_part(p: &Params, load: f64, samples: usize, t: PartTarget) -> Result<Out> {
    if load == 0.0 {
        return Err(Error::bad(
            "--load",
            "0 N gives no flank penetration to compare",
        ));
    }
    t.shard.check_total(samples)?;
    let delta_max = er::nominal_penetration(p, load)?;
    let ratios = er::ratios(p, load, delta_max, t.shard.range(samples))?;
    let part = Part::new(
        "errors",
        robust::run_key(p, json!({ "load": load, "samples": samples })),
        json!({ "delta_max": shard::bits(delta_max) }),
        t.shard,
        samples,
        ratios.into_iter().map(shard::bits).collect(),
    );
    emit(part, &t)
}

/// One shard of `stiffness`: its share of the frequencies.
pub fn stiffness_part(
    p: &Params,
    freqs: &[f64],
    amplitude: f64,
    mean: f64,
    max_cycles: Option<usize>,
    t: PartTarget,
) -> Result<Out> {
    t.shard.check_total(freqs.len())?;
    let setup = st::StiffnessSetup {
        amplitude_n: amplitude,
        mean_n: mean,
        ..Default::default()
    };
    let range = t.shard.range(freqs.len());
    let points = st::study_points(p, &freqs[range], &setup, max_cycles, None, None)?;
    let items = points
        .iter()
        .map(|q| serde_json::to_value(q).map_err(|e| Error::bad("--shard", e.to_string())))
        .collect::<Result<Vec<_>>>()?;
    let args = json!({
        "freqs": freqs.iter().map(|&f| shard::bits(f)).collect::<Vec<_>>(),
        "amplitude": shard::bits(amplitude),
        "mean_load": shard::bits(mean),
        "max_cycles": max_cycles,
    });
    let part = Part::new(
        "stiffness",
        robust::run_key(p, args),
        Value::Null,
        t.shard,
        freqs.len(),
        items,
    );
    emit(part, &t)
}

fn arg_bits(m: &Merged, key: &str) -> Result<f64> {
    shard::from_bits("merge", &m.run["args"][key])
}

/// `merge`: the parts recombined into the unsharded run's object, with the parameter set the
/// run used (for its echo keys).
pub fn merge(files: &[PathBuf]) -> Result<(Out, Params)> {
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    let mut parts = Vec::with_capacity(files.len());
    for (f, name) in files.iter().zip(&names) {
        let text = std::fs::read_to_string(f).map_err(|e| Error::bad(name, e.to_string()))?;
        parts.push(Part::parse(name, &text)?);
    }
    let m = shard::merge(&names, parts)?;
    let p = robust::params_of_run(&m.run)?;
    let out = match m.command.as_str() {
        "robust" => {
            let r = robust::study_of_items(&p, &m.items)?;
            (r.to_json(), r.text())
        }
        "errors" => {
            let load = m.run["args"]["load"]
                .as_f64()
                .ok_or_else(|| Error::bad("merge", "errors part without a load"))?;
            let delta_max = shard::from_bits("merge", &m.context["delta_max"])?;
            let ratios = m
                .items
                .iter()
                .map(|v| shard::from_bits("merge", v))
                .collect::<Result<Vec<_>>>()?;
            let n = ratios.len();
            errors_out(n, &er::summarise(load, p.inputs.sd, delta_max, ratios))
        }
        "stiffness" => {
            let points = m
                .items
                .iter()
                .map(|v| {
                    serde_json::from_value::<st::StiffnessPoint>(v.clone())
                        .map_err(|e| Error::bad("merge", format!("a stiffness point: {e}")))
                })
                .collect::<Result<Vec<_>>>()?;
            let (amp, mean) = (arg_bits(&m, "amplitude")?, arg_bits(&m, "mean_load")?);
            stiffness_out(amp, mean, &st::summarise(points))
        }
        other => {
            return Err(Error::bad(
                "merge",
                format!("parts of `{other}` cannot be merged"),
            ))
        }
    };
    Ok((out, p))
}

/// `optimise --robust`: the chance-constrained optimum, and with a target the grade table.
pub fn optimise_robust(
    p: &Params,
    settings: &cvar::RobustSettings,
    target: Option<f64>,
) -> Result<Out> {
    let r = cvar::robust_design(p, settings, target)?;
    for f in r.failed_draws() {
        eprintln!("rollerscrew: warning: left out of the robust statistics: {f}");
    }
    Ok((r.to_json(), r.summary()))
}

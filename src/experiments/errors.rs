//! Experiment 5 of the paper: the effect of machining errors on the largest flank penetration,
//! delta_emax / delta_max at static equilibrium, over Monte Carlo draws (draw j uses stream j).

use crate::contact::errors::MachiningErrors;
use crate::error::Result;
use crate::model::Model;
use crate::params::Params;
use crate::statics;

/// Monte Carlo summary of delta_emax / delta_max.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ErrorStudy {
    /// Axial load (N).
    pub load: f64,
    /// Machining-error standard deviation (m).
    pub sd: f64,
    /// Largest penetration without errors delta_max (m).
    pub delta_max: f64,
    /// Mean ratio.
    pub ratio_mean: f64,
    /// 5 % quantile of the ratio.
    pub ratio_p05: f64,
    /// 95 % quantile of the ratio.
    pub ratio_p95: f64,
    /// Smallest ratio of all draws.
    pub ratio_min: f64,
    /// Every draw's ratio, in stream order.
    pub ratios: Vec<f64>,
}

/// Linear-interpolation quantile of sorted data.
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos - pos.floor());
    if i + 1 < sorted.len() {
        sorted[i] * (1.0 - frac) + sorted[i + 1] * frac
    } else {
        sorted[i]
    }
}

/// The largest flank penetration (m) at static equilibrium under `load_n` (N) with `errors`:
/// on the full thread network when the load sharing is elastic (exact, every thread of every
/// roller), on the rigid-body model when uniform (the paper's model, a different solver).
fn max_penetration(params: &Params, errors: &MachiningErrors, load_n: f64) -> Result<f64> {
    if params.inputs.load_sharing == crate::params::LoadSharing::Elastic {
        let net = crate::network::Network::from_params(params, errors, None)?;
        return Ok(crate::network::solve::solve(&net, load_n, None)?.max_penetration);
    }
    let m = Model::with_errors(params, errors);
    Ok(statics::solve(&m, load_n, 0.0)?.max_penetration_m)
}

/// The largest penetration without errors delta_max (m) under `load_n` (N): the ratio's
/// denominator. Errors when no flank penetrates (the ratio is then undefined).
pub fn nominal_penetration(params: &Params, load_n: f64) -> Result<f64> {
    let (nr, nt) = (params.rollers(), params.threads());
    let delta_max = max_penetration(params, &MachiningErrors::none(nr, nt), load_n)?;
    if delta_max.is_nan() || delta_max <= 0.0 {
        return Err(crate::error::Error::NoStiffness(format!(
            "no flank penetrates under {load_n} N without errors: the ratio is undefined"
        )));
    }
    Ok(delta_max)
}

/// The ratios delta_emax / delta_max of the draws `draws` (draw j on stream j), in order:
/// one shard's share of a study ([`crate::robust::shard`]).
pub fn ratios(
    params: &Params,
    load_n: f64,
    delta_max: f64,
    draws: std::ops::Range<usize>,
) -> Result<Vec<f64>> {
    use rayon::prelude::*;
    (draws.start as u64..draws.end as u64)
        .into_par_iter()
        .map(|j| {
            let e = MachiningErrors::of(params, params.inputs.seed, j);
            max_penetration(params, &e, load_n).map(|d| d / delta_max)
        })
        .collect()
}

/// The study of every draw's ratio (`ratios` in stream order, not empty).
pub fn summarise(load_n: f64, sd: f64, delta_max: f64, ratios: Vec<f64>) -> ErrorStudy {
    let mut s = ratios.clone();
    s.sort_by(f64::total_cmp);
    ErrorStudy {
        load: load_n,
        sd,
        delta_max,
        ratio_mean: ratios.iter().sum::<f64>() / ratios.len().max(1) as f64,
        ratio_p05: quantile(&s, 0.05),
        ratio_p95: quantile(&s, 0.95),
        ratio_min: s[0],
        ratios,
    }
}

/// Runs `samples` draws at load `load_n` (N) with the error sd of `params`.
pub fn study(params: &Params, load_n: f64, samples: usize) -> Result<ErrorStudy> {
    if samples == 0 {
        return Err(crate::error::Error::NoStiffness(
            "no draws: the ratio is undefined".into(),
        ));
    }
    let delta_max = nominal_penetration(params, load_n)?;
    let r = ratios(params, load_n, delta_max, 0..samples)?;
    Ok(summarise(load_n, params.inputs.sd, delta_max, r))
}

//! Ratings and checks a design review signs (issue 28): the L10 life under a duty cycle, the
//! dynamic and static load ratings, the peak contact pressure, the static safety, buckling and
//! the critical speed of the shaft, and the efficiency forward and backward, each checked
//! against `[design_limits]` (docs/model.md A61 to A64).
//!
//! Everything is computed on the thread network of the configured assembly (its machining
//! errors of stream 0, as the `loads` command), so the elastic load distribution lowers the
//! life and raises the peak pressure by itself.

pub mod duty;
pub mod efficiency;
pub mod pressure;
pub mod shaft;

use crate::contact::capacity::LIFE_EXPONENT;
use crate::contact::errors::MachiningErrors;
use crate::error::Result;
use crate::model::Model;
use crate::network::life::{system_life, ContactRatings};
use crate::network::{solve, Network};
use crate::params::Params;
use duty::Duty;
use pressure::FlankPressure;
use serde::Serialize;
use std::f64::consts::PI;

/// The reliability factor a1 of ISO 281 and ISO 3408-5 (reliability, a1), 90 to 99 %.
pub const RELIABILITY_FACTORS: [(f64, f64); 6] = [
    (0.90, 1.0),
    (0.95, 0.62),
    (0.96, 0.53),
    (0.97, 0.44),
    (0.98, 0.33),
    (0.99, 0.21),
];

/// The reliability factor a1 at `reliability` in [0.90, 0.99]: the table's value, linear
/// between its entries.
pub fn reliability_factor(reliability: f64) -> f64 {
    let t = &RELIABILITY_FACTORS;
    for w in t.windows(2) {
        let ((r0, a0), (r1, a1)) = (w[0], w[1]);
        if reliability <= r1 {
            let s = ((reliability - r0) / (r1 - r0)).clamp(0.0, 1.0);
            return a0 + s * (a1 - a0);
        }
    }
    t[t.len() - 1].1
}

/// One check of the ratings against a design limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// What is checked (the figure's key).
    pub name: &'static str,
    /// The figure.
    pub value: f64,
    /// The limit (`[design_limits]`).
    pub limit: f64,
    /// Whether the figure is on the right side of the limit.
    pub pass: bool,
}

/// The ratings and checks of one screw under one duty cycle (SI units unless named).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ratings {
    /// Dynamic axial load rating C_a used (N): the catalogue's where given, else computed.
    pub dynamic_load_rating: f64,
    /// C_a computed from the contact geometry (N).
    pub computed_dynamic_load_rating: f64,
    /// The config's catalogue C_a (N), `None` unless given.
    pub catalogue_dynamic_load_rating: Option<f64>,
    /// The rating the optimiser and the robust design rate the life with (N):
    /// `[design_limits] dynamic_load_rating`, its default unless given.
    pub optimiser_dynamic_load_rating: f64,
    /// Static axial load rating C_0a used (N).
    pub static_load_rating: f64,
    /// C_0a computed from the 4.2 GPa criterion on the network (N).
    pub computed_static_load_rating: f64,
    /// The config's catalogue C_0a (N), `None` unless given.
    pub catalogue_static_load_rating: Option<f64>,
    /// C_a / C_0a.
    pub rating_ratio: f64,
    /// Cube-mean equivalent load of the duty cycle (N).
    pub equivalent_load: f64,
    /// The catalogue life (C_a / F_eq)^3 10^6 a1 (rev) of uniform sharing without preload.
    pub catalogue_life_rev: f64,
    /// System life over every flank of the network under the duty cycle (rev), Miner's sum
    /// over the steps, times a1.
    pub life_rev: f64,
    /// The same in hours at the duty's mean speed.
    pub life_hours: f64,
    /// The same in travel (km): revolutions times the lead.
    pub life_km: f64,
    /// Reliability of the life (0.90 to 0.99).
    pub reliability: f64,
    /// Its factor a1.
    pub reliability_factor: f64,
    /// The duty's largest |F| (N).
    pub max_load: f64,
    /// Largest peak Hertz pressure under the duty's largest load (Pa); 0 where no flank is
    /// loaded.
    pub max_contact_pressure: f64,
    /// The flank where it is (its location, load and ellipse); `None` where no flank is
    /// loaded.
    pub max_contact: Option<FlankPressure>,
    /// Every flank's contact under the duty's largest load.
    pub contact_pressures: Vec<FlankPressure>,
    /// s0 = C_0a / F_max.
    pub static_safety: f64,
    /// The shaft's checks: its buckling load and whirling speed.
    pub shaft: shaft::Shaft,
    /// F_cr / F_max.
    pub buckling_margin: f64,
    /// The admissible speed (the lower of the whirling speed and the d_0 n limit) over the
    /// duty's largest speed.
    pub speed_margin: f64,
    /// The duty's largest speed (rpm).
    pub max_speed_rpm: f64,
    /// Efficiencies at the equivalent load and the mean speed.
    pub efficiency: efficiency::Efficiency,
    /// Each figure against its limit.
    pub checks: Vec<Check>,
}

/// The ratings of `p` under the duty cycle `duty`.
pub fn ratings(p: &Params, duty: &Duty) -> Result<Ratings> {
    let lim = crate::optimise::limits_of(p);
    let given = |k: &str| p.inputs.design_limits_given.contains(k);
    let cr = ContactRatings::of(p)?;
    let catalogue_c_a = given("dynamic_load_rating").then_some(lim.dynamic_load_rating);
    let c_a = catalogue_c_a.unwrap_or(cr.computed_rating_n);
    let inp = &p.inputs;
    let errors = MachiningErrors::of(p, inp.seed, 0);
    let net = Network::from_params(p, &errors, None)?;
    let computed_c_0a = pressure::static_rating(&net, &cr)?;
    let c_0a = lim.static_load_rating.unwrap_or(computed_c_0a);
    // Life: Miner's sum of the steps' system lives, weighted by their revolutions.
    let a1 = reliability_factor(lim.reliability);
    let mut damage = 0.0;
    for (s, w) in duty.steps.iter().zip(duty.revolution_weights()) {
        if w > 0.0 {
            // From the unloaded start each time: a start from the step before stalls the
            // network's line search where the load reverses across a clearance (measured on
            // tests/suite/ratings.rs's +8 kN / -3 kN duty).
            let sol = solve::solve(&net, s.load_n, None)?;
            damage += w / system_life(&sol, &cr, c_a);
        }
    }
    let life_rev = a1 / damage;
    let f_eq = duty.equivalent_load();
    let n_mean = duty.mean_speed_rpm();
    // Pressure under the largest load (its own sign).
    let peak =
        duty.steps
            .iter()
            .map(|s| s.load_n)
            .fold(0.0f64, |a, f| if f.abs() > a.abs() { f } else { a });
    let sol = solve::solve(&net, peak, None)?;
    let contact_pressures = pressure::flank_pressures(&sol, &cr, p.threads());
    let worst = pressure::most_loaded(&contact_pressures);
    let f_max = duty.max_load();
    let sh = shaft::shaft(p, lim.max_dn);
    let n_max = duty.max_speed_rpm();
    let model = Model::new(p, 0);
    let lead_angle = (p.lead_m / (PI * inp.d_s)).atan();
    let eff = efficiency::efficiency(&model, f_eq.max(1.0), n_mean * 2.0 * PI / 60.0, lead_angle)?;
    let max_p = worst.map_or(0.0, |w| w.p_max_pa);
    let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::INFINITY };
    let mut r = Ratings {
        dynamic_load_rating: c_a,
        computed_dynamic_load_rating: cr.computed_rating_n,
        catalogue_dynamic_load_rating: catalogue_c_a,
        optimiser_dynamic_load_rating: lim.dynamic_load_rating,
        static_load_rating: c_0a,
        computed_static_load_rating: computed_c_0a,
        catalogue_static_load_rating: lim.static_load_rating,
        rating_ratio: c_a / c_0a,
        equivalent_load: f_eq,
        catalogue_life_rev: ratio(c_a, f_eq).powf(LIFE_EXPONENT) * 1e6 * a1,
        life_rev,
        life_hours: life_rev / (n_mean * 60.0),
        life_km: life_rev * p.lead_m * 1e-3,
        reliability: lim.reliability,
        reliability_factor: a1,
        max_load: f_max,
        max_contact_pressure: max_p,
        max_contact: worst,
        contact_pressures,
        static_safety: ratio(c_0a, f_max),
        shaft: sh,
        buckling_margin: ratio(sh.buckling_load_n, f_max),
        speed_margin: ratio(sh.critical_speed_rpm.min(sh.dn_speed_rpm), n_max),
        max_speed_rpm: n_max,
        efficiency: eff,
        checks: Vec::new(),
    };
    let at_least = |name, value: f64, limit: f64| Check {
        name,
        value,
        limit,
        pass: value >= limit,
    };
    r.checks = vec![
        at_least("life_rev", r.life_rev, lim.min_life),
        at_least("static_safety", r.static_safety, lim.min_static_safety),
        Check {
            name: "max_contact_pressure",
            value: r.max_contact_pressure,
            limit: lim.max_contact_pressure,
            pass: r.max_contact_pressure <= lim.max_contact_pressure,
        },
        at_least(
            "buckling_margin",
            r.buckling_margin,
            lim.min_buckling_margin,
        ),
        at_least("speed_margin", r.speed_margin, lim.min_speed_margin),
    ];
    Ok(r)
}

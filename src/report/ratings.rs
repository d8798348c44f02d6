//! The ratings and checks (issue 28) as the `ratings` command's JSON, summary.json's `ratings`
//! and the "Ratings and checks" block that opens the report's design summary.

use super::html::num as g;
use crate::ratings::Ratings;
use serde_json::{json, Value};
use std::fmt::Write;

/// The contract's keys of `r` (SI apart from `life_hours` and `critical_speed_rpm`) and the
/// figures behind them; with `flanks` every flank's contact (`contact_pressures`).
pub fn json(r: &Ratings, flanks: bool) -> Value {
    let e = &r.efficiency;
    let mut v = json!({
        "dynamic_load_rating": r.dynamic_load_rating,
        "computed_dynamic_load_rating": r.computed_dynamic_load_rating,
        "catalogue_dynamic_load_rating": r.catalogue_dynamic_load_rating,
        "optimiser_dynamic_load_rating": r.optimiser_dynamic_load_rating,
        "static_load_rating": r.static_load_rating,
        "computed_static_load_rating": r.computed_static_load_rating,
        "catalogue_static_load_rating": r.catalogue_static_load_rating,
        "rating_ratio": r.rating_ratio,
        "equivalent_load": r.equivalent_load,
        "catalogue_life_rev": r.catalogue_life_rev,
        "life_rev": r.life_rev,
        "life_hours": r.life_hours,
        "life_km": r.life_km,
        "reliability": r.reliability,
        "reliability_factor": r.reliability_factor,
        "max_load": r.max_load,
        "max_contact_pressure": r.max_contact_pressure,
        "max_contact_location": r.max_contact.map(|w| json!({
            "interface": w.interface,
            "roller": w.roller,
            "thread": w.thread,
        })),
        "max_contact_ellipse": r.max_contact.map(|w| json!({
            "semi_major": w.semi_major_m,
            "semi_minor": w.semi_minor_m,
        })),
        "static_safety": r.static_safety,
        "buckling_load": r.shaft.buckling_load_n,
        "buckling_margin": r.buckling_margin,
        "critical_speed_rpm": r.shaft.critical_speed_rpm,
        "dn_speed_rpm": r.shaft.dn_speed_rpm,
        "speed_margin": r.speed_margin,
        "max_speed_rpm": r.max_speed_rpm,
        "root_diameter": r.shaft.root_diameter_m,
        "unsupported_length": r.shaft.length_m,
        "shaft_fixity": r.shaft.fixity.name(),
        "efficiency_forward": e.forward,
        "efficiency_backward": e.backward,
        "lead_angle": e.lead_angle_rad,
        "friction_angle": e.friction_angle_rad,
        "efficiency_backward_lead_angle": e.lead_angle_backward,
        "back_drives": e.back_drives,
        "checks": r.checks,
    });
    if flanks {
        v["contact_pressures"] = json!(r.contact_pressures);
    }
    v
}

/// The dynamic rating the optimiser and the robust design rate the life with is named where
/// it is not the one used here.
pub fn html_block(o: &mut String, r: &std::result::Result<Ratings, String>) {
    let r = match r {
        Ok(r) => r,
        Err(why) => {
            let _ = writeln!(
                o,
                "<li><b>Ratings and checks</b>: not available ({}).</li>",
                super::html::esc(why)
            );
            return;
        }
    };
    let fails = r.checks.iter().filter(|c| !c.pass).count();
    let source = |given: bool, computed: f64| {
        if given {
            format!("catalogue; computed {} kN", g(computed * 1e-3, 4))
        } else {
            "computed from the contact geometry".to_string()
        }
    };
    let _ = writeln!(
        o,
        "<li><b>Ratings and checks</b> under the design load cycle ({} of {} checks pass):          C<sub>a</sub> = {} kN ({}), C<sub>0a</sub> = {} kN ({}),          equivalent load {} kN.\n<table class=\"ratings\"><tr><th>check</th><th>value</th>         <th>limit</th><th></th></tr>",
        r.checks.len() - fails,
        r.checks.len(),
        g(r.dynamic_load_rating * 1e-3, 4),
        source(
            r.catalogue_dynamic_load_rating.is_some(),
            r.computed_dynamic_load_rating
        ),
        g(r.static_load_rating * 1e-3, 4),
        source(
            r.catalogue_static_load_rating.is_some(),
            r.computed_static_load_rating
        ),
        g(r.equivalent_load * 1e-3, 4),
    );
    for c in &r.checks {
        let (label, value, limit) = match c.name {
            "life_rev" => (
                format!(
                    "L<sub>{:.0}</sub> life, every flank of the thread network (rev; {} h, {} km)",
                    (1.0 - r.reliability) * 100.0,
                    g(r.life_hours, 3),
                    g(r.life_km, 3)
                ),
                g(c.value, 3),
                format!("≥ {}", g(c.limit, 3)),
            ),
            "static_safety" => (
                "static safety s<sub>0</sub> = C<sub>0a</sub> / F<sub>max</sub>".to_string(),
                g(c.value, 3),
                format!("≥ {}", g(c.limit, 3)),
            ),
            "max_contact_pressure" => (
                format!(
                    "peak Hertz pressure (GPa) at F<sub>max</sub> = {} kN{}",
                    g(r.max_load * 1e-3, 4),
                    r.max_contact
                        .map_or(", no flank loaded".to_string(), |w| format!(
                            ", {} interface, roller {}, thread {}",
                            w.interface,
                            w.roller + 1,
                            w.thread + 1
                        ))
                ),
                g(c.value * 1e-9, 3),
                format!("≤ {}", g(c.limit * 1e-9, 3)),
            ),
            "buckling_margin" => (
                format!(
                    "buckling margin (Euler {} kN, {}, {} m unsupported)",
                    g(r.shaft.buckling_load_n * 1e-3, 4),
                    r.shaft.fixity.name().replace('_', "-"),
                    g(r.shaft.length_m, 3)
                ),
                g(c.value, 3),
                format!("≥ {}", g(c.limit, 3)),
            ),
            "speed_margin" => (
                format!(
                    "speed margin (whirling {} rpm, d<sub>0</sub>n limit {} rpm, at {} rpm)",
                    g(r.shaft.critical_speed_rpm, 4),
                    g(r.shaft.dn_speed_rpm, 4),
                    g(r.max_speed_rpm, 4)
                ),
                g(c.value, 3),
                format!("≥ {}", g(c.limit, 3)),
            ),
            other => (other.to_string(), g(c.value, 3), g(c.limit, 3)),
        };
        let _ = writeln!(
            o,
            "<tr><td>{label}</td><td>{value}</td><td>{limit}</td><td>{}</td></tr>",
            if c.pass { "pass" } else { "<b>fail</b>" }
        );
    }
    let optimiser_rating_n = r.optimiser_dynamic_load_rating;
    if (optimiser_rating_n - r.dynamic_load_rating).abs() > 1e-9 * r.dynamic_load_rating {
        let _ = writeln!(
            o,
            "<tr><td colspan=\"4\">The optimiser and the robust design rate the life with \
             [design_limits] dynamic_load_rating = {} kN (its default unless the config gives a \
             catalogue value, which then counts here too).</td></tr>",
            g(optimiser_rating_n * 1e-3, 4)
        );
    }
    let e = &r.efficiency;
    let _ = writeln!(
        o,
        "</table>Efficiency at the equivalent load: forward {}, backward {} (the lead-angle formula          with the friction angle {} mrad: {}); the screw {}.</li>",
        g(e.forward, 3),
        g(e.backward, 3),
        g(e.friction_angle_rad * 1e3, 3),
        g(e.lead_angle_backward, 3),
        if e.back_drives {
            "back-drives (a brake must hold the load)"
        } else {
            "does not back-drive"
        }
    );
}

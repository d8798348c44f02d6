//! The paper side by side: its published numbers and the comparison lines with our results
//! and the reason for every difference.

use super::results::FrictionRun;
use super::Study;
use crate::params::GRADES;

/// One line of the paper comparison.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Experiment.
    pub experiment: String,
    /// Quantity compared.
    pub quantity: String,
    /// Unit of `paper` and `ours` (display unit).
    pub unit: &'static str,
    /// The paper's number.
    pub paper: f64,
    /// Ours (None when the model has no such number, e.g. no interior maximum).
    pub ours: Option<f64>,
    /// Short explanation of the difference.
    pub explanation: String,
}

/// Column headings of the paper-against-ours table (CSV and HTML).
pub const COMPARISON_COLUMNS: [&str; 7] = [
    "experiment",
    "quantity",
    "unit",
    "paper",
    "ours",
    "difference",
    "explanation",
];

impl Comparison {
    /// Ours minus the paper's, in the display unit.
    pub fn difference(&self) -> Option<f64> {
        self.ours.map(|o| o - self.paper)
    }
}

/// The paper's Table 2: clearance (m), peak frequency (Hz), max k (N/um), k at 500 Hz (N/um).
pub const PAPER_TABLE2: [(f64, f64, f64, f64); 3] = [
    (0.01e-3, 204.0, 8.2, 7.8),
    (0.02e-3, 150.0, 7.5, 6.9),
    (0.03e-3, 128.0, 6.8, 6.0),
];

/// The paper's Table 3: load (N) and delta_emax / delta_max for IT5, IT6, IT7.
pub const PAPER_TABLE3: [(f64, [f64; 3]); 3] = [
    (1000.0, [1.12, 1.21, 1.32]),
    (5000.0, [1.05, 1.09, 1.14]),
    (10_000.0, [1.03, 1.05, 1.08]),
];

/// The paper's step validation: steady mean velocity difference to Adams (relative).
pub const PAPER_STEP_DIFFERENCE: f64 = 0.005;
/// The paper's response-time changes: speed 12.5 -> 37.68, 37.68 -> 62.8 rad/s.
pub const PAPER_SPEED_CHANGES: [f64; 2] = [-0.64, -0.40];
/// The paper's response-time changes: slide-roll 0.1 -> 0.3, 0.3 -> 0.5.
pub const PAPER_SLIDE_CHANGES: [f64; 2] = [-0.60, -0.25];

fn change(a: f64, b: f64) -> f64 {
    b / a - 1.0
}

pub(super) fn comparisons(st: &Study) -> Vec<Comparison> {
    let mut c = Vec::new();
    c.push(Comparison {
        experiment: "1 step".into(),
        quantity: "steady mean nut velocity, difference to the rigid reference".into(),
        unit: "%",
        paper: 100.0 * PAPER_STEP_DIFFERENCE,
        ours: Some(100.0 * st.step.full.rel_error),
        explanation: "The paper compares with Adams (its own contact model); we compare with the exact rigid \
                      kinematic reference. In steady state the elastic deformation is constant, so the mean \
                      velocity equals the kinematic one up to the integrator tolerance."
            .into(),
    });
    let pairs = |runs: &[FrictionRun],
                 key: fn(&FrictionRun) -> f64,
                 paper: [f64; 2],
                 label: &str,
                 unit: &str| {
        let mut out = Vec::new();
        // The paper's two steps: first -> middle value and middle -> last of its three-point study.
        let pick = |v: f64| runs.iter().find(|r| (key(r) - v).abs() < 1e-9);
        let points: Vec<f64> = if label == "speed" {
            vec![12.5, 37.68, 62.8]
        } else {
            vec![0.1, 0.3, 0.5]
        };
        for (j, w) in points.windows(2).enumerate() {
            if let (Some(a), Some(b)) = (pick(w[0]), pick(w[1])) {
                let ours = change(a.run.response_time, b.run.response_time);
                let pred = change(a.run.predicted_response_time, b.run.predicted_response_time);
                let gap = 100.0 * (ours - paper[j]);
                let why = if label == "speed" {
                    format!(
                        "The bristle time constant 3 mu_c F_n/(k0 v_SR) predicts {:+.1} %: the response time \
                         scales as 1/v_SR. {}",
                        100.0 * pred,
                        if gap.abs() <= 5.0 {
                            format!("The paper agrees within {:.1} points.", gap.abs())
                        } else {
                            format!("The paper differs by {gap:+.1} points.")
                        }
                    )
                } else {
                    format!(
                        "s enters only through v_SR = s L omega/(2 pi), exactly as the speed does, so the \
                         LuGre time constant predicts {:+.1} %; the paper's numbers do not follow a power \
                         law in s (see docs/results.md).",
                        100.0 * pred
                    )
                };
                out.push(Comparison {
                    experiment: if label == "speed" {
                        "2 friction, speed".into()
                    } else {
                        "3 friction, slide-roll".into()
                    },
                    quantity: format!("response-time change, {label} {} -> {}{unit}", w[0], w[1]),
                    unit: "%",
                    paper: 100.0 * paper[j],
                    ours: Some(100.0 * ours),
                    explanation: why,
                });
            }
        }
        out
    };
    c.extend(pairs(
        &st.friction.speeds,
        |r| r.omega,
        PAPER_SPEED_CHANGES,
        "speed",
        " rad/s",
    ));
    c.extend(pairs(
        &st.friction.slide_rolls,
        |r| r.slide_roll,
        PAPER_SLIDE_CHANGES,
        "slide-roll",
        "",
    ));
    let f_axial = st.modal.first_axial.map(|i| st.modal.modal.modes[i].f);
    let curves = &st.stiffness.curves;
    let falls_with_b = curves
        .windows(2)
        .all(|w| w[1].clearance > w[0].clearance && w[1].k_at.k < w[0].k_at.k);
    for (b, pf, pk, p500) in PAPER_TABLE2 {
        let Some(cv) = curves.iter().find(|c| (c.clearance - b).abs() < 1e-12) else {
            continue;
        };
        let mm = format!("{}", (b * 1e6).round() / 1e3);
        // Flatness of the low-frequency part: largest deviation from the first point below 300 Hz.
        let k0 = cv.points.first().map_or(f64::NAN, |q| q.k);
        let flat = cv
            .points
            .iter()
            .filter(|q| q.f <= 300.0)
            .map(|q| (q.k / k0 - 1.0).abs())
            .fold(0.0, f64::max);
        let above_mode = f_axial.is_some_and(|f| cv.max_k.1 > f);
        c.push(Comparison {
            experiment: "4 dynamic stiffness (Table 2)".into(),
            quantity: format!("peak frequency, b = {mm} mm"),
            unit: "Hz",
            paper: pf,
            ours: cv.peak.map(|p| p.0),
            explanation: match cv.peak {
                None => format!(
                    "No interior maximum: k stays within {:.1} % of its quasi-static value up to 300 Hz and the largest \
                     value is at the end of the sweep ({:.0} Hz){}. The paper's peaks are not reproduced.",
                    100.0 * flat,
                    cv.max_k.1,
                    match f_axial {
                        Some(f) if above_mode => format!(", above the first axial mode ({f:.0} Hz), where nut inertia dominates"),
                        _ => String::new(),
                    }
                ),
                Some(_) => "Interior maximum of the sweep (parabola in log f through the three largest points).".into(),
            },
        });
        c.push(Comparison {
            experiment: "4 dynamic stiffness (Table 2)".into(),
            quantity: format!("largest dynamic stiffness, b = {mm} mm"),
            unit: "N/µm",
            paper: pk,
            ours: Some(cv.max_k.0 * 1e-6),
            explanation: format!(
                "Ours is the largest k of the sweep, at {:.0} Hz{}. Our stiffness is of order 1e8 N/m: the gap alone \
                 caps F/x near pi F0/(8b) = {:.0} N/µm; the paper's value would need a deformation amplitude of {:.1} mm, \
                 so its unit or set-up is doubtful.",
                cv.max_k.1,
                if above_mode { " (above the first axial mode: inertia, not stiffness)" } else { "" },
                std::f64::consts::PI * st.stiffness.amplitude / (8.0 * b) * 1e-6,
                st.stiffness.amplitude / (pk * 1e6) * 1e3
            ),
        });
        c.push(Comparison {
            experiment: "4 dynamic stiffness (Table 2)".into(),
            quantity: format!("dynamic stiffness at {} Hz, b = {mm} mm", st.settings.k_at_hz),
            unit: "N/µm",
            paper: p500,
            ours: Some(cv.k_at.k * 1e-6),
            explanation: format!(
                "Below the first mode the response is nearly quasi-static: 1/k = 1/k_elastic + 8b/(pi F0) (k_elastic here \
                 {:.0} N/µm). Ours {} with b{}, and is {:.0} times the paper's value.",
                cv.k_at.k_elastic * 1e-6,
                if falls_with_b { "falls" } else { "does not fall monotonically" },
                if falls_with_b { " as the paper's does" } else { "" },
                cv.k_at.k * 1e-6 / p500
            ),
        });
    }
    for (load, paper) in PAPER_TABLE3 {
        for (g, &(grade, _)) in GRADES.iter().enumerate() {
            let Some(cell) = st
                .errors
                .iter()
                .find(|x| x.grade == grade && (x.study.load - load).abs() < 1e-9)
            else {
                continue;
            };
            c.push(Comparison {
                experiment: "5 machining errors (Table 3)".into(),
                quantity: format!("delta_emax/delta_max, {grade}, {load} N"),
                unit: "",
                paper: paper[g],
                ours: Some(cell.study.ratio_mean),
                explanation: format!(
                    "Mean of {} draws (5-95 %: {:.3}-{:.3}). The thread with the smallest of {} gaps carries the \
                     most, so the excess grows with S_d and falls with delta_max = {:.2} µm (falls with load), as in \
                     the paper; our (ratio - 1) is {:.1} times the paper's.",
                    cell.study.ratios.len(),
                    cell.study.ratio_p05,
                    cell.study.ratio_p95,
                    2 * st.params.rollers() * st.params.threads(),
                    cell.study.delta_max * 1e6,
                    (cell.study.ratio_mean - 1.0) / (paper[g] - 1.0)
                ),
            });
        }
    }
    c
}

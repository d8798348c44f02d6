//! The page's machining-error tables beside the paper's Table 3: the same ratio over the
//! accuracy classes on the component model (docs/model.md A65-A67), and how the page names an
//! error model.

use super::html::{n, table};
use crate::review::Study;

/// The class table, when the study has one.
pub fn classes(o: &mut String, s: &Study) {
    if s.errors_classes.is_empty() {
        return;
    }
    {
        o.push_str(
            "<h3>Machining errors on the component model (accuracy classes)</h3>\n<p>The same ratio with \
             each ISO 3408-3 accuracy class's lead, per-roller and eccentricity errors on top of the per-thread \
             thickness error (docs/model.md A65-A67), on the configured load sharing.</p>\n",
        );
        let rows: Vec<Vec<String>> = s
            .errors_classes
            .iter()
            .map(|c| {
                let mut row = vec![c.grade.to_string()];
                row.extend(ratio_cells(c));
                row
            })
            .collect();
        table(
            o,
            "table3-classes",
            &[
                "class",
                "load (N)",
                "mean ratio",
                "5-95 %",
                "delta_max (µm)",
            ],
            &rows,
        );
    }
}

/// A cell's load, mean ratio, 5-95 % band and delta_max (um): the columns both tables share.
pub fn ratio_cells(c: &crate::review::ErrorCell) -> [String; 4] {
    [
        format!("{}", c.study.load),
        n(c.study.ratio_mean, 4),
        format!("{} – {}", n(c.study.ratio_p05, 4), n(c.study.ratio_p95, 4)),
        n(c.study.delta_max * 1e6, 4),
    ]
}

/// How the page names an error model.
pub fn error_model_name(m: crate::params::ErrorModel) -> &'static str {
    match m {
        crate::params::ErrorModel::Components => {
            "component (lead, per-roller, eccentricity and per-thread)"
        }
        crate::params::ErrorModel::Paper => "paper's (per-thread thickness)",
    }
}

//! Issue 11: a report never dies on a valid config. When analyses do not settle, the campaign
//! keeps their reason; the rendered report must still be whole: every figure present (those of
//! the missing studies saying why), `summary.json` `warnings` listing each, and the page naming
//! them in its design summary. The failures are injected into a finished study, so every
//! rendering path without data is exercised.

use crate::common::page_settings;
use page_settings::page_settings;

use rollerscrew::params::{Inputs, Params};
use rollerscrew::review::{self, Warning};

#[test]
fn missing_studies_leave_a_whole_report_with_warnings() {
    let p = Params::resolve(Inputs::default()).expect("default");
    // Left out (page_settings): the branches, so the page and the figure say they were not run.
    let s = page_settings(&p);
    let pb = indicatif::ProgressBar::hidden();
    let t0 = std::time::Instant::now();
    let mut study = review::run(&p, &s, &pb).expect("campaign");
    assert!(
        study.warnings.is_empty(),
        "the default settles: {:?}",
        study.warnings
    );
    let why = "did not settle within its bound (injected by the test)";
    study.step = review::StepStudy::not_available(&s, why.into());
    study.friction = review::FrictionStudy::not_available(&s, &p, why.into());
    study.stiffness = review::StiffnessStudy::not_available(&s, &p, why.into());
    study.tornado = review::Tornado::not_available(&s, why.into());
    for a in ["step", "friction", "stiffness", "tornado"] {
        study.warnings.push(Warning {
            analysis: a.into(),
            reason: why.into(),
        });
    }
    let out = std::env::temp_dir().join(format!("rollerscrew-degraded-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let staging = rollerscrew::report::io::Staging::new(&out).expect("staging");
    let summary = rollerscrew::report::write(&study, staging, t0, &pb).expect("report written");
    let figures = summary["figures"].as_array().expect("figures");
    for f in figures {
        assert!(out.join(f.as_str().unwrap()).is_file(), "{f}");
    }
    for f in [
        "step_response.svg",
        "step_ramp.svg",
        "dynamic_stiffness.svg",
        "tornado.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(f)).expect(f);
        assert!(
            svg.contains("not available"),
            "{f} says it is not available"
        );
        assert!(svg.contains("injected"), "{f} gives the reason");
    }
    let w = summary["warnings"].as_array().expect("warnings");
    let names: Vec<&str> = w.iter().filter_map(|x| x["analysis"].as_str()).collect();
    assert_eq!(names, ["step", "friction", "stiffness", "tornado"]);
    let page = std::fs::read_to_string(out.join("index.html")).expect("page");
    let design = &page[page.find("id=\"design\"").expect("design summary")..];
    for a in names {
        assert!(
            design.contains(&format!("{a}: {why}")),
            "{a} named on the page"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

//! Diagnostic: one `frf` branch across a clearance (shooting, docs/hb.md) with its cost.
//! Env: B (clearance, m, default 2e-5), LO and HI (Hz, default 10 and 5000), DLOG (largest
//! step in ln f, default 0.05), AT (comma-separated frequencies, default none).
use rollerscrew::hb::prs::{branch, FrfSetup};
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};

fn env(name: &str, default: f64) -> f64 {
    std::env::var(name).map_or(default, |v| v.parse().expect(name))
}

fn main() {
    let b = env("B", 2e-5);
    let p = Params::resolve(Inputs {
        clearance: b,
        ..Inputs::default()
    })
    .expect("params");
    let m = Model::new(&p, 0);
    let at: Vec<f64> = std::env::var("AT")
        .map(|v| v.split(',').map(|x| x.parse().expect("AT")).collect())
        .unwrap_or_default();
    let setup = FrfSetup {
        f_lo: env("LO", 10.0),
        f_hi: env("HI", 5000.0),
        max_dlog_f: env("DLOG", 0.05),
        at,
        ..FrfSetup::default()
    };
    let t = std::time::Instant::now();
    let r = branch(&m, &setup).expect("branch");
    let unstable = r.points.iter().filter(|p| p.stable == Some(false)).count();
    println!(
        "b = {b:e}: {} points ({} unstable), {} folds, in {:.1?}; converged {}; {:?}",
        r.points.len(),
        unstable,
        r.folds.len(),
        t.elapsed(),
        r.converged,
        r.reason
    );
    if std::env::var_os("LIST").is_some() {
        let fs: Vec<String> = r.points.iter().map(|p| format!("{:.1}", p.f)).collect();
        println!("  f: {}", fs.join(" "));
    }
    let uns: Vec<String> = r
        .points
        .iter()
        .filter(|p| p.stable == Some(false))
        .map(|p| format!("{:.2} Hz ({:.3})", p.f, p.max_multiplier))
        .collect();
    println!("  unstable: {}", uns.join(", "));
    for p in &r.at {
        println!(
            "  at {} Hz: k {:.3} N/um phase {:.4} stable {} ({:.3})",
            p.f,
            p.k * 1e-6,
            p.phase,
            p.stable.map_or("null".into(), |s| s.to_string()),
            p.max_multiplier
        );
    }
}

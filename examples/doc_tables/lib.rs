//! The generated tables of `docs/results.md`, built from a report
//! directory (`summary.json` and the CSVs beside it, as `rollerscrew report` writes them).
//!
//! Shared by `examples/doc_tables.rs` (which rewrites the pages) and `tests/suite/docs_tables.rs`
//! (which fails when the committed pages drift from the committed `reports/`). Every generated
//! block sits between `<!-- BEGIN GENERATED: name -->` and `<!-- END GENERATED: name -->`; the
//! text outside the markers is left alone. A missing marker, summary key, CSV file or column is an
//! error, never an empty table.

#![allow(dead_code)]

use rollerscrew::params::GRADES;
use rollerscrew::review::{
    Settings, PAPER_SLIDE_CHANGES, PAPER_SPEED_CHANGES, PAPER_TABLE2, PAPER_TABLE3,
};
use serde_json::Value;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Errors are one clear line.
pub type Res<T> = Result<T, String>;

/// A block name and its generated markdown (ending with a newline).
pub type Block = (&'static str, String);

/// Builds every block of one page.
pub type Builder = fn(&Report) -> Res<Vec<Block>>;

/// The pages with generated blocks, relative to the docs directory, and their builders.
///
/// Only run-invariant content is generated: a wall time (`runtime_s`) changes from run to run,
/// so docs/performance.md records its times by hand with the command and date (issue 25 item 1:
/// `cargo run --release -- report` followed by the tests must pass).
pub const PAGES: [(&str, Builder); 1] = [("results.md", results_blocks)];

/// One CSV file of the report (header plus rows; quoted fields as `csv.rs` writes them).
pub struct Csv {
    name: String,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

fn split_csv_line(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

impl Csv {
    /// Parses CSV text; `name` is used in error messages.
    pub fn parse(name: &str, text: &str) -> Res<Csv> {
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header = split_csv_line(lines.next().ok_or_else(|| format!("{name}: empty file"))?);
        let rows: Vec<Vec<String>> = lines.map(split_csv_line).collect();
        for (i, r) in rows.iter().enumerate() {
            if r.len() != header.len() {
                return Err(format!(
                    "{name}: row {} has {} fields, the header {}",
                    i + 2,
                    r.len(),
                    header.len()
                ));
            }
        }
        Ok(Csv {
            name: name.to_string(),
            header,
            rows,
        })
    }

    fn col(&self, c: &str) -> Res<usize> {
        self.header
            .iter()
            .position(|h| h == c)
            .ok_or_else(|| format!("{}: missing column `{c}`", self.name))
    }

    fn text(&self, row: usize, c: &str) -> Res<&str> {
        Ok(&self.rows[row][self.col(c)?])
    }

    fn num(&self, row: usize, c: &str) -> Res<f64> {
        let t = self.text(row, c)?;
        t.trim().parse().map_err(|_| {
            format!(
                "{}: column `{c}`, row {}: `{t}` is not a number",
                self.name,
                row + 2
            )
        })
    }
}

/// A report directory: its `summary.json`, and its CSVs read on demand.
pub struct Report {
    dir: PathBuf,
    summary: Value,
}

impl Report {
    /// Reads `dir/summary.json`.
    pub fn load(dir: &Path) -> Res<Report> {
        let path = dir.join("summary.json");
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let summary = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not JSON: {e}", path.display()))?;
        Ok(Report {
            dir: dir.to_path_buf(),
            summary,
        })
    }

    /// A report from an already parsed summary (CSVs still read from `dir`).
    pub fn from_summary(dir: &Path, summary: Value) -> Report {
        Report {
            dir: dir.to_path_buf(),
            summary,
        }
    }

    /// The summary value at `path` (object keys), or an error naming the missing key.
    pub fn get(&self, path: &[&str]) -> Res<&Value> {
        let mut v = &self.summary;
        for (i, k) in path.iter().enumerate() {
            v = v
                .get(*k)
                .ok_or_else(|| format!("summary.json: missing key `{}`", path[..=i].join(".")))?;
        }
        Ok(v)
    }

    fn num(&self, path: &[&str]) -> Res<f64> {
        self.get(path)?
            .as_f64()
            .ok_or_else(|| format!("summary.json: `{}` is not a number", path.join(".")))
    }

    /// A number or null.
    fn opt(&self, path: &[&str]) -> Res<Option<f64>> {
        let v = self.get(path)?;
        if v.is_null() {
            return Ok(None);
        }
        v.as_f64()
            .map(Some)
            .ok_or_else(|| format!("summary.json: `{}` is not a number or null", path.join(".")))
    }

    /// The object at `path` as (key parsed as a number, value) pairs, sorted by the number.
    fn numeric_map(&self, path: &[&str]) -> Res<Vec<(f64, f64)>> {
        let obj = self
            .get(path)?
            .as_object()
            .ok_or_else(|| format!("summary.json: `{}` is not an object", path.join(".")))?;
        let mut out = Vec::new();
        for (k, v) in obj {
            let x: f64 = k.parse().map_err(|_| {
                format!(
                    "summary.json: key `{k}` of `{}` is not a number",
                    path.join(".")
                )
            })?;
            let y = v
                .as_f64()
                .ok_or_else(|| format!("summary.json: `{}.{k}` is not a number", path.join(".")))?;
            out.push((x, y));
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        if out.is_empty() {
            return Err(format!("summary.json: `{}` is empty", path.join(".")));
        }
        Ok(out)
    }

    fn csv(&self, name: &str) -> Res<Csv> {
        let path = self.dir.join(name);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        Csv::parse(name, &text)
    }
}

/// Shortest decimal form with at most `d` decimals ("0.02", "10", "12.5").
fn short(v: f64, d: usize) -> String {
    let s = format!("{v:.d$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// `sig` significant figures, trailing zeros dropped (frequencies: 19.02, 105.6, 1116).
fn sig(v: f64, sig: i32) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor() as i32;
    let d = (sig - 1 - mag).max(0) as usize;
    short(v, d)
}

/// N/m as N/um with one decimal.
fn num_um(k: f64) -> String {
    format!("{:.1}", k * 1e-6)
}

fn pct(x: f64) -> String {
    format!("{:+.1} %", 100.0 * x)
}

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-300)
}

fn row(cells: &[String]) -> String {
    format!("| {} |\n", cells.join(" | "))
}

fn table(head: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = format!("| {} |\n", head.join(" | "));
    s += &format!("|{}\n", " --- |".repeat(head.len()));
    for r in rows {
        s += &row(r);
    }
    s
}

fn clearance_key(b: f64) -> String {
    format!("{}mm", short(b * 1e3, 6))
}

/// The clearances of the report's Table 2 (`table2` keys), sorted.
fn clearances(r: &Report) -> Res<Vec<(String, f64)>> {
    let t2 = r
        .get(&["table2"])?
        .as_object()
        .ok_or("summary.json: `table2` is not an object")?;
    let mut out = Vec::new();
    for k in t2.keys() {
        out.push((k.clone(), r.num(&["table2", k, "clearance"])?));
    }
    out.sort_by(|a, b| a.1.total_cmp(&b.1));
    if out.is_empty() {
        return Err("summary.json: `table2` is empty".into());
    }
    Ok(out)
}

/// One point of the dynamic-stiffness sweep (`dynamic_stiffness.csv`).
struct Point {
    b: f64,
    f: f64,
    k: f64,
    k_el: f64,
    k_pp: f64,
    phase: f64,
    converged: bool,
    cycles: f64,
}

fn sweep_points(r: &Report) -> Res<Vec<Point>> {
    let c = r.csv("dynamic_stiffness.csv")?;
    let mut out = Vec::new();
    for i in 0..c.rows.len() {
        out.push(Point {
            b: c.num(i, "clearance_m")?,
            f: c.num(i, "f_hz")?,
            k: c.num(i, "k_n_per_m")?,
            k_el: c.num(i, "k_elastic_n_per_m")?,
            k_pp: c.num(i, "k_pp_n_per_m")?,
            phase: c.num(i, "phase_rad")?,
            converged: match c.text(i, "converged")? {
                "true" => true,
                "false" => false,
                t => return Err(format!("dynamic_stiffness.csv: converged `{t}`")),
            },
            cycles: c.num(i, "cycles")?,
        });
    }
    if out.is_empty() {
        return Err("dynamic_stiffness.csv: no points".into());
    }
    Ok(out)
}

fn at<'a>(c: &[&'a Point], f: f64) -> Res<&'a Point> {
    c.iter()
        .copied()
        .find(|p| same(p.f, f))
        .ok_or_else(|| format!("dynamic_stiffness.csv: no point at {f} Hz for every clearance"))
}

fn curve(points: &[Point], b: f64) -> Res<Vec<&Point>> {
    let v: Vec<&Point> = points.iter().filter(|p| same(p.b, b)).collect();
    if v.is_empty() {
        return Err(format!(
            "dynamic_stiffness.csv: no points for clearance {b} m"
        ));
    }
    Ok(v)
}

// ---------------------------------------------------------------- docs/results.md

/// Every block of docs/results.md.
pub fn results_blocks(r: &Report) -> Res<Vec<Block>> {
    Ok(vec![
        ("friction_runs", friction_runs(r)?),
        ("friction_changes", friction_changes(r)?),
        ("table2", table2(r)?),
        ("sweep", sweep(r)?),
        ("modes", modes(r)?),
        ("quasi_static", quasi_static(r)?),
        ("table3", table3(r)?),
    ])
}

/// The friction runs: one line per (speed, slide-roll) pair, response times from summary.json.
fn friction_runs(r: &Report) -> Res<String> {
    let speed = r.numeric_map(&["friction_speed"])?;
    let slide = r.numeric_map(&["friction_slide_roll"])?;
    let c = r.csv("friction_summary.csv")?;
    let p = r.csv("parameters.csv")?;
    let lead_row = (0..p.rows.len())
        .find(|&i| p.text(i, "key").is_ok_and(|k| k == "lead"))
        .ok_or("parameters.csv: no `lead` row")?;
    let lead = p.num(lead_row, "value")?;
    let mut rows = Vec::new();
    let mut seen: Vec<(f64, f64)> = Vec::new();
    for i in 0..c.rows.len() {
        let study = c.text(i, "study")?;
        let omega = c.num(i, "omega_rad_per_s")?;
        let s = c.num(i, "slide_roll")?;
        let (map, x, key) = match study {
            "speed" => (&speed, omega, "friction_speed"),
            "slide_roll" => (&slide, s, "friction_slide_roll"),
            other => return Err(format!("friction_summary.csv: unknown study `{other}`")),
        };
        let t = map
            .iter()
            .find(|(k, _)| same(*k, x))
            .map(|&(_, t)| t)
            .ok_or_else(|| format!("summary.json: `{key}` has no entry for {x}"))?;
        let t_csv = c.num(i, "response_time_s")?;
        if !same(t, t_csv) {
            return Err(format!(
                "friction_summary.csv disagrees with summary.json `{key}.{x}`: {t_csv} against {t}"
            ));
        }
        if seen.iter().any(|&(o, q)| same(o, omega) && same(q, s)) {
            continue; // the slide-roll study repeats the speed study's default point
        }
        seen.push((omega, s));
        let pred = c.num(i, "predicted_response_time_s")?;
        rows.push(vec![
            short(omega, 4),
            short(s, 4),
            format!("{:.2}", s * lead * omega / (2.0 * PI) * 1e3),
            format!("{t:.4}"),
            format!("{pred:.4}"),
            format!("{:.3}", t / pred),
            format!("{:.2}", c.num(i, "steady_friction_n")?),
            format!("{:.2}", c.num(i, "peak_friction_n")?),
        ]);
    }
    Ok(table(
        &[
            "omega_S (rad/s)",
            "s",
            "v_SR (mm/s)",
            "response time (s)",
            "3 mu_c F_nk / (k0 v_SR) (s)",
            "measured / predicted",
            "steady friction (N)",
            "peak friction (N)",
        ],
        &rows,
    ))
}

/// The paper's two reductions per study: first -> middle and middle -> last point.
fn friction_changes(r: &Report) -> Res<String> {
    let speed = r.numeric_map(&["friction_speed"])?;
    let slide = r.numeric_map(&["friction_slide_roll"])?;
    let mut rows = Vec::new();
    for (label, unit, map, paper) in [
        ("speed", " rad/s", &speed, PAPER_SPEED_CHANGES),
        ("slide-roll", "", &slide, PAPER_SLIDE_CHANGES),
    ] {
        if map.len() < 3 {
            return Err(format!(
                "summary.json: the {label} study has {} points, the paper's comparison needs 3",
                map.len()
            ));
        }
        let mid = map.len() / 2;
        for (j, (a, b)) in [(0, mid), (mid, map.len() - 1)].into_iter().enumerate() {
            let (xa, ta) = map[a];
            let (xb, tb) = map[b];
            rows.push(vec![
                format!("{label} {} -> {}{unit}", short(xa, 4), short(xb, 4)),
                format!("{:.0} %", 100.0 * paper[j]),
                format!("**{}**", pct(tb / ta - 1.0)),
                format!(
                    "1 - {}/{} = {}",
                    short(xa, 4),
                    short(xb, 4),
                    pct(xa / xb - 1.0)
                ),
            ]);
        }
    }
    let mut s = table(
        &[
            "change",
            "paper",
            "this model",
            "LuGre prediction (response time proportional to 1 / v_SR)",
        ],
        &rows,
    );
    let steps: Vec<String> = slide
        .windows(2)
        .map(|w| {
            format!(
                "{} -> {} {}",
                short(w[0].0, 4),
                short(w[1].0, 4),
                pct(w[1].1 / w[0].1 - 1.0)
            )
        })
        .collect();
    s += &format!(
        "\nConsecutive steps of the slide-roll study: {}.\n",
        steps.join(", ")
    );
    Ok(s)
}

/// The comparison with the paper's Table 2.
fn table2(r: &Report) -> Res<String> {
    let points = sweep_points(r)?;
    let amplitude = Settings::default().amplitude;
    let k_at_hz = {
        let c = r.csv("table2.csv")?;
        let f = c.num(0, "k_at_f_hz")?;
        for i in 1..c.rows.len() {
            if !same(c.num(i, "k_at_f_hz")?, f) {
                return Err("table2.csv: k_at_f_hz differs between clearances".into());
            }
        }
        f
    };
    let mut rows = Vec::new();
    for (key, b) in clearances(r)? {
        let paper = PAPER_TABLE2
            .iter()
            .find(|p| same(p.0, b))
            .ok_or_else(|| format!("the paper's Table 2 has no clearance {b} m"))?;
        let t = |k: &str| r.num(&["table2", &key, k]);
        let cv = curve(&points, b)?;
        let q0 = cv
            .iter()
            .min_by(|x, y| x.f.total_cmp(&y.f))
            .ok_or("dynamic_stiffness.csv: empty curve")?;
        let f_end = cv.iter().map(|p| p.f).fold(f64::MIN, f64::max);
        let f_last_conv = cv
            .iter()
            .filter(|p| p.converged)
            .map(|p| p.f)
            .fold(f64::MIN, f64::max);
        let max_f = t("max_k_f")?;
        let peak = match r.opt(&["table2", &key, "peak_f"])? {
            Some(f) => format!("{f:.0}"),
            None => format!(
                "null (maximum at {} Hz, {})",
                sig(max_f, 4),
                if same(max_f, f_end) {
                    "the end of the sweep"
                } else if same(max_f, f_last_conv) {
                    "the last converged point"
                } else {
                    "an end of the sweep"
                }
            ),
        };
        rows.push(vec![
            short(b * 1e3, 4),
            format!("{:.0}", paper.1),
            peak,
            format!("{:.1}", paper.2),
            format!("{} at {} Hz", num_um(t("max_k")?), sig(max_f, 4)),
            format!("{} / {}", num_um(q0.k), num_um(q0.k_el)),
            format!("{:.1}", paper.3),
            format!("**{}**", num_um(t("k_500")?)),
            format!("**{}**", num_um(t("k_elastic_500")?)),
            format!("{:.0}", PI * amplitude / (8.0 * b) * 1e-6),
            format!("{:.0}", t("unconverged_points")?),
        ]);
    }
    let fk = sig(k_at_hz, 4);
    let head = [
        "b (mm)".to_string(),
        "paper peak f (Hz)".into(),
        "our `peak_f` (converged points)".into(),
        "paper max k (N/um)".into(),
        "our `max_k` over the converged points (N/um)".into(),
        format!(
            "our quasi-static k / k_elastic at {} Hz (N/um)",
            sig(points.iter().map(|p| p.f).fold(f64::MAX, f64::min), 4)
        ),
        format!("paper k at {fk} Hz (N/um)"),
        format!("our k at {fk} Hz (N/um)"),
        format!("our k_elastic at {fk} Hz (N/um)"),
        "gap cap pi F0/(8b) (N/um)".into(),
        "points left out (cycle limit)".into(),
    ];
    let head: Vec<&str> = head.iter().map(String::as_str).collect();
    Ok(table(&head, &rows))
}

/// Every point of the sweep, all clearances side by side, and the cycle-limit points.
fn sweep(r: &Report) -> Res<String> {
    let points = sweep_points(r)?;
    let cl = clearances(r)?;
    let b_default = r.num(&["clearance"])?;
    let curves: Vec<Vec<&Point>> = cl
        .iter()
        .map(|(_, b)| curve(&points, *b))
        .collect::<Res<_>>()?;
    let default = cl
        .iter()
        .position(|(_, b)| same(*b, b_default))
        .ok_or_else(|| {
            format!("summary.json: the run's clearance {b_default} m is not one of `table2`")
        })?;
    let mut freqs: Vec<f64> = curves[0].iter().map(|p| p.f).collect();
    freqs.sort_by(f64::total_cmp);
    let star = |p: &Point, v: f64| format!("{}{}", num_um(v), if p.converged { "" } else { "*" });
    let mut rows = Vec::new();
    for &f in &freqs {
        let mut cells = vec![sig(f, 4)];
        for pick in [
            (|p: &Point| p.k) as fn(&Point) -> f64,
            |p| p.k_el,
            |p| p.k_pp,
        ] {
            for c in &curves {
                let p = at(c, f)?;
                cells.push(star(p, pick(p)));
            }
        }
        cells.push(format!("{:.3}", at(&curves[default], f)?.phase));
        rows.push(cells);
    }
    let mm: Vec<String> = cl.iter().map(|(_, b)| short(b * 1e3, 4)).collect();
    let mut head = vec!["f (Hz)".to_string()];
    for q in ["k", "k_el", "k_pp"] {
        for m in &mm {
            head.push(format!("{q} {m}"));
        }
    }
    head.push(format!("phase at {} mm (rad)", mm[default]));
    let head: Vec<&str> = head.iter().map(String::as_str).collect();
    let mut s = table(&head, &rows);
    let limit: Vec<&Point> = points.iter().filter(|p| !p.converged).collect();
    let conv: Vec<f64> = points
        .iter()
        .filter(|p| p.converged)
        .map(|p| p.cycles)
        .collect();
    let (lo, hi) = conv
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &c| (a.min(c), b.max(c)));
    s += "\n";
    if limit.is_empty() {
        s += "Every point converged";
    } else {
        let list: Vec<String> = limit
            .iter()
            .map(|p| format!("{} Hz at b = {} mm", sig(p.f, 4), short(p.b * 1e3, 4)))
            .collect();
        let axial = r.opt(&["first_axial_mode", "f"]).ok().flatten();
        let _ = write!(
            s,
            "Points that hit their cycle limit (`*`, 14 ringing decays of the held screw, docs/model.md A17): {}{}. The other points converged",
            list.join(", "),
            match axial {
                Some(fa) if limit.iter().all(|p| p.f > fa) =>
                    format!(", all above the first axial mode ({} Hz)", sig(fa, 4)),
                _ => String::new(),
            }
        );
    }
    if conv.is_empty() {
        s += ".\n";
    } else {
        let _ = writeln!(s, ", in {lo:.0} to {hi:.0} cycles.");
    }
    Ok(s)
}

/// The quasi-static check below the first mode: 1/k = 1/k_elastic + 8b/(pi F0).
fn quasi_static(r: &Report) -> Res<String> {
    let points = sweep_points(r)?;
    let amplitude = Settings::default().amplitude;
    let mut rows = Vec::new();
    let mut f0 = f64::NAN;
    for (_, b) in clearances(r)? {
        let cv = curve(&points, b)?;
        let q = cv
            .iter()
            .min_by(|x, y| x.f.total_cmp(&y.f))
            .ok_or("dynamic_stiffness.csv: empty curve")?;
        f0 = q.f;
        let pred = 1.0 / (1.0 / q.k_el + 8.0 * b / (PI * amplitude));
        rows.push(vec![
            short(b * 1e3, 4),
            num_um(q.k_el),
            num_um(pred),
            num_um(q.k),
            format!("{:+.2} %", 100.0 * (q.k / pred - 1.0)),
            format!("{:.0}", PI * amplitude / (8.0 * b) * 1e-6),
        ]);
    }
    let fs = sig(f0, 4);
    let head = [
        "b (mm)".to_string(),
        format!("k_elastic at {fs} Hz (N/um)"),
        "predicted k = 1/(1/k_elastic + 8b/(pi F0)) (N/um)".into(),
        format!("simulated k at {fs} Hz (N/um)"),
        "simulated / predicted - 1".into(),
        "gap cap pi F0/(8b) (N/um)".into(),
    ];
    let head: Vec<&str> = head.iter().map(String::as_str).collect();
    Ok(table(&head, &rows))
}

/// The lowest modes of the linearisation at the report's operating point.
fn modes(r: &Report) -> Res<String> {
    let list = r
        .get(&["modes"])?
        .as_array()
        .ok_or("summary.json: `modes` is not an array")?;
    if list.is_empty() {
        return Err("summary.json: `modes` is empty".into());
    }
    let axial = r.opt(&["first_axial_mode", "f"])?;
    let c = r.csv("modes.csv")?;
    let mut rows = Vec::new();
    for (i, m) in list.iter().enumerate() {
        let f = m
            .get("f")
            .and_then(Value::as_f64)
            .ok_or_else(|| format!("summary.json: missing key `modes.{i}.f`"))?;
        let zeta = m
            .get("zeta")
            .and_then(Value::as_f64)
            .ok_or_else(|| format!("summary.json: missing key `modes.{i}.zeta`"))?;
        if i >= c.rows.len() || !same(c.num(i, "f_hz")?, f) {
            return Err(format!(
                "modes.csv disagrees with summary.json `modes.{i}.f` = {f}"
            ));
        }
        let mut states = c.text(i, "dominant_states")?.to_string();
        if axial.is_some_and(|a| same(a, f)) {
            states += " (first axial mode)";
        }
        rows.push(vec![
            format!("{}", i + 1),
            format!("{f:.0}"),
            format!("{zeta:.3}"),
            states,
        ]);
    }
    let mut s = format!(
        "Modes of the linearisation at a mean load of {:.0} N (`summary.json` `modes`, \
         `first_axial_mode`; states from `modes.csv`):\n\n",
        r.num(&["operating_load"])?
    );
    s += &table(&["mode", "f (Hz)", "zeta", "dominant states"], &rows);
    Ok(s)
}

/// The comparison with the paper's Table 3.
fn table3(r: &Report) -> Res<String> {
    let c = r.csv("machining_errors.csv")?;
    let mut rows = Vec::new();
    let mut delta: Vec<(f64, f64)> = Vec::new();
    for (g, &(grade, _)) in GRADES.iter().enumerate() {
        let loads = r
            .get(&["table3", grade])?
            .as_object()
            .ok_or_else(|| format!("summary.json: `table3.{grade}` is not an object"))?;
        let mut keys: Vec<(f64, String)> = loads
            .keys()
            .map(|k| {
                k.parse::<f64>()
                    .map(|x| (x, k.clone()))
                    .map_err(|_| format!("summary.json: load key `{k}` is not a number"))
            })
            .collect::<Res<_>>()?;
        keys.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (j, (load, k)) in keys.iter().enumerate() {
            let v = |q: &str| r.num(&["table3", grade, k, q]);
            let sd = v("sd")?;
            let dm = v("delta_max")?;
            let mean = v("ratio_mean")?;
            let paper = PAPER_TABLE3
                .iter()
                .find(|p| same(p.0, *load))
                .map(|p| p.1[g])
                .ok_or_else(|| format!("the paper's Table 3 has no load {load} N"))?;
            let i = (0..c.rows.len())
                .find(|&i| {
                    c.text(i, "grade").is_ok_and(|x| x == grade)
                        && c.num(i, "load_n").is_ok_and(|x| same(x, *load))
                })
                .ok_or_else(|| format!("machining_errors.csv: no row for {grade} at {load} N"))?;
            if !same(c.num(i, "ratio_mean")?, mean) {
                return Err(format!(
                    "machining_errors.csv disagrees with summary.json `table3.{grade}.{k}`"
                ));
            }
            if !delta.iter().any(|d| same(d.0, *load)) {
                delta.push((*load, dm));
            }
            rows.push(vec![
                if j == 0 {
                    format!("{grade} ({} um)", short(sd * 1e6, 3))
                } else {
                    grade.to_string()
                },
                format!("{load:.0}"),
                format!("{paper}"),
                format!("**{mean:.3}**"),
                format!("{:.3} - {:.3}", v("ratio_p05")?, v("ratio_p95")?),
                format!("{:.3}", c.num(i, "ratio_min")?),
                format!("{:.2}", 1.0 + 2.7 * sd / dm),
                format!("{:.2}", (paper - 1.0) / (mean - 1.0)),
            ]);
        }
    }
    delta.sort_by(|a, b| a.0.total_cmp(&b.0));
    let dm: Vec<String> = delta.iter().map(|d| format!("{:.3}", d.1 * 1e6)).collect();
    let ld: Vec<String> = delta.iter().map(|d| short(d.0 / 1e3, 3)).collect();
    let mut s = format!(
        "delta_max (no errors) = {} um at {} kN.\n\n",
        dm.join(", "),
        ld.join(", ")
    );
    s += &table(
        &[
            "grade (S_d)",
            "load (N)",
            "paper",
            "mean (this model)",
            "5-95 % band",
            "smallest draw",
            "estimate 1 + 2.7 S_d / delta_max",
            "(paper - 1) / (mean - 1)",
        ],
        &rows,
    );
    Ok(s)
}

// ---------------------------------------------------------------- splicing and writing

fn begin(name: &str) -> String {
    format!("<!-- BEGIN GENERATED: {name} -->")
}

fn end(name: &str) -> String {
    format!("<!-- END GENERATED: {name} -->")
}

/// `text` with every block replaced between its markers. Errors when a block's markers are
/// missing, repeated or out of order, or when the text has a marker no block fills.
pub fn splice(file: &str, text: &str, blocks: &[Block]) -> Res<String> {
    let mut out = text.to_string();
    for (name, content) in blocks {
        let (b, e) = (begin(name), end(name));
        let bi = out
            .find(&b)
            .ok_or_else(|| format!("{file}: missing marker `{b}`"))?;
        if out[bi + b.len()..].contains(&b) {
            return Err(format!("{file}: marker `{b}` appears twice"));
        }
        let ei = out[bi..]
            .find(&e)
            .map(|i| bi + i)
            .ok_or_else(|| format!("{file}: missing marker `{e}` after `{b}`"))?;
        let new = format!("{b}\n{content}{e}");
        out.replace_range(bi..ei + e.len(), &new);
    }
    let mut rest = out.as_str();
    while let Some(i) = rest.find("<!-- BEGIN GENERATED: ") {
        let tail = &rest[i + "<!-- BEGIN GENERATED: ".len()..];
        let name = tail.split(" -->").next().unwrap_or("").trim();
        if !blocks.iter().any(|(n, _)| *n == name) {
            return Err(format!("{file}: no generator for block `{name}`"));
        }
        rest = tail;
    }
    Ok(out)
}

/// The new text of every page: (path, current text, new text).
pub fn render(report_dir: &Path, docs_dir: &Path) -> Res<Vec<(PathBuf, String, String)>> {
    let r = Report::load(report_dir)?;
    let mut out = Vec::new();
    for (page, build) in PAGES {
        let path = docs_dir.join(page);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let blocks = build(&r)?;
        let new = splice(&format!("docs/{page}"), &text, &blocks)?;
        out.push((path, text, new));
    }
    Ok(out)
}

/// The pages whose text differs from what [`render`] would write.
pub fn check(report_dir: &Path, docs_dir: &Path) -> Res<Vec<PathBuf>> {
    Ok(render(report_dir, docs_dir)?
        .into_iter()
        .filter(|(_, old, new)| old != new)
        .map(|(p, _, _)| p)
        .collect())
}

/// Writes `text` to `path` atomically: a temporary file beside it, synced, then renamed over it.
pub fn write_atomic(path: &Path, text: &str) -> Res<()> {
    use std::io::Write;
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| format!("{}: not a file path", path.display()))?
        .to_string_lossy();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let res = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(format!("cannot write {}: {e}", path.display()));
    }
    Ok(())
}

/// Rewrites every page whose generated blocks changed; returns the pages written.
pub fn update(report_dir: &Path, docs_dir: &Path) -> Res<Vec<PathBuf>> {
    let mut written = Vec::new();
    for (path, old, new) in render(report_dir, docs_dir)? {
        if old != new {
            write_atomic(&path, &new)?;
            written.push(path);
        }
    }
    Ok(written)
}

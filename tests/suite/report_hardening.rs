//! Issue 6 and 7 acceptance for the report: an interrupted run leaves the previous report
//! intact; the same seed gives byte-identical CSV and JSON across runs and thread counts; the
//! page renders in headless chromium with every image loaded and every table present.

use crate::common::default_report;
use crate::common::page_settings;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rollerscrew-hard-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch directory");
    d
}

fn report_cmd(out: &Path, threads: usize) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rollerscrew"));
    // --no-cache: a one-thread run must compute, not read the two-thread run's result.
    cmd.arg("report")
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .arg("--no-cache");
    cmd.env("RAYON_NUM_THREADS", threads.to_string());
    cmd
}

/// Every file of `dir` with its exact bytes.
fn raw_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (
                p.file_name().unwrap().to_string_lossy().to_string(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

/// Every file of `dir` with its bytes (summary.json without its wall-clock `runtime_s`).
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut m = BTreeMap::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let mut bytes = std::fs::read(&p).unwrap();
        if name == "summary.json" {
            let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            v.as_object_mut().unwrap().remove("runtime_s");
            bytes = serde_json::to_vec(&v).unwrap();
        }
        if name == "index.html" {
            // The page prints the run time; drop lines that mention it.
            let text = String::from_utf8_lossy(&bytes);
            bytes = text
                .lines()
                .filter(|l| !l.contains("runtime") && !l.contains("wall"))
                .collect::<Vec<_>>()
                .join("\n")
                .into_bytes();
        }
        m.insert(name, bytes);
    }
    m
}

#[test]
fn interrupted_report_leaves_the_previous_report_intact_and_runs_are_deterministic() {
    let root = scratch("interrupt");
    let out = root.join("rep");
    // The previous report: a copy of the shared default report (two threads).
    default_report::copy_to(&out);
    let before = snapshot(&out);
    assert!(before.contains_key("index.html") && before.contains_key("summary.json"));
    let raw_before = raw_files(&out);
    // Kill runs at several points of their progress; the old report must survive each.
    for delay_ms in [200u64, 800, 1600] {
        let mut child = report_cmd(&out, 2)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        let finished = child.try_wait().unwrap().is_some();
        let _ = child.kill();
        let _ = child.wait();
        if finished {
            continue; // too fast to interrupt on this machine: nothing to check for this delay
        }
        let now = raw_files(&out);
        assert_eq!(
            now, raw_before,
            "report changed by a run killed after {delay_ms} ms"
        );
    }
    // Determinism: the campaign run in a one-thread pool over the old report gives the bytes of
    // the same campaign run in a two-thread pool into another directory. Reduced sizes that
    // still run the parallel sections (stiffness points, four harmonic-balance points per
    // clearance, error draws, tornado, optimiser): issue 25 item 8, the one-thread default
    // report was 156 s of the suite. The robust draws are left out here: their order and
    // thread independence is checked through `robust` with 1 and 2 threads and 1, 2 and 7
    // shards (tests/suite/shards.rs): every robust draw is a function of (seed, stream) alone,
    // collected in stream order (robust/mod.rs), in the command and in the grade table alike.
    let p = rollerscrew::params::Params::resolve(rollerscrew::params::Inputs::default())
        .expect("default");
    let settings = rollerscrew::review::Settings {
        frf_max_points: 4,
        ..page_settings::page_settings(&p)
    };
    let pb = indicatif::ProgressBar::hidden();
    let in_pool = |threads: usize, dir: &Path| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool")
            .install(|| rollerscrew::report::generate(&p, &settings, dir, &pb))
            .expect("reduced report")
    };
    let two = root.join("two");
    in_pool(2, &two);
    let s1 = in_pool(1, &out);
    assert!(
        s1["frf"]["clearances"]
            .as_array()
            .is_some_and(|c| !c.is_empty()),
        "the reduced campaign runs the frequency-domain section: {s1}"
    );
    assert_eq!(snapshot(&out), snapshot(&two), "1 and 2 threads differ");
    assert_ne!(snapshot(&out), before, "the old report was replaced");
    let _ = std::fs::remove_dir_all(&two);
    // The killed runs' staging directories are cleaned up by the next run.
    let litter: Vec<String> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("rep.tmp-") || n.starts_with("rep.old-"))
        .collect();
    assert!(litter.is_empty(), "left behind: {litter:?}");
    let _ = std::fs::remove_dir_all(&root);
}

fn chromium() -> Option<PathBuf> {
    [
        "/usr/bin/chromium",
        "/usr/bin/chromium-browser",
        "/usr/bin/google-chrome",
    ]
    .iter()
    .map(PathBuf::from)
    .find(|p| p.exists())
}

#[test]
fn index_renders_in_headless_chromium_with_every_image_and_table() {
    let Some(browser) = chromium() else {
        assert!(
            std::env::var_os("CI").is_none(),
            "chromium is required under CI (.ci/run installs it)"
        );
        eprintln!("chromium not installed: the browser check did not run (it runs under CI)");
        return;
    };
    let root = scratch("chromium");
    let out = root.join("rep");
    default_report::copy_to(&out);
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let tables = html.matches("<table").count();
    assert!(tables >= 3, "the page has {tables} tables");
    // A copy of the page with a probe that reports, after load, how many images loaded and
    // how many tables the browser's DOM holds.
    let probe = r#"<script>window.addEventListener('load', () => {
  const imgs = Array.from(document.images);
  const ok = imgs.filter(i => i.complete && i.naturalWidth > 0).length;
  const t = document.querySelectorAll('table').length;
  const p = document.createElement('pre'); p.id = 'probe';
  p.textContent = `PROBE images=${imgs.length} loaded=${ok} tables=${t}`;
  document.body.appendChild(p);
});</script></body>"#;
    let probed = html.replacen("</body>", probe, 1);
    std::fs::write(out.join("probe.html"), probed).unwrap();
    let profile = root.join("profile");
    let o = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--allow-file-access-from-files",
            "--virtual-time-budget=10000",
            "--dump-dom",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("file://{}", out.join("probe.html").display()))
        .output()
        .expect("chromium runs");
    let dom = String::from_utf8_lossy(&o.stdout);
    let line = dom
        .lines()
        .find(|l| l.contains("<pre id=\"probe\">PROBE images="))
        .unwrap_or_else(|| {
            panic!(
                "no probe output; stderr: {}",
                String::from_utf8_lossy(&o.stderr)
            )
        });
    let num = |key: &str| -> usize {
        let i = line.find(key).unwrap() + key.len();
        line[i..]
            .chars()
            .take_while(|c| c.is_ascii_digit())
            .collect::<String>()
            .parse()
            .unwrap()
    };
    let (imgs, loaded, dom_tables) = (num("images="), num("loaded="), num("tables="));
    assert!(imgs >= 10, "{imgs} images on the page");
    assert_eq!(loaded, imgs, "images that failed to load: {line}");
    assert_eq!(dom_tables, tables, "tables in the DOM: {line}");
    let _ = std::fs::remove_dir_all(&root);
}

/// The page's run time "in X s (wall)" with X written out as `X`.
fn without_runtime(html: &str) -> String {
    let end = html
        .find(" s (wall)")
        .expect("the page states its run time");
    let start = html[..end].rfind("in ").expect("\"in X s (wall)\"") + 3;
    format!("{}X{}", &html[..start], &html[end..])
}

/// The result cache (issue 27 item 5): the shared default report was computed and stored in a
/// fresh cache; a second report of the same inputs and program comes from there, says so, and
/// is byte-identical apart from its own run time, including the figures and every CSV.
#[test]
fn a_repeated_report_comes_from_the_cache_byte_identical_but_for_its_run_time() {
    let computed = crate::common::default_report::path();
    let out = scratch("cached");
    let o = Command::new(env!("CARGO_BIN_EXE_rollerscrew"))
        .arg("report")
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .env("RAYON_NUM_THREADS", "2")
        .env(
            "ROLLERSCREW_CACHE_DIR",
            crate::common::default_report::cache_dir(),
        )
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("report from the result cache"), "{stderr}");
    let (a, b) = (raw_files(computed), raw_files(&out));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the same files"
    );
    for (name, bytes) in &a {
        match name.as_str() {
            "summary.json" => {
                let strip = |x: &[u8]| {
                    let mut v: serde_json::Value = serde_json::from_slice(x).unwrap();
                    assert!(v["runtime_s"].as_f64().is_some());
                    v.as_object_mut().unwrap().remove("runtime_s");
                    v
                };
                assert_eq!(strip(bytes), strip(&b[name]));
            }
            "index.html" => assert_eq!(
                without_runtime(&String::from_utf8_lossy(bytes)),
                without_runtime(&String::from_utf8_lossy(&b[name]))
            ),
            _ => assert!(bytes == &b[name], "{name} differs"),
        }
    }
    std::fs::remove_dir_all(&out).ok();
}

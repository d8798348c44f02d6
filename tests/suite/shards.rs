//! Shardable runs (issue 14, docs/cluster.md): the same seed gives the same JSON with 1 or 2
//! threads and with 1, 2 or 7 shards merged; bad shard, part and robust inputs exit 2 with one
//! line and merge nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin(args: &[&str], threads: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rollerscrew"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("run rollerscrew")
}

fn ok(args: &[&str], threads: &str) -> Vec<u8> {
    let o = bin(args, threads);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o.stdout
}

/// Asserts exit 2 with one stderr line containing `needle`, and nothing on stdout.
fn bad(args: &[&str], needle: &str) {
    let o = bin(args, "2");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(o.stdout.is_empty(), "{args:?}");
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rollerscrew-shards-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `args` as `n` shards written with `--part`, then merges them (in reverse order).
fn sharded(dir: &Path, tag: &str, args: &[&str], n: usize, threads: &str) -> Vec<u8> {
    let mut files = Vec::new();
    for i in 0..n {
        let f = dir.join(format!("{tag}-{i}.json"));
        let shard = format!("{i}/{n}");
        let mut a: Vec<&str> = args.to_vec();
        a.extend(["--shard", &shard, "--part", f.to_str().unwrap()]);
        ok(&a, threads);
        files.push(f.to_str().unwrap().to_string());
    }
    files.reverse();
    let mut m = vec!["merge"];
    m.extend(files.iter().map(String::as_str));
    m.push("--json");
    ok(&m, threads)
}

/// The robust runs below check that shards and threads give the same bytes: the one-point band.
const CHEAP: &str = crate::common::ONE_BAND_POINT;

const ROBUST: &[&str] = &["--config", CHEAP, "robust", "--samples", "100", "--json"];

#[test]
fn robust_is_identical_over_threads_and_shards() {
    let dir = scratch("robust");
    let one = ok(ROBUST, "1");
    assert_eq!(one, ok(ROBUST, "2"), "1 vs 2 threads");
    for n in [1, 2, 7] {
        let merged = sharded(&dir, &format!("r{n}"), ROBUST, n, "2");
        assert_eq!(
            String::from_utf8_lossy(&merged),
            String::from_utf8_lossy(&one),
            "{n} shards merged"
        );
    }
    // --part leaves no temporary file beside the parts.
    for e in std::fs::read_dir(&dir).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(name.ends_with(".json"), "left behind: {name}");
    }
    // --out writes one CSV row per draw and leaves the JSON unchanged.
    let csv = dir.join("draws.csv");
    let mut a = ROBUST.to_vec();
    a.extend(["--out", csv.to_str().unwrap()]);
    assert_eq!(ok(&a, "2"), one, "--out changes the JSON");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 101, "header and 100 draws");
    assert!(text.starts_with("draw,static_stiffness,band_stiffness,"));
    std::fs::remove_file(&csv).unwrap();
    // A part on stdout (no --part) merges as well.
    let p0 = ok(
        &[
            "--config",
            CHEAP,
            "robust",
            "--samples",
            "100",
            "--shard",
            "0/1",
            "--json",
        ],
        "2",
    );
    let f = dir.join("stdout-part.json");
    std::fs::write(&f, p0).unwrap();
    assert_eq!(ok(&["merge", f.to_str().unwrap(), "--json"], "1"), one);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn errors_and_stiffness_shards_merge_identical() {
    let dir = scratch("other");
    let errors = ["errors", "--load", "1000", "--samples", "40", "--json"];
    let whole = ok(&errors, "2");
    assert_eq!(sharded(&dir, "e", &errors, 3, "1"), whole);
    let stiffness = [
        "stiffness",
        "--freqs",
        "50,200,800",
        "--amplitude",
        "16000",
        "--json",
    ];
    let whole = ok(&stiffness, "2");
    assert_eq!(sharded(&dir, "s", &stiffness, 2, "2"), whole);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_shards_parts_and_claims_exit_2() {
    let dir = scratch("bad");
    bad(
        &["robust", "--samples", "100", "--shard", "2/2", "--json"],
        "--shard",
    );
    bad(
        &["robust", "--samples", "100", "--shard", "x", "--json"],
        "--shard",
    );
    bad(&["robust", "--samples", "50", "--json"], "--samples");
    bad(
        &["robust", "--samples", "100", "--part", "p.json", "--json"],
        "--part",
    );
    bad(
        &[
            "stiffness",
            "--freqs",
            "50,200",
            "--amplitude",
            "1000",
            "--shard",
            "0/3",
            "--json",
        ],
        "--shard",
    );
    bad(
        &["optimise", "--robust", "--quantile", "0", "--json"],
        "--quantile",
    );
    bad(
        &["optimise", "--robust", "--quantile", "0.6", "--json"],
        "--quantile",
    );
    bad(
        &["optimise", "--robust", "--samples", "99", "--json"],
        "--samples",
    );
    bad(&["optimise", "--quantile", "0.1", "--json"], "--robust");
    // Parts of different runs, a missing and a duplicate shard.
    let part = |tag: &str, seed: &str, shard: &str| {
        let f = dir.join(format!("{tag}.json"));
        ok(
            &[
                "errors",
                "--load",
                "1000",
                "--samples",
                "20",
                "--seed",
                seed,
                "--shard",
                shard,
                "--part",
                f.to_str().unwrap(),
                "--json",
            ],
            "2",
        );
        f.to_str().unwrap().to_string()
    };
    let a0 = part("a0", "1", "0/2");
    let a1 = part("a1", "1", "1/2");
    let b1 = part("b1", "2", "1/2");
    let c1 = part("c1", "1", "1/3");
    bad(&["merge", &a0, &b1, "--json"], "another run");
    bad(&["merge", &a0, &c1, "--json"], "another run");
    bad(&["merge", &a0, "--json"], "missing");
    bad(&["merge", &a0, &a0, &a1, "--json"], "twice");
    std::fs::write(dir.join("junk.json"), "{\"half\": ").unwrap();
    bad(
        &["merge", dir.join("junk.json").to_str().unwrap(), "--json"],
        "part",
    );
    assert!(bin(&["merge", &a0, &a1, "--json"], "2").status.success());
    let _ = std::fs::remove_dir_all(&dir);
}

//! A study on a real Slurm: 4 array shards and the dependent merge job through
//! `tumbleweed study slurm --submit`, checked against the single-machine run byte for byte.
//! Needs `sbatch` and a running cluster (`.ci/services-slurm.sh start` makes one on
//! localhost); without them it prints why it skipped, unless TUMBLEWEED_REQUIRE_SERVICES=1.

mod common;

use common::skip;
use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

/// The Slurm config to use: `.ci/services-slurm.sh`'s, else the environment's.
fn slurm_conf() -> Option<PathBuf> {
    let dir =
        std::env::var("TUMBLEWEED_SLURM_DIR").unwrap_or_else(|_| "/tmp/tumbleweed-slurm".into());
    let ours = PathBuf::from(dir).join("slurm.conf");
    if ours.exists() {
        return Some(ours);
    }
    std::env::var("SLURM_CONF").ok().map(PathBuf::from)
}

#[test]
fn slurm_array_shards_merge_to_the_single_machine_result() {
    const T: &str = "slurm_array_shards_merge_to_the_single_machine_result";
    if Command::new("sbatch").arg("--version").output().is_err() {
        return skip(T, "no sbatch on PATH (run .ci/services-slurm.sh start)");
    }
    let Some(conf) = slurm_conf() else {
        return skip(T, "no Slurm config (run .ci/services-slurm.sh start)");
    };
    let sinfo = Command::new("sinfo")
        .env("SLURM_CONF", &conf)
        .args(["-h", "-o", "%t"])
        .output();
    match sinfo {
        Ok(o) if o.status.success() && !o.stdout.is_empty() => {}
        _ => {
            return skip(
                T,
                "no Slurm controller answers (run .ci/services-slurm.sh start)",
            )
        }
    }
    let exe = env!("CARGO_BIN_EXE_tumbleweed");
    let tmp = tempfile::tempdir().unwrap();
    let study = tmp.path().join("s.toml");
    std::fs::write(
        &study,
        "scenario = \"crater\"\nduration = 0.5\ndesign = \"sobol\"\nruns = 40\nseed = 3\n\
         [factors]\n\"rover.m_payload\" = { uniform = [5.0, 15.0] }\n\
         \"environment.wind_direction_deg\" = { uniform = [-30.0, 30.0] }\n",
    )
    .unwrap();
    let whole = tmp.path().join("whole");
    let o = Command::new(exe)
        .args([
            "study",
            "run",
            study.to_str().unwrap(),
            "--out",
            whole.to_str().unwrap(),
            "--quiet",
            "--no-report",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let sharded = tmp.path().join("sharded");
    let o = Command::new(exe)
        .env("SLURM_CONF", &conf)
        .args([
            "study",
            "slurm",
            study.to_str().unwrap(),
            "--shards",
            "4",
            "--out",
            sharded.to_str().unwrap(),
            "--submit",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("submitted array job"), "{stdout}");

    // The merge job renames results.csv into place last of all (bounded wait).
    let started = Instant::now();
    let merged = sharded.join("results.csv");
    while !merged.exists() {
        if started.elapsed() > Duration::from_secs(180) {
            let squeue = Command::new("squeue")
                .env("SLURM_CONF", &conf)
                .output()
                .unwrap();
            let logs: Vec<String> = std::fs::read_dir(sharded.join("slurm"))
                .map(|d| {
                    d.flatten()
                        .map(|e| {
                            format!(
                                "{}:\n{}",
                                e.path().display(),
                                std::fs::read_to_string(e.path()).unwrap_or_default()
                            )
                        })
                        .collect()
                })
                .unwrap_or_default();
            panic!(
                "no merged result after 180 s\n{}\n{}",
                String::from_utf8_lossy(&squeue.stdout),
                logs.join("\n")
            );
        }
        std::thread::sleep(Duration::from_millis(500));
    }
    for f in ["results.parquet", "results.csv"] {
        assert_eq!(
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(sharded.join(f)).unwrap(),
            "{f}: Slurm's merge is the single-machine result"
        );
    }
    let logs = std::fs::read_dir(sharded.join("slurm")).unwrap().count();
    assert!(logs >= 2 + 4, "two scripts and four shard logs at least");
}

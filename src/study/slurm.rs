//! `study slurm`: a Slurm array job with one task per shard (each `study run --shard` from
//! `SLURM_ARRAY_TASK_ID`/`SLURM_ARRAY_TASK_COUNT`), and a merge job that runs once every task
//! has succeeded (`--dependency=afterok`).

use std::path::{Path, PathBuf};
use std::process::Command;

/// What to write.
#[derive(Debug, Clone)]
pub struct Options {
    pub shards: u64,
    pub out: PathBuf,
    pub cpus: u32,
    /// Extra `#SBATCH` options.
    pub sbatch: Vec<String>,
    pub submit: bool,
    /// The study's runs (more shards than runs leaves some empty, which is allowed).
    pub runs: u64,
}

fn absolute(path: &Path) -> Result<PathBuf, String> {
    std::path::absolute(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Quotes a word for bash.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// The two scripts' texts: (array job, merge job).
pub fn scripts(exe: &Path, study: &Path, o: &Options) -> (String, String) {
    let out = o.out.display().to_string();
    let logs = o.out.join("slurm");
    let extra: String = o.sbatch.iter().map(|s| format!("#SBATCH {s}\n")).collect();
    let name = study
        .file_stem()
        .map_or("study".into(), |s| s.to_string_lossy().into_owned());
    let array = format!(
        "#!/bin/bash\n\
         # Written by `tumbleweed study slurm`: shard $SLURM_ARRAY_TASK_ID of {n} of {study}.\n\
         #SBATCH --job-name=tw-{name}\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --output={logs}/shard-%a.log\n\
         {extra}\
         set -e\n\
         # The shard comes from SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT; --resume completes a\n\
         # requeued task without running anything twice.\n\
         exec {exe} study run {study_q} --out {out_q} --jobs {cpus} --resume --no-report\n",
        n = o.shards,
        study = study.display(),
        last = o.shards - 1,
        cpus = o.cpus,
        logs = logs.display(),
        exe = quote(&exe.display().to_string()),
        study_q = quote(&study.display().to_string()),
        out_q = quote(&out),
    );
    let merge = format!(
        "#!/bin/bash\n\
         # Written by `tumbleweed study slurm`: merges the {n} shards of {study} (submitted with\n\
         # --dependency=afterok on the array job).\n\
         #SBATCH --job-name=tw-{name}-merge\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={logs}/merge.log\n\
         {extra}\
         set -e\n\
         exec {exe} study merge {out_q}\n",
        n = o.shards,
        study = study.display(),
        logs = logs.display(),
        exe = quote(&exe.display().to_string()),
        out_q = quote(&out),
    );
    (array, merge)
}

/// Writes the scripts into `OUT/slurm/` and, with `submit`, submits them.
pub fn run(study: &Path, o: &Options) -> Result<(), crate::commands::Error> {
    let study = absolute(study)?;
    let o = Options {
        out: absolute(&o.out)?,
        ..o.clone()
    };
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this program: {e}"))?;
    let dir = o.out.join("slurm");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let (array, merge) = scripts(&exe, &study, &o);
    let array_path = dir.join("shards.sbatch");
    let merge_path = dir.join("merge.sbatch");
    for (path, text) in [(&array_path, &array), (&merge_path, &merge)] {
        crate::output::write_atomic(path, |f| f.write_all(text.as_bytes()))
            .map_err(|e| e.to_string())?;
    }
    if o.shards > o.runs {
        eprintln!(
            "note: {} shards for {} runs: {} shards will have no runs",
            o.shards,
            o.runs,
            o.shards - o.runs
        );
    }
    if !o.submit {
        println!(
            "wrote {} and {}",
            array_path.display(),
            merge_path.display()
        );
        println!(
            "submit with: id=$(sbatch --parsable {}) && sbatch --dependency=afterok:$id {}",
            array_path.display(),
            merge_path.display()
        );
        return Ok(());
    }
    let sbatch = |args: &[&str]| -> Result<String, String> {
        let output = Command::new("sbatch")
            .args(args)
            .output()
            .map_err(|e| format!("cannot run sbatch: {e}"))?;
        if !output.status.success() {
            return Err(format!(
                "sbatch {} failed: {}",
                args.join(" "),
                String::from_utf8_lossy(&output.stderr).trim()
            ));
        }
        // --parsable prints `ID` or `ID;CLUSTER`.
        let text = String::from_utf8_lossy(&output.stdout);
        Ok(text.trim().split(';').next().unwrap_or("").to_owned())
    };
    let array_id = sbatch(&["--parsable", &array_path.display().to_string()])?;
    let merge_id = sbatch(&[
        "--parsable",
        &format!("--dependency=afterok:{array_id}"),
        &merge_path.display().to_string(),
    ])?;
    println!(
        "submitted array job {array_id} ({} shards) and merge job {merge_id}",
        o.shards
    );
    println!("results: {}", o.out.join("results.parquet").display());
    Ok(())
}

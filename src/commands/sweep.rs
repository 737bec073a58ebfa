//! `tumbleweed sweep`: a scenario run over every combination of values of some of its keys
//! (payload mass, damping, wind, surface parameters, initial speed…), the runs spread over the
//! machine's cores. It is the quick form of a grid study (`tumbleweed study run`), on the same
//! machinery: `results.parquet` and `results.csv` with a `run` column, one column per varied
//! key, then the run's results.

use super::{study, Error, SweepArgs};
use crate::scenario::{self, Origin, ScenarioError};
use crate::study::exec::ProgressMode;
use crate::study::factor::{Dist, Factor};
use crate::study::Study;
use std::path::Path;

/// One varied key and its values.
#[derive(Debug, Clone, PartialEq)]
struct Axis {
    key: String,
    values: Vec<f64>,
    option: String,
}

/// Parses `KEY=START:STOP:COUNT` or `KEY=V1,V2,…`.
fn parse_axis(text: &str) -> Result<Axis, ScenarioError> {
    let option = format!("--vary {text}");
    let bad = |message: &str| ScenarioError {
        origin: Origin::Option(option.clone()),
        key: None,
        message: message.to_owned(),
    };
    let (key, values) = text
        .split_once('=')
        .filter(|(k, _)| !k.trim().is_empty())
        .ok_or_else(|| bad("expected KEY=START:STOP:COUNT or KEY=V1,V2,…"))?;
    let number = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    let values = if values.contains(':') {
        let parts: Vec<&str> = values.split(':').collect();
        let [start, stop, count] = parts.as_slice() else {
            return Err(bad("expected START:STOP:COUNT"));
        };
        let (Some(start), Some(stop)) = (number(start), number(stop)) else {
            return Err(bad("START and STOP must be finite numbers"));
        };
        let count: usize = match count.trim().parse() {
            Ok(n) if n >= 1 => n,
            _ => return Err(bad("COUNT must be a whole number ≥ 1")),
        };
        if count == 1 {
            vec![start]
        } else {
            (0..count)
                .map(|i| start + (stop - start) * i as f64 / (count - 1) as f64)
                .collect()
        }
    } else {
        values
            .split(',')
            .map(|v| number(v).ok_or_else(|| bad("every value must be a finite number")))
            .collect::<Result<_, _>>()?
    };
    Ok(Axis {
        key: key.trim().to_owned(),
        values,
        option,
    })
}

/// Runs the sweep: a grid study of the axes, on the study machinery.
pub fn run(args: &SweepArgs) -> Result<(), Error> {
    let axes: Vec<Axis> = args
        .vary
        .iter()
        .map(|v| parse_axis(v))
        .collect::<Result<_, _>>()?;
    for (i, a) in axes.iter().enumerate() {
        if let Some(b) = axes[..i].iter().find(|b| b.key == a.key) {
            return Err(ScenarioError {
                origin: Origin::Option(a.option.clone()),
                key: Some(a.key.clone()),
                message: format!("varied twice (also by `{}`)", b.option),
            }
            .into());
        }
    }
    let base = scenario::read(&args.scenario.scenario)?;
    let fixed = args.scenario.overrides(&[])?;
    let name = base.load(&fixed)?.name;
    let factors = axes
        .iter()
        .map(|a| Factor {
            key: a.key.clone(),
            dist: Dist::Values(a.values.clone()),
            line: None,
        })
        .collect();
    let study = Study::grid(
        format!("{name}-sweep"),
        "--vary".into(),
        base,
        fixed,
        factors,
    )?;
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&study.name));
    // The quick form starts afresh: what an earlier sweep wrote here goes.
    for stale in ["study.json", "results.csv", "results.parquet"] {
        let _ = std::fs::remove_file(out_dir.join(stale));
    }
    let _ = std::fs::remove_dir_all(out_dir.join("parts"));
    let jobs = args
        .jobs
        .map(|n| n.get())
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let outcome = study::execute(
        &study,
        &out_dir,
        jobs,
        None,
        false,
        ProgressMode::detect(args.quiet),
        false,
    )?;
    if outcome.failed > 0 {
        return Err(format!(
            "{} of {} runs failed; see the `error` column of {}",
            outcome.failed,
            outcome.ran,
            out_dir.join("results.csv").display()
        )
        .into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_parse_ranges_and_lists() {
        let a = parse_axis("rover.m_payload=5:15:3").unwrap();
        assert_eq!(a.key, "rover.m_payload");
        assert_eq!(a.values, vec![5.0, 10.0, 15.0]);
        assert_eq!(parse_axis("b=-1,2.5").unwrap().values, vec![-1.0, 2.5]);
        assert_eq!(parse_axis("b=4:9:1").unwrap().values, vec![4.0]);
        for bad in [
            "novalue",
            "=1,2",
            "a=1:2",
            "a=1:2:0",
            "a=x,1",
            "a=1:nan:3",
            "a=1:2:1.5",
        ] {
            assert!(parse_axis(bad).is_err(), "{bad}");
        }
    }
}

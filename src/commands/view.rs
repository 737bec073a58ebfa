//! `tumbleweed view`: rebuild `replay.html` from run folders (trajectory.csv + summary.json),
//! overlay several runs on one terrain, serve the page on localhost, or render a video.

use super::{prepare, simulate::height_at, Error, ViewArgs};
use crate::output::summary::{ComponentValues, Params, Summary};
use crate::replay::{self, Geometry, ReplayRun, ReplaySample, Terrain};
use serde::Deserialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use tumbleweed_runtime::{Surface, SurfaceParams};

/// A run folder that cannot be shown; every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    #[error("{}: no such file (is {} the output folder of `tumbleweed simulate`?)", path.display(), dir.display())]
    Missing { path: PathBuf, dir: PathBuf },
    #[error("cannot read {}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {message}", path.display())]
    Csv { path: PathBuf, message: String },
    #[error("{}: {source} (not a summary.json this version of tumbleweed ({}) writes)", path.display(), env!("CARGO_PKG_VERSION"))]
    Summary {
        path: PathBuf,
        source: serde_json::Error,
    },
    #[error("{}: {rows} samples, but {} says the run had {samples}: the file is truncated", csv.display(), summary.display())]
    Truncated {
        csv: PathBuf,
        summary: PathBuf,
        rows: usize,
        samples: u64,
    },
    #[error("{}: the terrain is `{other}`, not `{first}` like {}'s: runs overlaid on one page need one terrain", b.display(), a.display())]
    OtherTerrain {
        a: PathBuf,
        b: PathBuf,
        first: String,
        other: String,
    },
    #[error("{}: surface `{source_name}`: {message}", path.display())]
    Terrain {
        path: PathBuf,
        source_name: String,
        message: String,
    },
}

/// The columns of trajectory.csv a replay reads (by header name; others are ignored).
#[derive(Debug, Deserialize)]
struct Row {
    t: f64,
    rs_x: f64,
    rs_y: f64,
    rs_z: f64,
    rw_x: f64,
    rw_y: f64,
    rw_z: f64,
    qsi_e1: f64,
    qsi_e2: f64,
    qsi_e3: f64,
    qsi_eta: f64,
    qps_e2: f64,
    qps_eta: f64,
    ws_1: f64,
    ws_2: f64,
    ws_3: f64,
    beta_deg: f64,
    swing_deg: f64,
    speed: f64,
    harvested: f64,
    normal_force: f64,
    mu_req: f64,
}

impl From<Row> for ReplaySample {
    fn from(r: Row) -> Self {
        ReplaySample {
            t: r.t,
            r_s: [r.rs_x, r.rs_y, r.rs_z],
            r_w: [r.rw_x, r.rw_y, r.rw_z],
            q_si: [r.qsi_e1, r.qsi_e2, r.qsi_e3, r.qsi_eta],
            q_ps: [r.qps_e2, r.qps_eta],
            omega_s: [r.ws_1, r.ws_2, r.ws_3],
            speed: r.speed,
            roll_deg: r.beta_deg,
            swing_deg: r.swing_deg,
            normal_force: r.normal_force,
            mu_req: r.mu_req,
            harvested: r.harvested,
        }
    }
}

/// One run folder, read and checked.
#[derive(Debug)]
struct RunFolder {
    dir: PathBuf,
    summary: Summary,
    run: ReplayRun,
}

fn existing(dir: &Path, name: &str) -> Result<PathBuf, ViewError> {
    let path = dir.join(name);
    if path.is_file() {
        Ok(path)
    } else {
        Err(ViewError::Missing {
            path,
            dir: dir.to_owned(),
        })
    }
}

fn read_summary(path: &Path) -> Result<Summary, ViewError> {
    let text = std::fs::read_to_string(path).map_err(|source| ViewError::Read {
        path: path.to_owned(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|source| ViewError::Summary {
        path: path.to_owned(),
        source,
    })
}

fn read_trajectory(path: &Path) -> Result<Vec<ReplaySample>, ViewError> {
    let file = std::fs::File::open(path).map_err(|source| ViewError::Read {
        path: path.to_owned(),
        source,
    })?;
    let csv_error = |e: csv::Error| ViewError::Csv {
        path: path.to_owned(),
        message: match e.position() {
            Some(p) => format!("line {}: {e}", p.line()),
            None => e.to_string(),
        },
    };
    let mut reader = csv::Reader::from_reader(std::io::BufReader::new(file));
    let mut samples = Vec::new();
    for row in reader.deserialize::<Row>() {
        samples.push(ReplaySample::from(row.map_err(csv_error)?));
    }
    if samples.is_empty() {
        return Err(ViewError::Csv {
            path: path.to_owned(),
            message: "no samples".into(),
        });
    }
    Ok(samples)
}

fn read_folder(dir: &Path) -> Result<RunFolder, ViewError> {
    let csv = existing(dir, "trajectory.csv")?;
    let json = existing(dir, "summary.json")?;
    let summary = read_summary(&json)?;
    let samples = read_trajectory(&csv)?;
    if let Some(n) = summary.samples.filter(|&n| (samples.len() as u64) < n) {
        return Err(ViewError::Truncated {
            csv,
            summary: json,
            rows: samples.len(),
            samples: n,
        });
    }
    let name = if summary.scenario.is_empty() {
        dir.display().to_string()
    } else {
        summary.scenario.clone()
    };
    let run = ReplayRun {
        name,
        samples,
        geometry: geometry(&summary.parameters.components),
        wind: summary.parameters.environment.wind,
    };
    Ok(RunFolder {
        dir: dir.to_owned(),
        summary,
        run,
    })
}

fn geometry(c: &ComponentValues) -> Geometry {
    Geometry {
        r: c.r,
        l_cr: c.l_cr,
        w_cr: c.w_cr,
        l_pr: c.l_pr,
        w_pr: c.w_pr,
        h_p: c.h_p,
        w_sa: c.w_sa,
        m_sa: c.m_sa,
    }
}

/// Samples the terrain of the first run with its parameters.
struct SampleTerrain<'a> {
    params: &'a Params,
    runs: &'a [ReplayRun],
    extent: Option<[f64; 4]>,
}

impl prepare::TerrainJob for SampleTerrain<'_> {
    type Output = Terrain;
    fn run<S: Surface<f64> + SurfaceParams + Clone>(
        self,
        mut surface: S,
        _evaluation: &'static str,
    ) -> Result<Terrain, Error> {
        crate::terrain::set_params(
            &mut surface,
            self.params.0.iter().map(|(k, v)| (k.as_str(), *v)),
        )?;
        Ok(replay::sample_terrain(
            self.runs,
            &|x, y| height_at(&surface, x, y),
            self.extent,
        ))
    }
}

pub fn run(args: &ViewArgs) -> Result<(), Error> {
    let folders = args
        .dirs
        .iter()
        .map(|d| read_folder(d))
        .collect::<Result<Vec<_>, _>>()?;
    let first = &folders[0];
    let surface = &first.summary.parameters.surface;
    for other in &folders[1..] {
        let theirs = &other.summary.parameters.surface;
        if (&theirs.source, &theirs.params, &theirs.terrain)
            != (&surface.source, &surface.params, &surface.terrain)
        {
            return Err(ViewError::OtherTerrain {
                a: first.dir.join("summary.json"),
                b: other.dir.join("summary.json"),
                first: surface.source.clone(),
                other: other.summary.parameters.surface.source.clone(),
            }
            .into());
        }
    }
    let runs: Vec<ReplayRun> = folders.iter().map(|f| f.run.clone()).collect();
    let terrain_error = |message: String| ViewError::Terrain {
        path: first.dir.join("summary.json"),
        source_name: surface.source.clone(),
        message,
    };
    let job = SampleTerrain {
        params: &surface.params,
        runs: &runs,
        // The extent asked for, else the first run's `[plot] extent` (as simulate drew it).
        extent: match args.extent.as_deref() {
            Some(text) => Some(parse_extent(text)?),
            None => first.summary.parameters.plot_extent,
        },
    };
    let terrain = match &surface.terrain {
        // A terrain model: rebuilt from its file with the run's `[surface.terrain]`.
        Some(options) if crate::terrain::is_model(&surface.source) => {
            let model = crate::terrain::load(&surface.source, options)
                .map_err(|e| terrain_error(e.to_string()))?;
            prepare::TerrainJob::run(job, model.surface, "terrain model")
                .map_err(|e| terrain_error(e.to_string()))?
        }
        // A surface, its grids (if any) made with the run's `[surface.terrain]`.
        options => prepare::on_surface(
            &surface.source,
            options.as_ref().unwrap_or(&Default::default()),
            true,
            job,
        )
        .map_err(|e| terrain_error(e.to_string()))?
        .ok_or_else(|| terrain_error(prepare::unknown_surface(&surface.source)))?,
    };

    let title = if runs.len() == 1 {
        format!("{} on {}", runs[0].name, surface.name)
    } else {
        format!("{} runs on {}", runs.len(), surface.name)
    };
    let input = replay::ReplayInput {
        title: &title,
        runs: &runs,
        terrain: &terrain,
    };
    if let Some(video) = &args.video {
        let written = replay::video::write_video(video, &input, &video_options(args)?)?;
        println!("wrote           {}", written.display());
    }
    let page = replay::page(&input);
    let out = match (&args.out, folders.len()) {
        (Some(path), _) => path.clone(),
        (None, 1) => first.dir.join("replay.html"),
        (None, _) => PathBuf::from("replay.html"),
    };
    if !args.serve || args.out.is_some() {
        crate::output::write_atomic(&out, |w| w.write_all(page.as_bytes()))?;
        println!("wrote           {}", out.display());
        list_in_summary(&folders, &out)?;
    }
    if args.serve {
        let listener = replay::serve::bind(args.port)
            .map_err(|e| format!("cannot listen on 127.0.0.1:{}: {e}", args.port))?;
        println!("serving         {}", replay::serve::address(&listener)?);
        println!("(Ctrl-C stops; from another machine: ssh -L PORT:127.0.0.1:PORT this-host)");
        std::io::stdout().flush()?;
        replay::serve::serve(&listener, &page)?;
    }
    Ok(())
}

/// A page written into a run's own folder joins the files its summary.json lists (a folder
/// describes exactly its run; a `--no-replay` run's summary did not list the page).
fn list_in_summary(folders: &[RunFolder], page: &Path) -> Result<(), Error> {
    let (Some(dir), Some(name)) = (page.parent(), page.file_name().and_then(|n| n.to_str())) else {
        return Ok(());
    };
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    for folder in folders {
        let same = std::fs::canonicalize(dir).ok() == std::fs::canonicalize(&folder.dir).ok();
        if same && !folder.summary.files.iter().any(|f| f == name) {
            let mut summary = folder.summary.clone();
            // In the order written, as simulate lists them: before summary.json.
            let at = (summary.files.iter().position(|f| f == "summary.json"))
                .unwrap_or(summary.files.len());
            summary.files.insert(at, name.to_owned());
            let path = folder.dir.join("summary.json");
            crate::output::write_atomic(&path, |w| summary.write_json(w))?;
        }
    }
    Ok(())
}

/// `X0,X1,Y0,Y1`.
fn parse_extent(text: &str) -> Result<[f64; 4], Error> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("--extent {text}: {e} (expected X0,X1,Y0,Y1)"))?;
    match v.as_slice() {
        &[x0, x1, y0, y1] if v.iter().all(|x| x.is_finite()) && x1 > x0 && y1 > y0 => {
            Ok([x0, x1, y0, y1])
        }
        _ => Err(format!("--extent {text}: expected X0,X1,Y0,Y1 with X0 < X1 and Y0 < Y1").into()),
    }
}

fn video_options(args: &ViewArgs) -> Result<replay::video::VideoOptions, Error> {
    let bad = || format!("--size {}: expected WIDTHxHEIGHT, e.g. 640x360", args.size);
    let (w, h) = args.size.split_once(['x', 'X']).ok_or_else(bad)?;
    Ok(replay::video::VideoOptions {
        fps: args.fps,
        speed: args.video_speed,
        width: w.trim().parse().map_err(|_| bad())?,
        height: h.trim().parse().map_err(|_| bad())?,
    })
}

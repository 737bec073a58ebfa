//! Hardware-in-the-loop from C: `tests/c/crater.c`, compiled by gcc against the committed
//! header and the static library, runs 60 s of the crater at a fixed 1 ms RK4 step with a
//! 100 Hz controller in the loop, and its final state matches the same run done in Rust on
//! the runtime directly (not through the C interface) to 1e-12 in double; the float run
//! matches Rust's float run to 1e-5.
//!
//! Without gcc the test prints `SKIPPED: …` and passes, unless
//! `TUMBLEWEED_REQUIRE_SERVICES=1` (CI), where a skip is a failure.

use std::path::{Path, PathBuf};
use std::process::Command;

use tumbleweed_runtime::integrate::Rk4;
use tumbleweed_runtime::nalgebra::{self, RealField, SVector, Vector3};
use tumbleweed_runtime::simulation::RoverSystem;
use tumbleweed_runtime::{Components, Dynamics, Environment, InitialState, Rover, STATE_LEN};
use tumbleweed_surfaces::Crater;
use tumbleweed_testkit::skip;

/// The static library cargo built beside this test (`target/<profile>/`): the newest of the
/// one in `deps/` and its uplifted copy — `cargo test` refreshes only the first, so preferring
/// the copy could test a stale library.
fn static_library() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let deps = exe.parent()?;
    let uplifted = deps.parent()?.join("libtumbleweed_capi.a");
    std::fs::read_dir(deps)
        .ok()?
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("libtumbleweed_capi") && n.ends_with(".a"))
        })
        .chain(uplifted.exists().then_some(uplifted))
        .max_by_key(|p| p.metadata().and_then(|m| m.modified()).ok())
}

/// Compiles the C file `source` (see [`compile_file`]) into `dir`, runs it and returns its
/// stdout after checking it succeeded; `None` after saying why the test skips.
fn compile_and_run(test: &str, source: &Path, dir: &Path) -> Option<String> {
    if Command::new("gcc").arg("--version").output().is_err() {
        skip(test, "gcc is not installed");
        return None;
    }
    let exe = match compile_file(source, &dir.join("program")) {
        Ok(exe) => exe,
        Err(why) => {
            skip(test, &why);
            return None;
        }
    };
    let out = Command::new(&exe).output().unwrap();
    let _ = std::fs::remove_dir_all(dir);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{test}: the C program failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(stdout)
}

/// Compiles the C file `source` into the program `exe` with gcc against the committed
/// header and the static library; `Err` says why not (a compile error panics).
fn compile_file(source: &Path, exe: &Path) -> Result<PathBuf, String> {
    let lib = static_library().ok_or("the static library libtumbleweed_capi.a was not found")?;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new("gcc")
        .args([
            "-std=c99",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-I",
        ])
        .arg(root.join("include"))
        .arg(source)
        .arg(&lib)
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(exe)
        .output()
        .map_err(|e| format!("cannot run gcc: {e}"))?;
    if !out.status.success() {
        panic!(
            "gcc failed on {}:\n{}",
            source.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    Ok(exe.to_path_buf())
}

/// The README's C example: the ```c block of its section "Hardware-in-the-loop from C".
fn readme_snippet() -> String {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../README.md"))
            .expect("read README.md");
    let section = &readme[readme
        .find("## Hardware-in-the-loop from C")
        .expect("the README's C section")..];
    let start = section
        .find("```c\n")
        .expect("a ```c block in the C section")
        + 5;
    let len = section[start..]
        .find("```")
        .expect("the end of the ```c block");
    section[start..start + len].to_owned()
}

/// The README's C example, compiled by gcc (`-Werror -pedantic`) as the body of `main`
/// against the committed header and the static library, runs and prints the end state of
/// the same 60 s crater run as `rust_run` (the example's law is the test program's).
#[test]
fn readme_c_example_compiles_and_runs() {
    let dir = std::env::temp_dir().join(format!("tumbleweed-capi-readme-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let source = dir.join("readme.c");
    let program = format!(
        "#include <stdio.h>\n#include \"tumbleweed.h\"\n\nint main(void) {{\n{}  return 0;\n}}\n",
        readme_snippet()
    );
    std::fs::write(&source, &program).unwrap();
    let Some(stdout) = compile_and_run("readme_c_example_compiles_and_runs", &source, &dir) else {
        return;
    };
    // "t = 60.0 s: centre at (x, y, z)", to the 1e-9 m printed.
    let numbers: Vec<f64> = stdout
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
        .filter_map(|w| w.parse().ok())
        .collect();
    let (t, y) = rust_run::<f64>();
    assert_eq!(numbers.len(), 4, "{stdout}");
    assert_eq!(numbers[0], 60.0, "{stdout}");
    assert!((t - 60.0).abs() < 1e-9, "{t}");
    for i in 0..3 {
        assert!(
            (numbers[i + 1] - y[i]).abs() < 2e-9,
            "centre[{i}]: C printed {}, Rust {}\n{stdout}",
            numbers[i + 1],
            y[i]
        );
    }
}

/// The same run in Rust, on the runtime: 6000 control periods of 10 RK4 steps of 1 ms, the
/// torque `−6 − 0.5 θ̇` held over each.
fn rust_run<T: RealField + Copy>() -> (T, SVector<T, STATE_LEN>) {
    let c = |v: f64| nalgebra::convert::<f64, T>(v);
    let components = Components::<f64>::paper();
    let p = |v: f64| c(v);
    let comps = Components {
        m_is: p(components.m_is),
        m_cr: p(components.m_cr),
        m_sa: p(components.m_sa),
        m_pr: p(components.m_pr),
        m_pa: p(components.m_pa),
        l_pr: p(components.l_pr),
        l_cr: p(components.l_cr),
        w_pr: p(components.w_pr),
        w_cr: p(components.w_cr),
        w_sa: p(components.w_sa),
        h_p: p(components.h_p),
        r: p(components.r),
        b_r: p(components.b_r),
        b_s: p(components.b_s),
        b_p: p(components.b_p),
    };
    let env64 = Environment::<f64>::paper(1.0);
    let env = Environment {
        g: c(env64.g),
        wind: Vector3::new(c(env64.wind.x), c(env64.wind.y), c(env64.wind.z)),
        air_density: c(env64.air_density),
        drag_coefficient: c(env64.drag_coefficient),
        frontal_area: c(env64.frontal_area),
    };
    let surface = Crater::<T>::default();
    let dynamics = Dynamics::new(surface, Rover::from_components(&comps).unwrap(), env).unwrap();
    let y0 = InitialState::at_rest(c(-40.0), c(40.0))
        .with_omega_s(Vector3::new(T::zero(), c(7.0), T::zero()))
        .build(&surface, T::one())
        .unwrap();
    let tol = if core::mem::size_of::<T>() == 4 {
        1e-5
    } else {
        1e-10
    };
    let system = RoverSystem::new(dynamics, true, c(tol));
    let mut rk4 = Rk4::new(system, T::zero(), y0.0, c(1e-3)).unwrap();
    for _ in 0..6000 {
        let theta_dot = rk4.y()[15];
        // The C program computes the law in double and converts.
        let tau = -6.0 - 0.5 * nalgebra::try_convert::<T, f64>(theta_dot).unwrap();
        rk4.system_mut().dynamics_mut().set_motor_torque(c(tau));
        for _ in 0..10 {
            rk4.step().unwrap();
        }
    }
    (rk4.t(), *rk4.y())
}

fn parse(line: &str) -> Vec<f64> {
    line.split_whitespace()
        .skip(1)
        .map(|v| v.parse().expect("a number"))
        .collect()
}

#[test]
fn c_program_matches_the_rust_run() {
    let dir = std::env::temp_dir().join(format!("tumbleweed-capi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c/crater.c");
    let Some(stdout) = compile_and_run("c_program_matches_the_rust_run", &source, &dir) else {
        return;
    };
    let line = |tag: &str| {
        stdout
            .lines()
            .find(|l| l.starts_with(&format!("{tag} ")))
            .unwrap_or_else(|| panic!("no `{tag}` line in\n{stdout}"))
            .to_owned()
    };
    assert!(line("errors").contains("rover.r"), "{stdout}");

    let c64 = parse(&line("f64"));
    let (t, y) = rust_run::<f64>();
    assert_eq!(c64.len(), 17);
    let mut worst: f64 = (c64[0] - t).abs();
    for i in 0..STATE_LEN {
        worst = worst.max((c64[i + 1] - y[i]).abs() / y[i].abs().max(1.0));
    }
    println!("double: C and Rust differ by {worst:e} (relative) after {t} s");
    assert!(
        worst <= 1e-12,
        "double: {worst:e}\nC:    {c64:?}\nRust: {y:?}"
    );
    // The run went somewhere: rolled from (−40, 40) into the crater.
    assert!(y[0].hypot(y[1]) < 50.0, "{y:?}");

    let c32 = parse(&line("f32"));
    let (t32, y32) = rust_run::<f32>();
    let mut worst32: f64 = (c32[0] - f64::from(t32)).abs();
    for i in 0..STATE_LEN {
        let r = f64::from(y32[i]);
        worst32 = worst32.max((c32[i + 1] - r).abs() / r.abs().max(1.0));
    }
    println!("float: C and Rust differ by {worst32:e} (relative)");
    assert!(worst32 <= 1e-5, "float: {worst32:e}");
}

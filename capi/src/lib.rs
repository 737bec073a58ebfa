//! The C interface of the tumbleweed model, for hardware-in-the-loop and flight code: a rover
//! on one of the shipped terrains (`surfaces/*.surf`), stepped by the classic fixed-step RK4
//! in `double` ([`TwModel`]) or `float` ([`TwModelF32`]), with the hinge motor's torque set
//! by the caller between steps (zero-order hold) and the state and diagnostics read back.
//!
//! Every function returns a [`TwStatus`]; on anything but `TW_STATUS_OK` the message of the
//! failure is kept per thread for [`tw_last_error`]. No function unwinds into C: a panic is
//! caught and reported as `TW_STATUS_PANIC`. Nothing allocates after `tw_model_new` /
//! `tw_model_f32_new` (which allocate the model; `tw_model_free` / `tw_model_f32_free` release
//! it).
//!
//! The header `capi/include/tumbleweed.h` is generated from this file by cbindgen (with
//! `capi/cbindgen.toml`; the doc comments here become its comments) and committed;
//! `cargo test --release -p tumbleweed-capi --test header` regenerates it in memory and fails
//! when the committed file is stale (`TUMBLEWEED_BLESS=1` rewrites it).

use std::cell::RefCell;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use tumbleweed_runtime::nalgebra::RealField;
use tumbleweed_runtime::{Components, Environment, STATE_LEN};

mod model;
mod terrain;

pub use model::Model;
pub use terrain::Terrain;

/// What a function did.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TwStatus {
    /// Success.
    Ok = 0,
    /// A pointer argument was NULL.
    NullPointer = 1,
    /// An argument is out of range (the message names it).
    InvalidArgument = 2,
    /// The terrain name is not one of the shipped terrains.
    UnknownTerrain = 3,
    /// The model failed numerically (vanishing gradient, surface too curved, non-finite
    /// state); the model keeps its last good state.
    Numerical = 4,
    /// An internal error (a caught panic); please report it.
    Panic = 5,
}

/// The rover (the paper's component table, SPEC.md section 6) and its environment.
/// `tw_rover_paper` fills in Table 2 and the Mars environment.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwRover {
    /// Mass of the inflated sphere (kg).
    pub m_inflated_sphere: f64,
    /// Mass of the central rod (kg).
    pub m_central_rod: f64,
    /// Mass of the spherical annulus (kg); 0 removes it.
    pub m_annulus: f64,
    /// Mass of the pendulum rod (kg).
    pub m_pendulum_rod: f64,
    /// Mass of the payload (kg).
    pub m_payload: f64,
    /// Length of the pendulum rod (m).
    pub l_pendulum_rod: f64,
    /// Length of the central rod (m).
    pub l_central_rod: f64,
    /// Width of the pendulum rod (m).
    pub w_pendulum_rod: f64,
    /// Width of the central rod (m).
    pub w_central_rod: f64,
    /// Width of the spherical annulus (m).
    pub w_annulus: f64,
    /// Height of the payload (m).
    pub h_payload: f64,
    /// Sphere radius r (m).
    pub radius: f64,
    /// Rolling damping b_r (N·s/m).
    pub b_r: f64,
    /// Spin damping b_s (N·m·s).
    pub b_s: f64,
    /// Generator damping b_p (N·m·s).
    pub b_p: f64,
    /// Gravity g (m/s²).
    pub g: f64,
    /// Wind velocity (m/s, inertial frame).
    pub wind: [f64; 3],
    /// Air density (kg/m³); 0 switches aerodynamic drag off.
    pub air_density: f64,
    /// Drag coefficient.
    pub drag_coefficient: f64,
    /// Frontal area (m²).
    pub frontal_area: f64,
}

/// Where the rover starts: the contact point above (x, y), the attitudes and the rates.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwInitial {
    /// Contact point x (m).
    pub x: f64,
    /// Contact point y (m).
    pub y: f64,
    /// Sphere attitude q_si = (ε1, ε2, ε3, η), normalised on use.
    pub q_si: [f64; 4],
    /// Hinge angle θ (rad).
    pub theta: f64,
    /// Sphere angular velocity ω_s (rad/s, sphere frame).
    pub omega_s: [f64; 3],
    /// Hinge rate θ̇ (rad/s).
    pub theta_dot: f64,
}

/// Diagnostics at the model's current state (always in double).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TwDiagnostics {
    /// Time (s).
    pub t: f64,
    /// Total energy E (J).
    pub energy: f64,
    /// Generator (harvested) power b_p θ̇² (W).
    pub power_generator: f64,
    /// Motor power τ_m θ̇ (W).
    pub power_motor: f64,
    /// Power of the aerodynamic force f_w·ṙ_s (W).
    pub power_wind: f64,
    /// Normal force N (N); the model holds while N > 0.
    pub normal_force: f64,
    /// Speed of the centre ‖ṙ_s‖ (m/s).
    pub speed: f64,
    /// Pendulum swing angle from its downright vertical (rad).
    pub swing_angle: f64,
    /// Largest of | ‖q‖ − 1 | over both quaternions.
    pub residual_quaternion: f64,
    /// |f(r_w)|.
    pub residual_surface: f64,
    /// ‖r_s − r_w − r n(r_w)‖ (m).
    pub residual_offset: f64,
}

/// A rover on a terrain stepped by RK4 in double precision. Opaque.
#[derive(Debug)]
pub struct TwModel(Model<f64>);

/// A rover on a terrain stepped by RK4 in single precision. Opaque.
#[derive(Debug)]
pub struct TwModelF32(Model<f32>);

/// A failure: the status and its message.
#[derive(Debug)]
pub struct Failure(TwStatus, String);

thread_local! {
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

/// Runs `body`, catching panics; records the message of any failure for [`tw_last_error`].
fn guard(body: impl FnOnce() -> Result<(), Failure>) -> TwStatus {
    let outcome = catch_unwind(AssertUnwindSafe(body)).unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_owned());
        Err(Failure(TwStatus::Panic, format!("internal error: {what}")))
    });
    match outcome {
        Ok(()) => TwStatus::Ok,
        Err(Failure(status, message)) => {
            LAST_ERROR.with(|e| *e.borrow_mut() = message);
            status
        }
    }
}

fn invalid(message: impl Into<String>) -> Failure {
    Failure(TwStatus::InvalidArgument, message.into())
}

fn null(name: &str) -> Failure {
    Failure(TwStatus::NullPointer, format!("`{name}` is NULL"))
}

/// Reads a C string argument.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string.
unsafe fn c_str<'a>(p: *const c_char, name: &str) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(null(name));
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| invalid(format!("{name}: not UTF-8")))
}

/// Fills `out` with the paper's rover (Table 2) in the Mars environment (g = 9.81, wind
/// 8.3 m/s along x, ρ = 0.020, C_d = 0.1, A = π r²).
///
/// # Safety
/// `out` is NULL or points to a writable `TwRover`.
#[no_mangle]
pub unsafe extern "C" fn tw_rover_paper(out: *mut TwRover) -> TwStatus {
    guard(|| {
        if out.is_null() {
            return Err(null("out"));
        }
        let c = Components::<f64>::paper();
        let e = Environment::<f64>::paper(c.r);
        let rover = TwRover {
            m_inflated_sphere: c.m_is,
            m_central_rod: c.m_cr,
            m_annulus: c.m_sa,
            m_pendulum_rod: c.m_pr,
            m_payload: c.m_pa,
            l_pendulum_rod: c.l_pr,
            l_central_rod: c.l_cr,
            w_pendulum_rod: c.w_pr,
            w_central_rod: c.w_cr,
            w_annulus: c.w_sa,
            h_payload: c.h_p,
            radius: c.r,
            b_r: c.b_r,
            b_s: c.b_s,
            b_p: c.b_p,
            g: e.g,
            wind: [e.wind.x, e.wind.y, e.wind.z],
            air_density: e.air_density,
            drag_coefficient: e.drag_coefficient,
            frontal_area: e.frontal_area,
        };
        // SAFETY: non-NULL and writable by the caller's contract.
        unsafe { out.write(rover) };
        Ok(())
    })
}

/// Copies the message of this thread's last failure into `buffer` (NUL-terminated, cut to
/// `length − 1` bytes) and returns the message's full length in bytes (without the NUL).
/// With `buffer` NULL or `length` 0 it only returns the length.
///
/// # Safety
/// `buffer` is NULL or points to `length` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn tw_last_error(buffer: *mut c_char, length: usize) -> usize {
    catch_unwind(|| {
        LAST_ERROR.with(|e| {
            let message = e.borrow();
            let bytes = message.as_bytes();
            if !buffer.is_null() && length > 0 {
                let n = bytes.len().min(length - 1);
                // SAFETY: `buffer` holds `length > n` writable bytes by the caller's contract,
                // and `bytes` cannot overlap it (it is this library's own string).
                unsafe {
                    core::ptr::copy_nonoverlapping(bytes.as_ptr(), buffer.cast::<u8>(), n);
                    buffer.add(n).write(0);
                }
            }
            bytes.len()
        })
    })
    .unwrap_or(0)
}

// The two precisions' functions are written out (cbindgen reads this file, and C has no
// generics); each is a thin shell over the generic helpers below.

/// Creates a `double` model of `rover` on the shipped terrain `terrain` ("crater",
/// "wavefield", "plane", …) starting at `initial`, stepped by RK4 with the fixed step `step`
/// (s). On success `*out` owns the model; release it with `tw_model_free`.
///
/// # Safety
/// `terrain` is NULL or a NUL-terminated string; `rover` and `initial` are NULL or valid;
/// `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn tw_model_new(
    terrain: *const c_char,
    rover: *const TwRover,
    initial: *const TwInitial,
    step: f64,
    out: *mut *mut TwModel,
) -> TwStatus {
    // SAFETY: the contract is the caller's, as documented.
    guard(|| unsafe { new_model(terrain, rover, initial, step, out, TwModel) })
}

/// As `tw_model_new` in `float`; release with `tw_model_f32_free`.
///
/// # Safety
/// As `tw_model_new`.
#[no_mangle]
pub unsafe extern "C" fn tw_model_f32_new(
    terrain: *const c_char,
    rover: *const TwRover,
    initial: *const TwInitial,
    step: f32,
    out: *mut *mut TwModelF32,
) -> TwStatus {
    // SAFETY: the contract is the caller's, as documented.
    guard(|| unsafe { new_model(terrain, rover, initial, step, out, TwModelF32) })
}

/// Releases a model (NULL is ignored).
///
/// # Safety
/// `model` is NULL or came from `tw_model_new` and is not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn tw_model_free(model: *mut TwModel) {
    // SAFETY: the contract is the caller's, as documented.
    unsafe { free(model) }
}

/// Releases a model (NULL is ignored).
///
/// # Safety
/// `model` is NULL or came from `tw_model_f32_new` and is not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn tw_model_f32_free(model: *mut TwModelF32) {
    // SAFETY: the contract is the caller's, as documented.
    unsafe { free(model) }
}

/// Sets the hinge motor's torque τ_m (N·m; +τ_m on the pendulum, −τ_m on the sphere), held
/// until set again.
///
/// # Safety
/// `model` is NULL or a live model not used elsewhere during the call.
#[no_mangle]
pub unsafe extern "C" fn tw_model_set_torque(model: *mut TwModel, torque: f64) -> TwStatus {
    // SAFETY: the contract is the caller's, as documented.
    guard(|| unsafe { live_mut(model) }?.0.set_torque(torque))
}

/// As `tw_model_set_torque` in `float`.
///
/// # Safety
/// As `tw_model_set_torque`.
#[no_mangle]
pub unsafe extern "C" fn tw_model_f32_set_torque(model: *mut TwModelF32, torque: f32) -> TwStatus {
    // SAFETY: the contract is the caller's, as documented.
    guard(|| unsafe { live_mut(model) }?.0.set_torque(torque))
}

/// Takes `n` fixed RK4 steps; on failure the model keeps the state before the failing step.
///
/// # Safety
/// `model` is NULL or a live model not used elsewhere during the call.
#[no_mangle]
pub unsafe extern "C" fn tw_model_step(model: *mut TwModel, n: u32) -> TwStatus {
    // SAFETY: the contract is the caller's, as documented.
    guard(|| unsafe { live_mut(model) }?.0.step(n))
}

/// As `tw_model_step` in `float`.
///
/// # Safety
/// As `tw_model_step`.
#[no_mangle]
pub unsafe extern "C" fn tw_model_f32_step(model: *mut TwModelF32, n: u32) -> TwStatus {
    // SAFETY: the contract is the caller's, as documented.
    guard(|| unsafe { live_mut(model) }?.0.step(n))
}

/// Writes the time (s) to `*t` and the 16 numbers of the state to `state[0..16]`: r_s (3),
/// r_w (3), q_si = (ε, η) (4), q_ps = (ε2, η) (2), ω_s (3), θ̇ (1). Either may be NULL.
///
/// # Safety
/// `model` is NULL or a live model; `t` is NULL or writable; `state` is NULL or holds 16
/// writable numbers.
#[no_mangle]
pub unsafe extern "C" fn tw_model_state(
    model: *const TwModel,
    t: *mut f64,
    state: *mut f64,
) -> TwStatus {
    // SAFETY: the contract is the caller's, as documented.
    guard(|| unsafe { read_state(&live(model)?.0, t, state) })
}

/// As `tw_model_state` in `float`.
///
/// # Safety
/// As `tw_model_state`.
#[no_mangle]
pub unsafe extern "C" fn tw_model_f32_state(
    model: *const TwModelF32,
    t: *mut f32,
    state: *mut f32,
) -> TwStatus {
    // SAFETY: the contract is the caller's, as documented.
    guard(|| unsafe { read_state(&live(model)?.0, t, state) })
}

/// Writes the diagnostics at the current state to `*out`.
///
/// # Safety
/// `model` is NULL or a live model; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn tw_model_diagnostics(
    model: *const TwModel,
    out: *mut TwDiagnostics,
) -> TwStatus {
    // SAFETY: the contract is the caller's, as documented.
    guard(|| unsafe { write(out, "out", live(model)?.0.diagnostics()?) })
}

/// As `tw_model_diagnostics` for a `float` model (the values converted to double).
///
/// # Safety
/// As `tw_model_diagnostics`.
#[no_mangle]
pub unsafe extern "C" fn tw_model_f32_diagnostics(
    model: *const TwModelF32,
    out: *mut TwDiagnostics,
) -> TwStatus {
    // SAFETY: the contract is the caller's, as documented.
    guard(|| unsafe { write(out, "out", live(model)?.0.diagnostics()?) })
}

/// # Safety
/// As `tw_model_new`.
unsafe fn new_model<T: RealField + Copy, M>(
    terrain: *const c_char,
    rover: *const TwRover,
    initial: *const TwInitial,
    step: T,
    out: *mut *mut M,
    wrap: fn(Model<T>) -> M,
) -> Result<(), Failure> {
    if out.is_null() {
        return Err(null("out"));
    }
    // SAFETY: NULL or valid by the caller's contract.
    let (terrain, rover, initial) = unsafe {
        (
            c_str(terrain, "terrain")?,
            rover.as_ref().ok_or_else(|| null("rover"))?,
            initial.as_ref().ok_or_else(|| null("initial"))?,
        )
    };
    let model = Box::new(wrap(Model::new(terrain, rover, initial, step)?));
    // SAFETY: non-NULL and writable by the caller's contract.
    unsafe { out.write(Box::into_raw(model)) };
    Ok(())
}

/// # Safety
/// `model` is NULL or from `Box::into_raw` in `new_model`, released once.
unsafe fn free<M>(model: *mut M) {
    if !model.is_null() {
        // SAFETY: by the contract above.
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(model) })));
    }
}

/// # Safety
/// `model` is NULL or live and unaliased for the call.
unsafe fn live_mut<'a, M>(model: *mut M) -> Result<&'a mut M, Failure> {
    // SAFETY: by the contract above.
    unsafe { model.as_mut() }.ok_or_else(|| null("model"))
}

/// # Safety
/// `model` is NULL or live for the call.
unsafe fn live<'a, M>(model: *const M) -> Result<&'a M, Failure> {
    // SAFETY: by the contract above.
    unsafe { model.as_ref() }.ok_or_else(|| null("model"))
}

/// # Safety
/// `out` is NULL or writable.
unsafe fn write<V>(out: *mut V, name: &str, value: V) -> Result<(), Failure> {
    if out.is_null() {
        return Err(null(name));
    }
    // SAFETY: by the contract above.
    unsafe { out.write(value) };
    Ok(())
}

/// # Safety
/// `t` is NULL or writable; `state` is NULL or holds 16 writable numbers.
unsafe fn read_state<T: RealField + Copy>(
    model: &Model<T>,
    t: *mut T,
    state: *mut T,
) -> Result<(), Failure> {
    if !t.is_null() {
        // SAFETY: by the contract above.
        unsafe { t.write(model.time()) };
    }
    if !state.is_null() {
        // SAFETY: `state` holds STATE_LEN writable numbers by the contract above.
        unsafe { core::ptr::copy_nonoverlapping(model.state().as_ptr(), state, STATE_LEN) };
    }
    Ok(())
}

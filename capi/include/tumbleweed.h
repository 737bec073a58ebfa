/* tumbleweed C interface: a spherical rover on a shipped terrain, stepped by fixed-step RK4
 * in double (TwModel) or float (TwModelF32), for hardware-in-the-loop and flight code.
 *
 * Written by hand from capi/src/lib.rs; `cargo test --release -p tumbleweed-capi --test header`
 * checks that it declares exactly the library's functions, structs (fields in order, with
 * their C types) and status codes, and .ci/check-capi compiles a C program against it.
 *
 * Every function but tw_last_error and the *_free functions returns a TwStatus; on anything
 * but TW_STATUS_OK, tw_last_error gives this thread's message. No function unwinds into C.
 * Nothing allocates after tw_model_new / tw_model_f32_new.
 *
 * The state (16 numbers, SPEC.md section 1): r_s (3), r_w (3), q_si = (e1, e2, e3, eta) (4),
 * q_ps = (e2, eta) (2), omega_s (3, sphere frame), theta_dot (1).
 */
#ifndef TUMBLEWEED_H
#define TUMBLEWEED_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* What a function did. */
typedef enum TwStatus {
  TW_STATUS_OK = 0,
  /* A pointer argument was NULL. */
  TW_STATUS_NULL_POINTER = 1,
  /* An argument is out of range (the message names it). */
  TW_STATUS_INVALID_ARGUMENT = 2,
  /* The terrain name is not one of the shipped terrains. */
  TW_STATUS_UNKNOWN_TERRAIN = 3,
  /* The model failed numerically; it keeps its last good state. */
  TW_STATUS_NUMERICAL = 4,
  /* An internal error (a caught panic); please report it. */
  TW_STATUS_PANIC = 5
} TwStatus;

/* The rover (the paper's component table, SPEC.md section 6) and its environment;
 * tw_rover_paper fills in Table 2 and the Mars environment. */
typedef struct TwRover {
  double m_inflated_sphere; /* kg */
  double m_central_rod;     /* kg */
  double m_annulus;         /* kg; 0 removes it */
  double m_pendulum_rod;    /* kg */
  double m_payload;         /* kg */
  double l_pendulum_rod;    /* m */
  double l_central_rod;     /* m */
  double w_pendulum_rod;    /* m */
  double w_central_rod;     /* m */
  double w_annulus;         /* m */
  double h_payload;         /* m */
  double radius;            /* m */
  double b_r;               /* rolling damping, N s/m */
  double b_s;               /* spin damping, N m s */
  double b_p;               /* generator damping, N m s */
  double g;                 /* m/s^2 */
  double wind[3];           /* m/s, inertial frame */
  double air_density;       /* kg/m^3; 0 switches drag off */
  double drag_coefficient;
  double frontal_area;      /* m^2 */
} TwRover;

/* Where the rover starts. */
typedef struct TwInitial {
  double x;          /* contact point x (m); z is put on the surface */
  double y;          /* contact point y (m) */
  double q_si[4];    /* sphere attitude (e1, e2, e3, eta), normalised on use */
  double theta;      /* hinge angle (rad) */
  double omega_s[3]; /* sphere angular velocity (rad/s, sphere frame) */
  double theta_dot;  /* hinge rate (rad/s) */
} TwInitial;

/* Diagnostics at the model's current state (always in double). */
typedef struct TwDiagnostics {
  double t;                   /* s */
  double energy;              /* total energy E (J) */
  double power_generator;     /* b_p theta_dot^2 (W) */
  double power_motor;         /* tau_m theta_dot (W) */
  double power_wind;          /* f_w . dr_s/dt (W) */
  double normal_force;        /* N; the model holds while N > 0 */
  double speed;               /* |dr_s/dt| (m/s) */
  double swing_angle;         /* pendulum swing from its downright vertical (rad) */
  double residual_quaternion; /* max | |q| - 1 | over both quaternions */
  double residual_surface;    /* |f(r_w)| */
  double residual_offset;     /* |r_s - r_w - r n(r_w)| (m) */
} TwDiagnostics;

/* Opaque models. */
typedef struct TwModel TwModel;
typedef struct TwModelF32 TwModelF32;

/* Fills *out with the paper's rover in the Mars environment. */
TwStatus tw_rover_paper(TwRover *out);

/* Copies this thread's last failure message into buffer (NUL-terminated, cut to length - 1
 * bytes) and returns its full length in bytes; with buffer NULL or length 0 only the length. */
size_t tw_last_error(char *buffer, size_t length);

/* Creates a model of rover on the shipped terrain `terrain` ("crater", "wavefield", "plane",
 * "incline", "bowl", "craterfield", "dunes", "mesa") at initial, stepped with the fixed RK4
 * step `step` (s). On success *out owns the model; release it with tw_model_free. */
TwStatus tw_model_new(const char *terrain, const TwRover *rover, const TwInitial *initial,
                      double step, TwModel **out);
TwStatus tw_model_f32_new(const char *terrain, const TwRover *rover, const TwInitial *initial,
                          float step, TwModelF32 **out);

/* Releases a model (NULL is ignored). */
void tw_model_free(TwModel *model);
void tw_model_f32_free(TwModelF32 *model);

/* Sets the hinge motor torque tau_m (N m; +tau_m on the pendulum, -tau_m on the sphere),
 * held until set again. It must be finite. */
TwStatus tw_model_set_torque(TwModel *model, double torque);
TwStatus tw_model_f32_set_torque(TwModelF32 *model, float torque);

/* Takes n fixed RK4 steps; on failure the model keeps the state before the failing step. */
TwStatus tw_model_step(TwModel *model, uint32_t n);
TwStatus tw_model_f32_step(TwModelF32 *model, uint32_t n);

/* Writes the time (s) to *t and the 16 state numbers to state[0..16]; either may be NULL. */
TwStatus tw_model_state(const TwModel *model, double *t, double *state);
TwStatus tw_model_f32_state(const TwModelF32 *model, float *t, float *state);

/* Writes the diagnostics at the current state to *out. */
TwStatus tw_model_diagnostics(const TwModel *model, TwDiagnostics *out);
TwStatus tw_model_f32_diagnostics(const TwModelF32 *model, TwDiagnostics *out);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* TUMBLEWEED_H */

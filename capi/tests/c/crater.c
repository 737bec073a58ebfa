/* The C side of the hardware-in-the-loop test (capi/tests/c_program.rs; capi/bench-callgrind.sh):
 * 60 s of the paper's crater run stepped by RK4 at a fixed 1 ms, with a 100 Hz motor
 * controller in the loop (zero-order hold), in double and in float.
 *
 *   crater            prints "f64 t s0 … s15", "f32 t s0 … s15" and "diag64 E N" lines
 *   crater bench64 N  only N double steps, one tw_model_step call each (for callgrind);
 *                     likewise bench32
 */
#include "tumbleweed.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define STEP 1e-3
#define STEPS_PER_CONTROL 10 /* 100 Hz */
#define CONTROLS 6000        /* 60 s */

static int fail(const char *what, TwStatus status) {
    char message[512];
    tw_last_error(message, sizeof message);
    fprintf(stderr, "%s failed (%d): %s\n", what, (int)status, message);
    return 1;
}

/* The controller: a torque from the measured hinge rate, held for 10 ms. */
static double control_law(double theta_dot) { return -6.0 - 0.5 * theta_dot; }

static TwInitial crater_start(void) {
    TwInitial initial;
    memset(&initial, 0, sizeof initial);
    initial.x = -40.0;
    initial.y = 40.0;
    initial.q_si[3] = 1.0;
    initial.omega_s[1] = 7.0;
    return initial;
}

static int run64(const TwRover *rover, long bench_steps) {
    TwInitial initial = crater_start();
    TwModel *model = NULL;
    TwStatus s = tw_model_new("crater", rover, &initial, STEP, &model);
    if (s != TW_STATUS_OK) return fail("tw_model_new", s);
    if (bench_steps > 0) {
        /* One call per step, as a fixed-rate loop calls it. */
        for (long i = 0; i < bench_steps && s == TW_STATUS_OK; i++) s = tw_model_step(model, 1);
        tw_model_free(model);
        return s == TW_STATUS_OK ? 0 : fail("tw_model_step", s);
    }
    double t = 0.0, y[16];
    for (int k = 0; k < CONTROLS; k++) {
        if ((s = tw_model_state(model, &t, y)) != TW_STATUS_OK) return fail("tw_model_state", s);
        if ((s = tw_model_set_torque(model, control_law(y[15]))) != TW_STATUS_OK)
            return fail("tw_model_set_torque", s);
        if ((s = tw_model_step(model, STEPS_PER_CONTROL)) != TW_STATUS_OK)
            return fail("tw_model_step", s);
    }
    if ((s = tw_model_state(model, &t, y)) != TW_STATUS_OK) return fail("tw_model_state", s);
    printf("f64 %.17g", t);
    for (int i = 0; i < 16; i++) printf(" %.17g", y[i]);
    printf("\n");
    TwDiagnostics d;
    if ((s = tw_model_diagnostics(model, &d)) != TW_STATUS_OK) return fail("tw_model_diagnostics", s);
    printf("diag64 %.17g %.17g\n", d.energy, d.normal_force);
    tw_model_free(model);
    return 0;
}

static int run32(const TwRover *rover, long bench_steps) {
    TwInitial initial = crater_start();
    TwModelF32 *model = NULL;
    TwStatus s = tw_model_f32_new("crater", rover, &initial, (float)STEP, &model);
    if (s != TW_STATUS_OK) return fail("tw_model_f32_new", s);
    if (bench_steps > 0) {
        /* One call per step, as a fixed-rate loop calls it. */
        for (long i = 0; i < bench_steps && s == TW_STATUS_OK; i++) s = tw_model_f32_step(model, 1);
        tw_model_f32_free(model);
        return s == TW_STATUS_OK ? 0 : fail("tw_model_f32_step", s);
    }
    float t = 0.0f, y[16];
    for (int k = 0; k < CONTROLS; k++) {
        if ((s = tw_model_f32_state(model, &t, y)) != TW_STATUS_OK) return fail("tw_model_f32_state", s);
        if ((s = tw_model_f32_set_torque(model, (float)control_law((double)y[15]))) != TW_STATUS_OK)
            return fail("tw_model_f32_set_torque", s);
        if ((s = tw_model_f32_step(model, STEPS_PER_CONTROL)) != TW_STATUS_OK)
            return fail("tw_model_f32_step", s);
    }
    if ((s = tw_model_f32_state(model, &t, y)) != TW_STATUS_OK) return fail("tw_model_f32_state", s);
    printf("f32 %.9g", (double)t);
    for (int i = 0; i < 16; i++) printf(" %.9g", (double)y[i]);
    printf("\n");
    tw_model_f32_free(model);
    return 0;
}

/* Bad input comes back as a status and a message, never a crash. */
static int check_errors(const TwRover *rover) {
    TwInitial initial = crater_start();
    TwModel *model = NULL;
    char message[512];
    if (tw_model_new("moon", rover, &initial, STEP, &model) != TW_STATUS_UNKNOWN_TERRAIN ||
        model != NULL) {
        fprintf(stderr, "an unknown terrain was not reported\n");
        return 1;
    }
    size_t n = tw_last_error(message, sizeof message);
    if (n == 0 || strstr(message, "unknown terrain `moon`") == NULL) {
        fprintf(stderr, "unexpected message: %s\n", message);
        return 1;
    }
    if (tw_model_new("crater", rover, &initial, -1.0, &model) != TW_STATUS_INVALID_ARGUMENT ||
        tw_model_step(NULL, 1) != TW_STATUS_NULL_POINTER) {
        fprintf(stderr, "bad arguments were not reported\n");
        return 1;
    }
    TwRover bad = *rover;
    bad.radius = -1.0;
    if (tw_model_new("crater", &bad, &initial, STEP, &model) != TW_STATUS_INVALID_ARGUMENT) {
        fprintf(stderr, "a negative radius was not reported\n");
        return 1;
    }
    tw_last_error(message, sizeof message);
    printf("errors ok: %s\n", message);
    return 0;
}

int main(int argc, char **argv) {
    TwRover rover;
    TwStatus s = tw_rover_paper(&rover);
    if (s != TW_STATUS_OK) return fail("tw_rover_paper", s);
    if (argc == 3 && strcmp(argv[1], "bench64") == 0) return run64(&rover, atol(argv[2]));
    if (argc == 3 && strcmp(argv[1], "bench32") == 0) return run32(&rover, atol(argv[2]));
    if (argc != 1) {
        fprintf(stderr, "usage: %s [bench64 N | bench32 N]\n", argv[0]);
        return 2;
    }
    return check_errors(&rover) || run64(&rover, 0) || run32(&rover, 0);
}

/* The anchor's crater right-hand side (rhsl_crater, CasADi with L D L^T) timed the way an
 * integrator calls it: from each of the anchor's 200 states, six evaluations in a chain, each
 * input the previous one moved by 1e-9 of its derivative (y <- y + 1e-9 f(y)), so one call
 * cannot start before the last has finished, as a step's stages cannot. benches/compare.sh
 * builds it against the anchor's gcc -O3 object; `compare time chain crater` does the same
 * for this crate, so both sides' evaluation time is taken alike for the per-step overhead.
 * usage: compare-chain STATES.bin [rounds]; prints the best round's ns per evaluation. */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

typedef double casadi_real;
typedef long long int casadi_int;
int rhsl_crater(const casadi_real **arg, casadi_real **res, casadi_int *iw, casadi_real *w, int mem);

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

#define NS 200
static double X[NS * 16];

int main(int argc, char **argv) {
  if (argc < 2) { fprintf(stderr, "usage: compare-chain STATES.bin [rounds]\n"); return 2; }
  FILE *f = fopen(argv[1], "rb");
  if (!f || fread(X, sizeof(double), NS * 16, f) != NS * 16) { fprintf(stderr, "cannot read %s\n", argv[1]); return 1; }
  fclose(f);
  int rounds = argc > 2 ? atoi(argv[2]) : 400;
  static double w[4096];
  casadi_int iw[64];
  double out[16], y[16], best = 1e30, sink = 0;
  const casadi_real *arg[1] = {y};
  casadi_real *res[1] = {out};
  for (int r = 0; r < rounds; r++) {
    double t0 = now();
    for (int i = 0; i < NS; i++) {
      for (int c = 0; c < 16; c++) y[c] = X[16 * i + c];
      for (int k = 0; k < 6; k++) {
        rhsl_crater(arg, res, iw, w, 0);
        for (int c = 0; c < 16; c++) y[c] += 1e-9 * out[c];
      }
      sink += y[0];
    }
    double dt = (now() - t0) / (6.0 * NS) * 1e9;
    if (dt < best) best = dt;
  }
  printf("chain rhsl_crater best_ns %.1f (sum %.6g)\n", best, sink);
  return 0;
}

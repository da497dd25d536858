/* MuJoCo C API driver of the 3-D open loop (benches/peers/run3d.sh builds it against the headers
 * and libmujoco shipped in the PyPI wheel).
 *
 * Model: aeroarm_3d.xml. Initial state and the seven constant inputs: open_loop_3d.h (aeroarm's
 * driver, crates/sim/benches/peer3d.rs, reads the same file). The inputs are set once in
 * d->ctrl; nothing else acts but gravity. Rows at 100 Hz: t, qpos (10), qvel (9), i.e. aeroarm's
 * State3 order.
 *
 * Usage: mujoco_capi_3d MODEL.xml [--euler] [--reps N] [--duration S] [--csv FILE] */
#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "open_loop_3d.h"

#define STEPS_PER_ROW 100
#define NCOL 20

static double now(clockid_t id) {
  struct timespec ts;
  clock_gettime(id, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s MODEL.xml [--euler] [--reps N] [--duration S] [--csv FILE]\n", argv[0]);
    return 2;
  }
  int reps = 3, euler = 0;
  double duration = 10.0;
  const char *csv = NULL;
  for (int i = 2; i < argc; i++) {
    if (!strcmp(argv[i], "--reps") && i + 1 < argc) reps = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--duration") && i + 1 < argc) duration = atof(argv[++i]);
    else if (!strcmp(argv[i], "--csv") && i + 1 < argc) csv = argv[++i];
    else if (!strcmp(argv[i], "--euler")) euler = 1;
  }
  char err[1000];
  mjModel *m = mj_loadXML(argv[1], NULL, err, sizeof err);
  if (!m) {
    fprintf(stderr, "cannot load %s: %s\n", argv[1], err);
    return 1;
  }
  if (m->nq != 10 || m->nv != 9 || m->nu != 7) {
    fprintf(stderr, "%s: expected nq = 10, nv = 9, nu = 7, got %d, %d, %d\n", argv[1], m->nq, m->nv, m->nu);
    return 1;
  }
  if (euler) m->opt.integrator = mjINT_EULER;
  mjData *d = mj_makeData(m);
  long steps = (long)(duration / m->opt.timestep + 0.5);
  long nrows = steps / STEPS_PER_ROW + 1;
  double *rows = malloc(sizeof(double) * NCOL * nrows);
  double best_cpu = 1e300, best_wall = 1e300;
  for (int rep = 0; rep < reps; rep++) {
    mj_resetData(m, d);
    memcpy(d->qpos, X0_3D, 10 * sizeof(double));
    memcpy(d->qvel, X0_3D + 10, 9 * sizeof(double));
    memcpy(d->ctrl, U_3D, 7 * sizeof(double));
    long row = 0;
    double c0 = now(CLOCK_PROCESS_CPUTIME_ID), w0 = now(CLOCK_MONOTONIC);
    for (long n = 0; n <= steps; n++) {
      if (n % STEPS_PER_ROW == 0) {
        rows[NCOL * row] = n * m->opt.timestep;
        memcpy(&rows[NCOL * row + 1], d->qpos, 10 * sizeof(double));
        memcpy(&rows[NCOL * row + 11], d->qvel, 9 * sizeof(double));
        row++;
      }
      if (n == steps) break;
      mj_step(m, d);
    }
    double c1 = now(CLOCK_PROCESS_CPUTIME_ID), w1 = now(CLOCK_MONOTONIC);
    if (c1 - c0 < best_cpu) best_cpu = c1 - c0;
    if (w1 - w0 < best_wall) best_wall = w1 - w0;
  }
  printf("{\"peer\": \"mujoco-capi-3d-%s\", \"sim_s\": %g, \"steps\": %ld, \"cpu_s\": %.6f, \"wall_s\": %.6f, "
         "\"steps_per_cpu_s\": %.0f, \"steps_per_wall_s\": %.0f}\n",
         euler ? "euler" : "rk4", duration, steps, best_cpu, best_wall, steps / best_cpu, steps / best_wall);
  if (csv) {
    FILE *f = fopen(csv, "w");
    if (!f) return 1;
    fprintf(f, "t,x,y,z,qw,qx,qy,qz,d_m,d_l,d_e,x_dot,y_dot,z_dot,omega_x,omega_y,omega_z,d_m_dot,d_l_dot,d_e_dot\n");
    for (long i = 0; i < nrows; i++) {
      for (int j = 0; j < NCOL; j++) fprintf(f, j ? ",%.17g" : "%.17g", rows[NCOL * i + j]);
      fprintf(f, "\n");
    }
    fclose(f);
  }
  free(rows);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}

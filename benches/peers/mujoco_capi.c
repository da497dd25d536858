/* MuJoCo C API driver of aeroarm's docking closed loop (benches/peers/run.sh builds it against
 * the headers and libmujoco shipped in the PyPI wheel).
 *
 * Model: aeroarm_planar.xml. Controller: the paper controller of closed_loop.h in mjcb_control.
 * MuJoCo calls mjcb_control at every stage evaluation (4 per RK4 step, 1 per Euler step), so the
 * callback computes a new sample on the first evaluation of every 10th step (checked against
 * d->time) and re-applies the held input otherwise: a 1 kHz zero-order hold. The wall's
 * Kelvin-Voigt force is computed at the same samples and held, applied to the effector body
 * through xfrc_applied (MuJoCo has no such law; see peers.py).
 *
 * Usage: mujoco_capi MODEL.xml [--euler] [--reps N] [--duration S] [--csv FILE] */
#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "closed_loop.h"

#define STEPS_PER_CONTROL 10
#define STEPS_PER_ROW 100

static int calls_per_step = 4;
static long calls = 0;
static input_t held;
static double held_fc = 0.0;
static int effector_body = -1;
static long bad_sample_times = 0;

static void control_callback(const mjModel *m, mjData *d) {
  (void)m;
  if (calls % (calls_per_step * STEPS_PER_CONTROL) == 0) {
    long k = calls / (calls_per_step * STEPS_PER_CONTROL);
    double t_k = (double)k / 1000.0;
    if (fabs(d->time - t_k) > 1e-9) bad_sample_times++;
    double x[10];
    for (int i = 0; i < 5; i++) {
      x[i] = d->qpos[i];
      x[5 + i] = d->qvel[i];
    }
    refs_t r = docking_refs(t_k);
    held = paper_controller(x, &r);
    held_fc = wall_force(x, sin(x[2]), cos(x[2]));
  }
  calls++;
  d->ctrl[0] = held.thrust;
  d->ctrl[1] = held.flap;
  d->ctrl[2] = held.f_m;
  d->ctrl[3] = held.f_e;
  d->xfrc_applied[6 * effector_body + 0] = -held_fc;
}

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
  double duration = 60.0;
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
  if (euler) m->opt.integrator = mjINT_EULER;
  calls_per_step = euler ? 1 : 4;
  effector_body = mj_name2id(m, mjOBJ_BODY, "effector");
  mjData *d = mj_makeData(m);
  long steps = (long)(duration / m->opt.timestep + 0.5);
  long nrows = steps / STEPS_PER_ROW + 1;
  double *rows = malloc(sizeof(double) * 11 * nrows);
  mjcb_control = control_callback;
  double best_cpu = 1e300, best_wall = 1e300;
  for (int rep = 0; rep < reps; rep++) {
    mj_resetData(m, d);
    double x0[5] = {0.0, 1.0, 0.0, 0.0, 0.05};
    memcpy(d->qpos, x0, sizeof x0);
    calls = 0;
    bad_sample_times = 0;
    long row = 0;
    double c0 = now(CLOCK_PROCESS_CPUTIME_ID), w0 = now(CLOCK_MONOTONIC);
    for (long n = 0; n <= steps; n++) {
      if (n % STEPS_PER_ROW == 0) {
        rows[11 * row] = n * m->opt.timestep;
        memcpy(&rows[11 * row + 1], d->qpos, 5 * sizeof(double));
        memcpy(&rows[11 * row + 6], d->qvel, 5 * sizeof(double));
        row++;
      }
      if (n == steps) break;
      mj_step(m, d);
    }
    double c1 = now(CLOCK_PROCESS_CPUTIME_ID), w1 = now(CLOCK_MONOTONIC);
    if (c1 - c0 < best_cpu) best_cpu = c1 - c0;
    if (w1 - w0 < best_wall) best_wall = w1 - w0;
    if (calls != calls_per_step * steps || bad_sample_times) {
      fprintf(stderr, "control callback: %ld calls for %ld steps (expected %d per step), %ld samples off their time\n",
              calls, steps, calls_per_step, bad_sample_times);
      return 1;
    }
  }
  printf("{\"peer\": \"mujoco-capi-%s\", \"sim_s\": %g, \"steps\": %ld, \"cpu_s\": %.6f, \"wall_s\": %.6f, "
         "\"steps_per_cpu_s\": %.0f, \"steps_per_wall_s\": %.0f}\n",
         euler ? "euler" : "rk4", duration, steps, best_cpu, best_wall, steps / best_cpu, steps / best_wall);
  if (csv) {
    FILE *f = fopen(csv, "w");
    if (!f) return 1;
    fprintf(f, "t,x,y,theta,d_m,d_e,x_dot,y_dot,theta_dot,d_m_dot,d_e_dot\n");
    for (long i = 0; i < nrows; i++) {
      for (int j = 0; j < 11; j++) fprintf(f, j ? ",%.17g" : "%.17g", rows[11 * i + j]);
      fprintf(f, "\n");
    }
    fclose(f);
  }
  free(rows);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}

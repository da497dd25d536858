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
 * Usage: mujoco_capi MODEL.xml [--euler] [--reps N] [--duration S] [--csv FILE]
 *        mujoco_capi MODEL.xml --threads T --trajectories N [--euler] [--duration S]
 *   the second form: a campaign of N independent trajectories (walls spread as
 *   closed_loop.h's campaign_wall_x), T POSIX threads each with its own mjData taking them in
 *   turn (the control callback's state is thread-local), no rows kept; the JSON line has the
 *   total steps and the process CPU time (all threads). */
#include <mujoco/mujoco.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "closed_loop.h"

#define STEPS_PER_CONTROL 10
#define STEPS_PER_ROW 100

static int calls_per_step = 4;
static int effector_body = -1;
/* per thread: the callback runs on the thread that calls mj_step */
static _Thread_local long calls = 0;
static _Thread_local input_t held;
static _Thread_local double held_fc = 0.0;
static _Thread_local long bad_sample_times = 0;
static _Thread_local double wall_x = WALL_X;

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
    held_fc = wall_force_at(x, sin(x[2]), cos(x[2]), wall_x);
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

/* the threaded campaign */
static const mjModel *campaign_model;
static long campaign_n = 0, campaign_next = 0, campaign_steps = 0, campaign_bad = 0;
static pthread_mutex_t campaign_lock = PTHREAD_MUTEX_INITIALIZER;

static void *campaign_worker(void *arg) {
  long steps = *(const long *)arg;
  mjData *d = mj_makeData(campaign_model);
  for (;;) {
    pthread_mutex_lock(&campaign_lock);
    long i = campaign_next++;
    pthread_mutex_unlock(&campaign_lock);
    if (i >= campaign_n) break;
    mj_resetData(campaign_model, d);
    double x0[5] = {0.0, 1.0, 0.0, 0.0, 0.05};
    memcpy(d->qpos, x0, sizeof x0);
    calls = 0;
    bad_sample_times = 0;
    wall_x = campaign_wall_x(i, campaign_n);
    for (long n = 0; n < steps; n++) mj_step(campaign_model, d);
    pthread_mutex_lock(&campaign_lock);
    campaign_steps += steps;
    if (calls != calls_per_step * steps || bad_sample_times) campaign_bad++;
    pthread_mutex_unlock(&campaign_lock);
  }
  mj_deleteData(d);
  return NULL;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s MODEL.xml [--euler] [--reps N] [--duration S] [--csv FILE]\n", argv[0]);
    return 2;
  }
  int reps = 3, euler = 0, threads = 0;
  long trajectories = 0;
  double duration = 60.0;
  const char *csv = NULL;
  for (int i = 2; i < argc; i++) {
    if (!strcmp(argv[i], "--reps") && i + 1 < argc) reps = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--duration") && i + 1 < argc) duration = atof(argv[++i]);
    else if (!strcmp(argv[i], "--csv") && i + 1 < argc) csv = argv[++i];
    else if (!strcmp(argv[i], "--euler")) euler = 1;
    else if (!strcmp(argv[i], "--threads") && i + 1 < argc) threads = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--trajectories") && i + 1 < argc) trajectories = atol(argv[++i]);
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
  long steps = (long)(duration / m->opt.timestep + 0.5);
  mjcb_control = control_callback;
  if (threads > 0) {
    campaign_model = m;
    campaign_n = trajectories > 0 ? trajectories : threads;
    pthread_t tid[256];
    if (threads > 256) threads = 256;
    double c0 = now(CLOCK_PROCESS_CPUTIME_ID), w0 = now(CLOCK_MONOTONIC);
    for (int t = 0; t < threads; t++) pthread_create(&tid[t], NULL, campaign_worker, &steps);
    for (int t = 0; t < threads; t++) pthread_join(tid[t], NULL);
    double c1 = now(CLOCK_PROCESS_CPUTIME_ID), w1 = now(CLOCK_MONOTONIC);
    if (campaign_bad) {
      fprintf(stderr, "control callback: %ld trajectories with the wrong call count or sample times\n", campaign_bad);
      return 1;
    }
    printf("{\"peer\": \"mujoco-capi-%s, %d threads, %ld trajectories\", \"sim_s\": %g, \"steps\": %ld, \"cpu_s\": %.6f, "
           "\"wall_s\": %.6f, \"steps_per_cpu_s\": %.0f, \"steps_per_wall_s\": %.0f}\n",
           euler ? "euler" : "rk4", threads, campaign_n, duration * campaign_n, campaign_steps, c1 - c0, w1 - w0,
           campaign_steps / (c1 - c0), campaign_steps / (w1 - w0));
    mj_deleteModel(m);
    return 0;
  }
  mjData *d = mj_makeData(m);
  long nrows = steps / STEPS_PER_ROW + 1;
  double *rows = malloc(sizeof(double) * 11 * nrows);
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

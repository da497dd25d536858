/* A hand-written C RK4 of aeroarm's docking closed loop (the "C peer" of benches/peers/run.sh).
 *
 * Full Lagrangian model, paper controller at 1 kHz with zero-order hold, unilateral
 * Kelvin-Voigt wall, RK4 at 1e-4 s, 60 s, rows decimated to 100 Hz into memory. Two ways to
 * solve M(q) q_ddot = rhs, chosen at compile time:
 *   default              assemble M(q) (closed-form entries) and solve with a 5x5 Cholesky,
 *                        what one writes by hand;
 *   -DSOLVE_CLOSED_FORM  the body-frame closed-form elimination aeroarm uses
 *                        (crates/core/src/planar/full_model.rs, accelerations).
 *
 * Usage: rk4_loop [--reps N] [--csv FILE]   prints key=value lines (CPU and wall time).
 *        rk4_loop --threads T --trajectories N   a campaign: N independent 60 s trajectories
 *        (walls spread as campaign_wall_x), T POSIX threads taking them in turn, no rows kept;
 *        prints the same lines with the total steps (CPU time: all threads). */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "closed_loop.h"

#define STEP 1e-4
#define DURATION 60.0
#define STEPS 600000
#define STEPS_PER_CONTROL 10
#define STEPS_PER_ROW 100

/* state derivative f(x, u) of the full model, with the wall (at wall_x) force evaluated at x */
static inline void derivative(const double *x, const input_t *u, double wall_x, double *dx) {
  double s = sin(x[2]), c = cos(x[2]);
  double fc = wall_force_at(x, s, c, wall_x);
  const double mm = M_LINK, me = M_EFF, M = M_UAV, ma = mm + me, mt = M + ma;
  double a = x[3] - H_ARM, b = R_ARM + x[4];
  double thd = x[7], ad = x[8], ld = x[9], thd2 = thd * thd;
#ifdef SOLVE_CLOSED_FORM
  /* body-frame closed form (see crates/core/src/planar/full_model.rs) */
  double bn = mm * R_ARM + me * b;
  double gm_t = -thd2 * R_ARM - 2.0 * thd * ad, gm_n = -thd2 * a;
  double ge_t = -thd2 * b - 2.0 * thd * ad, ge_n = -thd2 * a + 2.0 * thd * ld;
  double r_t = u->flap - c * fc - (mm * gm_t + me * ge_t) - G * mt * s;
  double r_n = u->thrust + s * fc - (mm * gm_n + me * ge_n) - G * mt * c;
  double r_th = C_FLAP * u->flap + fc * (s * b + c * a) - (mm * (R_ARM * gm_n - a * gm_t) + me * (b * ge_n - a * ge_t)) -
                G * (c * bn - ma * a * s);
  double r_dm = u->f_m + s * fc - (mm * gm_n + me * ge_n) - G * ma * c;
  double r_de = u->f_e - c * fc - me * ge_t - G * me * s;
  double schur = J_UAV + J_LINK + J_EFF + mm * M * a * a / (M + mm) + mm * me * x[4] * x[4] / ma;
  double z_t = (r_t - r_de) / (M + mm), z_de = r_de / me - z_t;
  double z_n = (r_n - r_dm) / M, z_dm = r_dm / ma - z_n;
  double y_t = -mm * a / (M + mm), y_de = -a - y_t, y_dm = bn / ma;
  double thdd = (r_th - (-ma * a * z_t + bn * (z_n + z_dm) - me * a * z_de)) / schur;
  double a_t = z_t - y_t * thdd;
  double qdd[5] = {c * a_t - s * z_n, s * a_t + c * z_n, thdd, z_dm - y_dm * thdd, z_de - y_de * thdd};
#else
  /* M(q), closed-form entries (full_model.rs module doc) */
  double Mq[5][5] = {{0}};
  Mq[0][0] = Mq[1][1] = mt;
  Mq[0][2] = -mm * (s * R_ARM + c * a) - me * (s * b + c * a);
  Mq[1][2] = mm * (c * R_ARM - s * a) + me * (c * b - s * a);
  Mq[0][3] = -ma * s;
  Mq[1][3] = ma * c;
  Mq[0][4] = me * c;
  Mq[1][4] = me * s;
  Mq[2][2] = J_UAV + J_LINK + J_EFF + mm * (a * a + R_ARM * R_ARM) + me * (a * a + b * b);
  Mq[2][3] = mm * R_ARM + me * b;
  Mq[2][4] = -me * a;
  Mq[3][3] = ma;
  Mq[4][4] = me;
  /* C(q, q_dot) q_dot + G(q) = sum_i m_i J_i^T (gamma_i + g e_y), + M g e_y */
  double t0 = c, t1 = s, n0 = -s, n1 = c;
  double gm0 = -thd2 * (R_ARM * t0 + a * n0) - 2.0 * thd * ad * t0;
  double gm1 = -thd2 * (R_ARM * t1 + a * n1) - 2.0 * thd * ad * t1 + G;
  double ge0 = -thd2 * (b * t0 + a * n0) + 2.0 * thd * (ld * n0 - ad * t0);
  double ge1 = -thd2 * (b * t1 + a * n1) + 2.0 * thd * (ld * n1 - ad * t1) + G;
  double jm0 = -s * R_ARM - c * a, jm1 = c * R_ARM - s * a, je0 = -s * b - c * a, je1 = c * b - s * a;
  double rhs[5];
  rhs[0] = -s * u->thrust + c * u->flap - fc - (mm * gm0 + me * ge0);
  rhs[1] = c * u->thrust + s * u->flap - (mm * gm1 + me * ge1) - M * G;
  rhs[2] = C_FLAP * u->flap - fc * je0 - (mm * (jm0 * gm0 + jm1 * gm1) + me * (je0 * ge0 + je1 * ge1));
  rhs[3] = u->f_m + fc * s - (mm * (n0 * gm0 + n1 * gm1) + me * (n0 * ge0 + n1 * ge1));
  rhs[4] = u->f_e - fc * c - me * (t0 * ge0 + t1 * ge1);
  /* Cholesky M = L L^T (upper triangle given), then two triangular solves */
  double L[5][5] = {{0}};
  for (int j = 0; j < 5; j++) {
    double d = Mq[j][j];
    for (int k = 0; k < j; k++) d -= L[j][k] * L[j][k];
    L[j][j] = sqrt(d);
    for (int i = j + 1; i < 5; i++) {
      double v = Mq[j][i];
      for (int k = 0; k < j; k++) v -= L[i][k] * L[j][k];
      L[i][j] = v / L[j][j];
    }
  }
  double yv[5], qdd[5];
  for (int i = 0; i < 5; i++) {
    double v = rhs[i];
    for (int k = 0; k < i; k++) v -= L[i][k] * yv[k];
    yv[i] = v / L[i][i];
  }
  for (int i = 4; i >= 0; i--) {
    double v = yv[i];
    for (int k = i + 1; k < 5; k++) v -= L[k][i] * qdd[k];
    qdd[i] = v / L[i][i];
  }
#endif
  for (int i = 0; i < 5; i++) {
    dx[i] = x[5 + i];
    dx[5 + i] = qdd[i];
  }
}

static inline void rk4_step(double *x, const input_t *u, double wall_x, double h) {
  double k1[10], k2[10], k3[10], k4[10], xt[10];
  derivative(x, u, wall_x, k1);
  for (int i = 0; i < 10; i++) xt[i] = x[i] + 0.5 * h * k1[i];
  derivative(xt, u, wall_x, k2);
  for (int i = 0; i < 10; i++) xt[i] = x[i] + 0.5 * h * k2[i];
  derivative(xt, u, wall_x, k3);
  for (int i = 0; i < 10; i++) xt[i] = x[i] + h * k3[i];
  derivative(xt, u, wall_x, k4);
  for (int i = 0; i < 10; i++) x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
}

#define ROWS (STEPS / STEPS_PER_ROW + 1)
static double rows[ROWS][11];

static double now(clockid_t id) {
  struct timespec ts;
  clock_gettime(id, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* one 60 s docking run with the wall at wall_x, rows into `rows` when `record`; returns the
 * number of rows */
static inline int run_at(double wall_x, int record) {
  double x[10] = {0.0, 1.0, 0.0, 0.0, 0.05, 0, 0, 0, 0, 0};
  input_t u = {0};
  int nrow = 0;
  for (long n = 0; n <= STEPS; n++) {
    if (n % STEPS_PER_CONTROL == 0) {
      refs_t r = docking_refs((double)(n / STEPS_PER_CONTROL) / 1000.0);
      u = paper_controller(x, &r);
      if (x[1] < 0.0 || fabs(x[2]) > 1.0) return nrow; /* the scenario's [limits] */
    }
    if (n % STEPS_PER_ROW == 0) {
      if (record) {
        rows[nrow][0] = n * STEP;
        memcpy(&rows[nrow][1], x, sizeof x);
      }
      nrow++;
    }
    if (n == STEPS) break;
    rk4_step(x, &u, wall_x, STEP);
  }
  return nrow;
}

/* the docking scenario itself */
static int run(void) { return run_at(WALL_X, 1); }

/* the threaded campaign: trajectories taken in turn from a shared counter */
static long campaign_n = 0, campaign_next = 0, campaign_rows = 0;
static pthread_mutex_t campaign_lock = PTHREAD_MUTEX_INITIALIZER;

static void *campaign_worker(void *arg) {
  (void)arg;
  for (;;) {
    pthread_mutex_lock(&campaign_lock);
    long i = campaign_next++;
    pthread_mutex_unlock(&campaign_lock);
    if (i >= campaign_n) return NULL;
    int r = run_at(campaign_wall_x(i, campaign_n), 0);
    pthread_mutex_lock(&campaign_lock);
    campaign_rows += r;
    pthread_mutex_unlock(&campaign_lock);
  }
}

int main(int argc, char **argv) {
  int reps = 5, threads = 0;
  long trajectories = 0;
  const char *csv = NULL;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--reps") && i + 1 < argc) reps = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--csv") && i + 1 < argc) csv = argv[++i];
    else if (!strcmp(argv[i], "--threads") && i + 1 < argc) threads = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--trajectories") && i + 1 < argc) trajectories = atol(argv[++i]);
  }
  if (threads > 0) {
    campaign_n = trajectories > 0 ? trajectories : threads;
    pthread_t tid[256];
    if (threads > 256) threads = 256;
    double c0 = now(CLOCK_PROCESS_CPUTIME_ID), w0 = now(CLOCK_MONOTONIC);
    for (int t = 0; t < threads; t++) pthread_create(&tid[t], NULL, campaign_worker, NULL);
    for (int t = 0; t < threads; t++) pthread_join(tid[t], NULL);
    double c1 = now(CLOCK_PROCESS_CPUTIME_ID), w1 = now(CLOCK_MONOTONIC);
    long steps = campaign_n * (long)STEPS;
    printf("threads=%d\ntrajectories=%ld\nsteps=%ld\nrows=%ld\ncpu_s=%.6f\nwall_s=%.6f\nsteps_per_cpu_s=%.0f\n"
           "steps_per_wall_s=%.0f\n",
           threads, campaign_n, steps, campaign_rows, c1 - c0, w1 - w0, steps / (c1 - c0), steps / (w1 - w0));
    return 0;
  }
  double best_cpu = 1e300, best_wall = 1e300;
  int nrow = 0;
  for (int k = 0; k < reps; k++) {
    double c0 = now(CLOCK_PROCESS_CPUTIME_ID), w0 = now(CLOCK_MONOTONIC);
    nrow = run();
    double c1 = now(CLOCK_PROCESS_CPUTIME_ID), w1 = now(CLOCK_MONOTONIC);
    if (c1 - c0 < best_cpu) best_cpu = c1 - c0;
    if (w1 - w0 < best_wall) best_wall = w1 - w0;
  }
  printf("steps=%d\nrows=%d\ncpu_s=%.6f\nwall_s=%.6f\nsteps_per_cpu_s=%.0f\nsteps_per_wall_s=%.0f\n", STEPS, nrow,
         best_cpu, best_wall, STEPS / best_cpu, STEPS / best_wall);
  if (csv) {
    FILE *f = fopen(csv, "w");
    if (!f) return 1;
    fprintf(f, "t,x,y,theta,d_m,d_e,x_dot,y_dot,theta_dot,d_m_dot,d_e_dot\n");
    for (int i = 0; i < nrow; i++) {
      for (int j = 0; j < 11; j++) fprintf(f, j ? ",%.17g" : "%.17g", rows[i][j]);
      fprintf(f, "\n");
    }
    fclose(f);
  }
  return 0;
}

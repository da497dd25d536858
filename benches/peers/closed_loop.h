/* The docking closed loop of aeroarm, written by hand in C, for the peer comparison
 * (benches/peers/run.sh). One header so the hand-written RK4 loop (rk4_loop.c) and the MuJoCo C
 * API driver (mujoco_capi.c) share the controller, the references and the wall law.
 *
 * Same physics and conventions as aeroarm (docs/conventions.md): q = [x, y, theta, d_m, d_e],
 * u = [T, F, f_m, f_e]; the full Lagrangian model with point masses M (c.g.), m_m (O_m), m_e
 * (O_e) and pitch inertia J_uav + J_m + J_e; the paper controller (eqs. 7-9, 16-18, 20-22 with
 * the stabilising sign of kappa_m and eq. 16 on the clamped arm forces); a unilateral
 * Kelvin-Voigt wall acting on the end effector along -x; the docking references (quintic knot
 * blends). Parameters are the defaults of scenarios/docking.toml.
 *
 * What is not the same as aeroarm: contact onset/release are not located inside a step (the
 * force max(k delta + b delta_dot, 0) for delta > 0 is evaluated at every RK4 stage), which is
 * what a hand-written loop normally does. */
#ifndef AEROARM_PEER_CLOSED_LOOP_H
#define AEROARM_PEER_CLOSED_LOOP_H

#include <math.h>

/* ---- parameters (scenarios/docking.toml) ---- */
#define G 9.81
#define M_UAV 1.8
#define J_UAV 0.019
#define M_LINK 0.01
#define J_LINK 1e-4
#define M_EFF 0.1
#define J_EFF 1e-4
#define R_ARM 0.15
#define H_ARM 0.0
#define C_FLAP 0.2
#define WALL_X 1.1
#define WALL_K 1000.0
#define WALL_B 10.0
/* controller gains: Table II k*, lambda* with eps = 0.3, eps_m = 0.2, kP = 80, kD = 0.35 */
#define K1S 1.0
#define K2S 150.0
#define L1S 5.0
#define L2S 150.0
#define EPS 0.3
#define EPS_M 0.2
#define KP 80.0
#define KD 0.35

typedef struct {
  double thrust, flap, f_m, f_e;
} input_t;

/* ---- references: value and first two derivatives ---- */
typedef struct {
  double v, d1, d2;
} sample_t;

static inline sample_t quintic(double t, double t0, double v0, double t1, double v1) {
  sample_t s = {v0, 0.0, 0.0};
  if (t <= t0) return s;
  if (t >= t1) {
    s.v = v1;
    return s;
  }
  double dt = t1 - t0, u = (t - t0) / dt, dv = v1 - v0, u2 = u * u, u3 = u2 * u;
  s.v = v0 + dv * (10.0 * u3 - 15.0 * u2 * u2 + 6.0 * u3 * u2);
  s.d1 = dv * (30.0 * u2 - 60.0 * u3 + 30.0 * u2 * u2) / dt;
  s.d2 = dv * (60.0 * u - 180.0 * u2 + 120.0 * u3) / (dt * dt);
  return s;
}

typedef struct {
  sample_t x, y, d_m, d_e;
} refs_t;

/* docking: x from 0 to 0.75 over [2, 17] s, y = 1, d_m = 0, d_e 0.05 -> 0.20 over [30, 40] s */
static inline refs_t docking_refs(double t) {
  refs_t r;
  r.x = quintic(t, 2.0, 0.0, 17.0, 0.75);
  r.y = (sample_t){1.0, 0.0, 0.0};
  r.d_m = (sample_t){0.0, 0.0, 0.0};
  r.d_e = quintic(t, 30.0, 0.05, 40.0, 0.20);
  return r;
}

/* ---- controller (aeroarm_core::control::Controller::update, kind paper) ---- */
static inline double sat1(double s) { return s < -1.0 ? -1.0 : (s > 1.0 ? 1.0 : s); }
static inline double clampd(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* nested saturation, one component: lambda2 sat(k2/lambda2 (e_dot + lambda1 sat(k1/lambda1 e))) */
static inline double nested(double e, double ed, double k1, double k2, double l1, double l2) {
  return l2 * sat1(k2 / l2 * (ed + l1 * sat1(k1 / l1 * e)));
}

/* x = [q, q_dot]; returns the clamped inputs (Table I ranges) */
static inline input_t paper_controller(const double *x, const refs_t *r) {
  double s = sin(x[2]), c = cos(x[2]);
  /* arm, eqs. (7)-(9), scheduled with eps_m, stabilising sign */
  double k1 = EPS_M * K1S, k2 = EPS_M * K2S, l1 = L1S, l2 = EPS_M * L2S;
  double mg = M_EFF * G;
  double fe_c = s * mg + M_EFF * r->d_e.d2 - nested(x[4] - r->d_e.v, x[9] - r->d_e.d1, k1, k2, l1, l2);
  double fm_c = c * mg + M_EFF * r->d_m.d2 - nested(x[3] - r->d_m.v, x[8] - r->d_m.d1, k1, k2, l1, l2);
  double f_e = clampd(fe_c, -7.0, 7.0), f_m = clampd(fm_c, -7.0, 7.0);
  /* position, eqs. (17)-(18) */
  double pk1 = EPS * K1S, pk2 = EPS * K2S, pl1 = L1S, pl2 = EPS * L2S;
  double vx = -nested(x[0] - r->x.v, x[5] - r->x.d1, pk1, pk2, pl1, pl2);
  double vy = M_UAV * G - nested(x[1] - r->y.v, x[6] - r->y.d1, pk1, pk2, pl1, pl2);
  /* modified thrust vectoring, eqs. (13)-(16) */
  double vc2 = vx * vx + vy * vy;
  double root = sqrt(fmax(vc2 - f_e * f_e, 0.0));
  double theta_c = atan2(-vx, vy) + atan2(-f_e, root);
  /* attitude, eqs. (20)-(22) */
  double tau = -(x[3] - H_ARM) * f_e + (R_ARM + x[4]) * f_m - KP * ((x[2] - theta_c) + KD * x[7]);
  input_t u = {clampd(root + f_m, 0.0, 30.0), clampd(tau / C_FLAP, -3.0, 3.0), f_m, f_e};
  return u;
}

/* ---- wall: unilateral Kelvin-Voigt on the end effector, its surface at wall_x ---- */
static inline double wall_force_at(const double *x, double s, double c, double wall_x) {
  double a = x[3] - H_ARM, b = R_ARM + x[4];
  double delta = x[0] + c * b - s * a - wall_x;
  if (delta <= 0.0) return 0.0;
  double delta_dot = x[5] + (-s * b - c * a) * x[7] - s * x[8] + c * x[9];
  return fmax(WALL_K * delta + WALL_B * delta_dot, 0.0);
}

/* the docking scenario's wall, at WALL_X */
static inline double wall_force(const double *x, double s, double c) { return wall_force_at(x, s, c, WALL_X); }

/* The campaign of the threaded peers: trajectory i of n has its wall at
 * 1.05 + 0.1 (i + 1/2) / n m (the docking Monte Carlo's wall position spread, evenly), the rest
 * of the docking scenario unchanged. */
static inline double campaign_wall_x(long i, long n) { return 1.05 + 0.1 * ((double)i + 0.5) / (double)n; }

#endif

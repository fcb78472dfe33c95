/*
 * flight.c -- six-degree-of-freedom flight of one fragment (docs/model.md sec. 5 and 6).
 *
 * Problem. State y = (r, v, q, omega, theta_rot), 14 components:
 *   r' = v
 *   v' = R(q) F_B / m + (0, 0, -g0)
 *   q' = (1/2) q (x) (0, omega) + k (1 - |q|^2) q          (kinematics + norm stabiliser)
 *   omega' = I^-1 (M_B - omega x I omega)                    (Euler's equations, paper eq. 26)
 *   theta_rot' = |omega|                                     (accumulated rotation angle)
 * with (F_B, M_B) from the surface integral of docs/model.md sec. 4 (fz_aero_eval) at the
 * body-frame air-relative velocity V_B = R^T (v - wind(h)), h = z - z_ground the height above the
 * ground. The atmosphere and the wind take h: site_altitude is the altitude of the ground plane.
 *
 * Integration. CVODE Adams-Moulton with fixed-point iteration (the problem is not stiff,
 * docs/model.md sec. 6), per-component tolerances (an error-weight function: rtol and atol_r,
 * atol_v, atol_w as usual, the quaternion by atol_q alone, see cv_ewt), driven in CV_ONE_STEP mode
 * so that every internal step can be inspected through CVODE's dense output (CVodeGetDky):
 *   - ground impact is CVODE's root function (located on the interpolant), the ring crossings
 *     are found on the same interpolant by safeguarded Newton iteration;
 *   - the apex (v_z = 0) and the minimum speed (v . dv/dt = 0) are bracketed between the ends of
 *     a step and refined by bisection on the same step's interpolating polynomial;
 *   - output samples at multiples of dt_out are interpolated inside the step that contains them.
 * One SUNContext and one CVODE memory live in an fz_solver and are reused across flights with
 * CVodeReInit (docs/model.md sec. 6: one per thread).
 *
 * This file holds the options, the right-hand side, the CVODE callbacks, the solver's lifecycle,
 * the tumbling switch, the input checks and fz_fly's loop; what the loop reads off the
 * interpolant after each step (samples, apex and minimum speed, rings, the end state) is in
 * flight_observe.c, the ground contact and the ricochet's restart in flight_contact.c, and what
 * they share (the state's layout, struct fz_solver, the flight's bookkeeping) in
 * flight_internal.h.
 */
#include "flight_internal.h"
#include "nvec.h"

#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <stdio.h> /* snprintf only: no I/O */
#include <stdlib.h>
#include <string.h>
#include <time.h>

/*
 * Quaternion norm stabiliser q' += k (1 - |q|^2) q with k = FZ_QSTAB |omega|.
 * The kinematic term conserves |q| exactly, so only the integrator's truncation error moves it;
 * with eps = |q|^2 - 1 the stabiliser gives eps' = -2 k eps, a relaxation at 2 * FZ_QSTAB per
 * radian turned. Tying k to |omega| follows the source of the drift (error per radian of
 * rotation: a fragment at rest does not drift and gets no correction) and keeps the stabiliser
 * slower than the step rate: at the default tolerances a step turns the body by ~0.06 rad, so
 * h * 2k ~ 0.04, inside the small real stability interval of the high-order Adams formulas and
 * far below the fixed-point limit h * gamma * L < 1: the term adds no stiffness and does not
 * limit the step. The drift is then held at an equilibrium instead of growing with the angle.
 * Measured at atol_q = 1e-11 (max ||q| - 1|, steps): pure spin 314 rad/s for 10 s:
 * FZ_QSTAB 0.1: 1.0e-9, 0.3: 3.4e-10, 0.5: 2.1e-10 at the same step count; paper 15 deg flight:
 * 1.7e-10, 1.5e-10, 1.4e-10, and at FZ_QSTAB = 1 the steps grow by 1.7x, at 10 by 7x (the
 * stiffness shows). Without the term (k = 0) the drift grows with the angle turned.
 */
#define FZ_QSTAB 0.3

/* Absolute tolerance of the accumulated rotation angle [rad]: generous, the angle is a plain
 * quadrature of |omega| (already controlled through atol_w) and is only reported. */
#define FZ_ATOL_ROT 1e-3

/* ------------------------------------------------------------------ */
/* Options                                                             */
/* ------------------------------------------------------------------ */

void fz_flight_opts_default(fz_flight_opts *o) {
  memset(o, 0, sizeof *o);
  o->g0 = 9.80665;
  o->z_ground = 0.0;
  o->t_max = 600.0;
  o->rtol = 1e-6;
  o->atol_r = 1e-4;
  o->atol_v = 1e-4;
  o->atol_q = 1e-11; /* ||q| - 1| <= 1e-9 (docs/model.md sec. 1): see cv_ewt */
  o->atol_w = 1e-4;
  o->max_steps = 1000000;
  o->max_order = 12;
  o->dt_out = 0.0;
  o->n_rings = 0;
  o->extrema = 1;
}

static fz_status check_positive(const char *name, double x, const char *unit, fz_error *err) {
  if (!(isfinite(x) && x > 0.0))
    return fz_error_set(err, FZ_EINPUT, "flight option %s = %g must be positive and finite%s", name,
                        x, unit);
  return FZ_OK;
}

fz_status fz_flight_opts_check(const fz_flight_opts *o, fz_error *err) {
  fz_status st;
  if (!o)
    return fz_error_set(err, FZ_EINPUT, "flight options: NULL pointer");
  if (!(isfinite(o->g0) && o->g0 >= 0.0))
    return fz_error_set(err, FZ_EINPUT, "flight option g0 = %g must be >= 0 and finite [m/s^2]",
                        o->g0);
  if (!isfinite(o->z_ground))
    return fz_error_set(err, FZ_EINPUT, "flight option z_ground = %g must be finite [m]",
                        o->z_ground);
  if ((st = check_positive("t_max", o->t_max, " [s]", err)) != FZ_OK)
    return st;
  if (!(isfinite(o->rtol) && o->rtol > 0.0 && o->rtol < 1.0))
    return fz_error_set(err, FZ_EINPUT, "flight option rtol = %g must be in (0, 1)", o->rtol);
  if ((st = check_positive("atol_r", o->atol_r, " [m]", err)) != FZ_OK ||
      (st = check_positive("atol_v", o->atol_v, " [m/s]", err)) != FZ_OK ||
      (st = check_positive("atol_q", o->atol_q, "", err)) != FZ_OK ||
      (st = check_positive("atol_w", o->atol_w, " [rad/s]", err)) != FZ_OK)
    return st;
  if (o->max_steps <= 0)
    return fz_error_set(err, FZ_EINPUT, "flight option max_steps = %ld must be positive",
                        o->max_steps);
  if (o->max_order < 1 || o->max_order > 12)
    return fz_error_set(err, FZ_EINPUT,
                        "flight option max_order = %d must be 1 to 12 (Adams-Moulton orders)",
                        o->max_order);
  if (!(isfinite(o->dt_out) && o->dt_out >= 0.0))
    return fz_error_set(err, FZ_EINPUT, "flight option dt_out = %g must be >= 0 and finite [s]",
                        o->dt_out);
  if (o->extrema != 0 && o->extrema != 1)
    return fz_error_set(err, FZ_EINPUT,
                        "flight option extrema = %d must be 0 (step ends) or 1 (interpolated)",
                        o->extrema);
  if (o->n_rings < 0 || o->n_rings > FZ_MAX_RINGS)
    return fz_error_set(err, FZ_EINPUT, "flight option n_rings = %d must be 0 to %d", o->n_rings,
                        FZ_MAX_RINGS);
  for (int k = 0; k < o->n_rings; k++)
    if (!(isfinite(o->rings[k]) && o->rings[k] > 0.0))
      return fz_error_set(err, FZ_EINPUT, "flight option rings[%d] = %g must be positive [m]", k,
                          o->rings[k]);
  if ((st = fz_terrain_check(o->terrain, err)) != FZ_OK)
    return st;
  return fz_ground_check(&o->ground, err);
}

/* ------------------------------------------------------------------ */
/* Right-hand side (docs/model.md sec. 5)                             */
/* ------------------------------------------------------------------ */

/* The right-hand side; tumbling = 1 takes the tumble average of the pressure law (docs/model.md
 * sec. 4.10) instead of the surface integral at the current attitude. */
static void rhs(const fz_flight_problem *p, const fz_flight_opts *o, int tumbling,
                const double y[14], double dy[14]) {
  const fz_body *b = p->body;
  const double *v = y + IV, *q = y + IQ, *w = y + IW;
  double qu[4], R[9];
  attitude(q, qu, R);

  const double h = y[IR + 2] - o->z_ground;
  const fz_air air = fz_atmosphere_air(p->atm, h);
  double F[3] = {0.0, 0.0, 0.0}, M[3] = {0.0, 0.0, 0.0};
  /* In vacuum the force and moment vanish identically: skip the surface integral. */
  if (air.rho > 0.0) {
    double vrel[3], VB[3];
    fz_aero_result ar;
    relative_velocity(p->atm, h, v, R, vrel, VB);
    if (tumbling)
      fz_aero_eval_tumbling(p->aero, VB, air.rho, air.a, &ar);
    else
      fz_aero_eval(p->aero, VB, w, air.rho, air.a, &ar);
    for (int i = 0; i < 3; i++) {
      F[i] = ar.F[i];
      M[i] = ar.M[i];
    }
  }

  double FE[3];
  fz_m3_mul(R, F, FE);
  for (int i = 0; i < 3; i++) {
    dy[IR + i] = v[i];
    dy[IV + i] = FE[i] / b->mass;
  }
  dy[IV + 2] -= o->g0;

  if (tumbling || !fz_aero_uses_attitude(p->aero)) {
    /* 3DOF point mass on the mean area, or the tumble average: the attitude and the spin do not
     * enter the force, so they are held (fz_aero_uses_attitude); the rotation angle still grows
     * at |omega|. */
    for (int i = 0; i < 4; i++)
      dy[IQ + i] = 0.0;
    for (int i = 0; i < 3; i++)
      dy[IW + i] = 0.0;
    dy[IA] = fz_v3_norm(w);
    return;
  }
  /* q' = (1/2) q (x) (0, omega) on the state q itself (not qu): the product then conserves |q|
   * exactly and only the stabiliser (FZ_QSTAB above) acts on the norm. */
  const double wq[4] = {0.0, w[0], w[1], w[2]};
  double qd[4];
  fz_q_mul(q, wq, qd);
  const double om = fz_v3_norm(w);
  const double q2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  const double ks = FZ_QSTAB * om * (1.0 - q2);
  for (int i = 0; i < 4; i++)
    dy[IQ + i] = 0.5 * qd[i] + ks * q[i];

  /* Euler's equations in principal axes (paper eq. 26). */
  const double Iw[3] = {b->I[0] * w[0], b->I[1] * w[1], b->I[2] * w[2]};
  double gyro[3];
  fz_v3_cross(w, Iw, gyro);
  for (int i = 0; i < 3; i++)
    dy[IW + i] = (M[i] - gyro[i]) / b->I[i];

  dy[IA] = om;
}

void fz_flight_rhs(const fz_flight_problem *p, const fz_flight_opts *o, const double y[14],
                   double dy[14]) {
  rhs(p, o, 0, y, dy);
}

/* ------------------------------------------------------------------ */
/* CVODE callbacks                                                     */
/* ------------------------------------------------------------------ */

static int cv_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *data) {
  const fz_solver *s = data;
  double *dy = NV_DATA_S(ydot);
  (void)t;
  rhs(s->p, s->o, s->tumbling, NV_DATA_S(y), dy);
  /* A non-finite derivative (e.g. an iterate far off the trajectory) is a recoverable failure:
   * CVODE retries with a smaller step, and reports CV_REPTD_RHSFUNC_ERR if that never helps. */
  for (int i = 0; i < NEQ; i++)
    if (!isfinite(dy[i]))
      return 1;
  return 0;
}

/* The gap between the body and the ground at state y: the root function of the ground.
 * On the plane z = z_ground (no terrain, or where the terrain is level) z - z_ground, less the
 * depth of the body's lowest point when the ground has ricochets (its lowest point meets it,
 * docs/ground-and-criteria.md sec. 1.1; the absorbing ground keeps the centre, as before ground
 * types). On a slope, the surface is taken as the tangent plane below the centre (docs/model.md
 * sec. 9.1): the centre's distance from it, (z - z_g(x, y)) n_z, less the body's extent along
 * the normal n, sqrt(sum (a_i (R^T n)_i)^2), the support function of the ellipsoid in -n. */
static double ground_gap(const fz_flight_problem *p, const fz_flight_opts *o, int contact_root,
                         const double *y) {
  double n[3];
  const double zg = fz_terrain_height(o->terrain, o->z_ground, y[IR], y[IR + 1], n);
  if (n[0] == 0.0 && n[1] == 0.0) {
    double g = y[IR + 2] - zg;
    if (contact_root)
      g -= fz_ground_support(p->body, y + IQ);
    return g;
  }
  double g = (y[IR + 2] - zg) * n[2];
  if (contact_root) {
    double qu[4], R[9], nb[3];
    attitude(y + IQ, qu, R);
    fz_m3_tmul(R, n, nb);
    const fz_body *b = p->body;
    const double a = b->a * nb[0], bb = b->b * nb[1], c = b->c * nb[2];
    g -= sqrt(a * a + bb * bb + c * c);
  }
  return g;
}

double fz_flight_gap(const fz_flight *f, const double *y) {
  return ground_gap(f->p, f->o, f->s->contact_root, y);
}

/* g = the gap to the ground (ground_gap): ground impact (direction -1), the one root function
 * CVODE locates. The rings are found on the same interpolant by fz_flight_scan_rings (one root
 * function per ring cost more than the rest of the step with 250 rings: CVODE evaluates all of
 * them at every step and again at every iteration of its root search). */
static int cv_roots(sunrealtype t, N_Vector yv, sunrealtype *g, void *data) {
  const fz_solver *s = data;
  (void)t;
  g[0] = ground_gap(s->p, s->o, s->contact_root, NV_DATA_S(yv));
  return 0;
}

/* Error weights ewt_i = 1 / (rtol |y_i| + atol_i) (CVODE's per-component tolerances), except
 * that the quaternion has the absolute tolerance atol_q alone: its components are bounded by 1
 * and pass through 0, so a relative tolerance means nothing for them, and with rtol applied
 * the norm error is ~3 rtol (3e-6 at rtol 1e-6 on the paper flight), far from the 1e-9 of
 * docs/model.md sec. 1. With atol_q alone, max ||q| - 1| is 15 to 35 atol_q, and the attitude,
 * which sets the step size of a tumbling fragment, is resolved independently of rtol. */
static int cv_ewt(N_Vector yv, N_Vector ewtv, void *data) {
  const fz_solver *s = data;
  const double *y = NV_DATA_S(yv), *at = NV_DATA_S(s->atol);
  double *ewt = NV_DATA_S(ewtv);
  const double rtol = s->o->rtol;
  for (int i = 0; i < NEQ; i++) {
    const double rt = (i >= IQ && i < IQ + 4) ? 0.0 : rtol;
    ewt[i] = 1.0 / (rt * fabs(y[i]) + at[i]);
  }
  return 0;
}

static void cv_error(int code, const char *module, const char *function, char *msg, void *data) {
  fz_solver *s = data;
  (void)module;
  /* Warnings (CV_WARNING) are not failures; a failure's message is kept for the result. */
  if (code < 0)
    snprintf(s->cvmsg, sizeof s->cvmsg, "%s (in %s)", msg, function);
}

/* ------------------------------------------------------------------ */
/* Solver lifecycle                                                    */
/* ------------------------------------------------------------------ */

fz_solver *fz_solver_create(fz_error *err) {
  fz_solver *s = calloc(1, sizeof *s);
  if (!s) {
    fz_error_set(err, FZ_ENOMEM, "fz_solver_create: out of memory");
    return NULL;
  }
  if (SUNContext_Create(NULL, &s->ctx) != 0)
    goto fail;
  s->y = fz_nvec_new(NEQ, s->ctx); /* CVODE and the solver clone theirs from y */
  s->atol = N_VNew_Serial(NEQ, s->ctx);
  s->dky = fz_nvec_new(NEQ, s->ctx);
  s->dky1 = fz_nvec_new(NEQ, s->ctx);
  if (!s->y || !s->atol || !s->dky || !s->dky1)
    goto fail;
  N_VConst(0.0, s->y);
  N_VConst(1.0, s->atol);
  s->cv = CVodeCreate(CV_ADAMS, s->ctx);
  if (!s->cv)
    goto fail;
  /* Route messages before anything can fail, so that nothing reaches stderr. */
  if (CVodeSetErrHandlerFn(s->cv, cv_error, s) != CV_SUCCESS)
    goto fail;
  /* m = 0: plain fixed-point (functional) iteration, the classical Adams corrector. */
  s->nls = SUNNonlinSol_FixedPoint(s->y, 0, s->ctx);
  if (!s->nls)
    goto fail;
  return s;
fail:
  fz_solver_free(s);
  fz_error_set(err, FZ_ENOMEM, "fz_solver_create: could not create the CVODE context/memory");
  return NULL;
}

void fz_solver_free(fz_solver *s) {
  if (!s)
    return;
  if (s->cv)
    CVodeFree(&s->cv);
  if (s->nls)
    SUNNonlinSolFree(s->nls);
  if (s->y)
    N_VDestroy(s->y);
  if (s->atol)
    N_VDestroy(s->atol);
  if (s->dky)
    N_VDestroy(s->dky);
  if (s->dky1)
    N_VDestroy(s->dky1);
  if (s->ctx)
    SUNContext_Free(&s->ctx);
  free(s);
}

/* ------------------------------------------------------------------ */
/* One flight                                                          */
/* ------------------------------------------------------------------ */

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The direction of the air-relative velocity in the body frame (zero vector at rest). */
static void flow_direction(const fz_flight *f, const double *y, double u[3]) {
  double qu[4], R[9], vrel[3];
  attitude(y + IQ, qu, R);
  relative_velocity(f->p->atm, y[IR + 2] - f->o->z_ground, y + IV, R, vrel, u);
  const double n = fz_v3_norm(u);
  for (int i = 0; i < 3; i++)
    u[i] = n > 0.0 ? u[i] / n : 0.0;
}

/* Restart the integration at t from the state in s->y after an event that changes the
 * right-hand side or the state (the tumbling switch, a ricochet): CVODE's history belongs to the
 * old trajectory. The flight-wide step and evaluation counts are carried over (steps_before,
 * rhs_before); CVodeReInit clears the one-shot stop time, which is set again while t is short of
 * it; v . dv/dt jumps with the force, so the minimum-speed bracket starts on the next step's
 * polynomial. The root functions and their directions stay as they are. */
int fz_flight_restart(fz_flight *f, double t) {
  fz_solver *s = f->s;
  long n = 0;
  if (CVodeGetNumSteps(s->cv, &n) == CV_SUCCESS)
    s->steps_before += n;
  if (CVodeGetNumRhsEvals(s->cv, &n) == CV_SUCCESS)
    s->rhs_before += n;
  f->have_g = 0;
  int flag = CVodeReInit(s->cv, t, s->y);
  if (flag == CV_SUCCESS && t < f->o->t_max)
    flag = CVodeSetStopTime(s->cv, f->o->t_max);
  return flag;
}

/* The tumbling switch (docs/model.md sec. 4.10), after the step that ended at (t, y): the angle
 * between the step's two flow directions is added to the swept angle; once it reaches the model's
 * switch angle the flight continues from (t, y) with the tumble average, restarted with
 * CVodeReInit because the right-hand side changes there. Step ends sample the flow direction at
 * CVODE's step size, a few degrees of rotation at the hazard tolerances, so the sum is the swept
 * arc to a few per cent. */
static int tumble_check(fz_flight *f, double t) {
  fz_solver *s = f->s;
  if (s->tumbling || !(s->tumble_angle > 0.0))
    return CV_SUCCESS;
  double u[3];
  flow_direction(f, NV_DATA_S(s->y), u);
  const double c = fz_v3_dot(u, s->u_last);
  s->swept += acos(c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c));
  memcpy(s->u_last, u, sizeof u);
  if (s->swept < s->tumble_angle)
    return CV_SUCCESS;
  s->tumbling = 1;
  f->res->t_tumble = t;
  const double *y = NV_DATA_S(s->y);
  fz_state *st = &f->res->at_tumble;
  memcpy(st->r, y + IR, sizeof st->r);
  memcpy(st->v, y + IV, sizeof st->v);
  memcpy(st->q, y + IQ, sizeof st->q);
  memcpy(st->w, y + IW, sizeof st->w);
  return fz_flight_restart(f, t);
}

/* Record a failure: the result says why, the call returns FZ_ESOLVER (never a silent result). */
static fz_status fail_cvode(fz_flight *f, int flag, const char *what) {
  fz_flight_result *res = f->res;
  char *name = CVodeGetReturnFlagName(flag);
  const char *msg = f->s->cvmsg[0] ? f->s->cvmsg : what;
  res->end = FZ_END_FAILED;
  res->cvode_flag = flag;
  /* CVODE's message is cut to fit the reason (flag names are <= 24 characters); the full
   * text goes into err. */
  snprintf(res->reason, sizeof res->reason, "%.24s: %.120s", name ? name : "CV_UNKNOWN", msg);
  fz_status st = fz_error_set(f->err, FZ_ESOLVER, "flight failed at t = %.9g s: %s: %s", f->tlast,
                              name ? name : "CV_UNKNOWN", msg);
  free(name);
  return st;
}

static fz_status check_input(const fz_solver *s, const fz_flight_problem *p, const fz_state *s0,
                             const fz_flight_opts *o, const fz_flight_result *res, fz_error *err) {
  if (!s || !p || !p->body || !p->aero || !p->atm || !s0 || !o || !res)
    return fz_error_set(err, FZ_EINPUT,
                        "fz_fly: NULL argument (solver, problem body/aero/atm, state, "
                        "options and result are required)");
  fz_status st = fz_flight_opts_check(o, err);
  if (st != FZ_OK)
    return st;
  static const char *const name[13] = {"r[0]", "r[1]", "r[2]", "v[0]", "v[1]", "v[2]", "q[0]",
                                       "q[1]", "q[2]", "q[3]", "w[0]", "w[1]", "w[2]"};
  const double *x[13] = {&s0->r[0], &s0->r[1], &s0->r[2], &s0->v[0], &s0->v[1],
                         &s0->v[2], &s0->q[0], &s0->q[1], &s0->q[2], &s0->q[3],
                         &s0->w[0], &s0->w[1], &s0->w[2]};
  for (int i = 0; i < 13; i++)
    if (!isfinite(*x[i]))
      return fz_error_set(err, FZ_EINPUT, "initial state %s = %g is not finite", name[i], *x[i]);
  const double qn =
      sqrt(s0->q[0] * s0->q[0] + s0->q[1] * s0->q[1] + s0->q[2] * s0->q[2] + s0->q[3] * s0->q[3]);
  if (!(qn > 1e-150))
    return fz_error_set(err, FZ_EINPUT, "initial state q = (%g, %g, %g, %g) has zero norm",
                        s0->q[0], s0->q[1], s0->q[2], s0->q[3]);
  /* A start below the ground is a setup error, not an impact. */
  const double zg = fz_terrain_height(o->terrain, o->z_ground, s0->r[0], s0->r[1], NULL);
  if (s0->r[2] < zg)
    return fz_error_set(err, FZ_EINPUT,
                        "initial state r[2] = z = %g m is below the ground %s = %g m", s0->r[2],
                        o->terrain ? "(terrain) there, z_g" : "plane z_ground", zg);
  return FZ_OK;
}

#define CV_TRY(call)                                                                               \
  do {                                                                                             \
    const int flag_ = (call);                                                                      \
    if (flag_ < 0)                                                                                 \
      return fail_cvode(&f, flag_, #call);                                                         \
  } while (0)

fz_status fz_fly(fz_solver *s, const fz_flight_problem *p, const fz_state *s0,
                 const fz_flight_opts *o, fz_sample_fn sample, void *user, fz_flight_result *res,
                 fz_error *err) {
  const double wall0 = now_s();
  fz_status st = check_input(s, p, s0, o, res, err);
  if (st != FZ_OK)
    return st;

  memset(res, 0, sizeof *res);
  res->n_rings = o->n_rings;
  for (int k = 0; k < o->n_rings; k++)
    res->rings[k].radius = o->rings[k];

  s->p = p;
  s->o = o;
  s->xs = s0->r[0];
  s->ys = s0->r[1];
  s->x0 = o->ring_origin_set ? o->ring_origin[0] : s0->r[0];
  s->y0 = o->ring_origin_set ? o->ring_origin[1] : s0->r[1];
  s->cvmsg[0] = '\0';
  s->contact_root = o->ground.type != FZ_GROUND_ABSORBING;
  fz_flight_sort_rings(s, o);

  fz_flight f;
  memset(&f, 0, sizeof f);
  f.s = s;
  f.p = p;
  f.o = o;
  f.sample = sample;
  f.user = user;
  f.res = res;
  f.err = err;
  f.t_sampled = -1.0;
  f.next_k = 1;
  {
    const double dx = s0->r[0] - s->x0, dy = s0->r[1] - s->y0;
    f.g_ring_a = dx * dx + dy * dy;
  }

  /* Initial state; q is normalised once here so that |q| - 1 starts at round-off. */
  double *y = NV_DATA_S(s->y);
  const double qn =
      sqrt(s0->q[0] * s0->q[0] + s0->q[1] * s0->q[1] + s0->q[2] * s0->q[2] + s0->q[3] * s0->q[3]);
  for (int i = 0; i < 3; i++) {
    y[IR + i] = s0->r[i];
    y[IV + i] = s0->v[i];
    y[IW + i] = s0->w[i];
  }
  for (int i = 0; i < 4; i++)
    y[IQ + i] = s0->q[i] / qn;
  y[IA] = 0.0;
  memcpy(f.ylast, y, sizeof f.ylast);
  f.tlast = 0.0;
  res->apex = y[IR + 2];
  res->vmin = fz_v3_norm(y + IV);

  double *at = NV_DATA_S(s->atol);
  for (int i = 0; i < 3; i++) {
    at[IR + i] = o->atol_r;
    at[IV + i] = o->atol_v;
    at[IW + i] = o->atol_w;
  }
  for (int i = 0; i < 4; i++)
    at[IQ + i] = o->atol_q;
  at[IA] = FZ_ATOL_ROT;

  if (!s->initialised) {
    CV_TRY(CVodeInit(s->cv, cv_rhs, 0.0, s->y));
    CV_TRY(CVodeSetNonlinearSolver(s->cv, s->nls));
    CV_TRY(CVodeSetUserData(s->cv, s));
    /* A root function that is exactly zero at t = 0 (a start on the ground plane) is handled
     * below; CVODE's warning about it is not needed. */
    CV_TRY(CVodeSetNoInactiveRootWarn(s->cv));
    s->initialised = 1;
  } else {
    CV_TRY(CVodeReInit(s->cv, 0.0, s->y));
  }
  CV_TRY(CVodeWFtolerances(s->cv, cv_ewt));
  CV_TRY(CVodeSetMaxOrd(s->cv, o->max_order));
  /* CV_ONE_STEP takes one step per call, so CVODE's per-call limit never applies; the
   * flight-wide max_steps is enforced in the loop below. Stop time: one-shot, cleared by
   * CVodeReInit (SUNDIALS 6.4 has no CVodeClearStopTime), so set for every flight. */
  CV_TRY(CVodeSetMaxNumSteps(s->cv, o->max_steps));
  CV_TRY(CVodeSetStopTime(s->cv, o->t_max));
  /* Reset the root functions completely (count and CVODE's per-root activity flags). */
  CV_TRY(CVodeRootInit(s->cv, 0, NULL));
  CV_TRY(CVodeRootInit(s->cv, 1, cv_roots));
  s->rootdir[0] = -1;
  CV_TRY(CVodeSetRootDirection(s->cv, s->rootdir));

  s->tumble_angle = fz_aero_tumble_angle(p->aero);
  s->tumbling = 0;
  s->swept = 0.0;
  s->steps_before = s->rhs_before = 0;
  res->t_tumble = -1.0;
  flow_direction(&f, y, s->u_last);

  int aborted = 0;
  if (sample && o->dt_out > 0.0 && fz_flight_emit_sample(&f, 0.0, y) != 0)
    aborted = 1;

  /* A start on the ground plane that is not moving up is an impact at t = 0: CVODE's root
   * finding ignores a root function that is zero at the initial time. */
  const int grounded = ground_gap(p, o, 0, y) == 0.0 && !(y[IV + 2] > 0.0);
  if (grounded)
    res->end = FZ_END_GROUND;

  int done = grounded;
  /* A ground with ricochet: a body that starts touching the plane and not rising is in contact
   * at t = 0 (the root function starts at or below zero, where CVODE would never see it fall
   * through zero). */
  if (!done && !aborted && s->contact_root && ground_gap(p, o, 1, y) <= 0.0 && !(y[IV + 2] > 0.0)) {
    double t0 = 0.0;
    st = fz_flight_contact_event(&f, &t0, y, &done);
    if (st != FZ_OK) {
      res->wall_s = now_s() - wall0;
      return st;
    }
  }
  while (!done && !aborted) {
    sunrealtype tret = 0.0;
    const int flag = CVode(s->cv, o->t_max, s->y, &tret, CV_ONE_STEP);
    if (flag < 0) {
      fz_flight_finish(&f, f.tlast, f.ylast);
      res->wall_s = now_s() - wall0;
      return fail_cvode(&f, flag, "CVode failed");
    }
    int fl = fz_flight_scan_extrema(&f, f.tlast, tret, y);
    if (fl == CV_SUCCESS)
      fl = fz_flight_scan_rings(&f, f.tlast, tret, y);
    if (fl == CV_SUCCESS)
      fl = fz_flight_emit_samples(&f, tret, &aborted);
    if (fl != CV_SUCCESS) {
      fz_flight_finish(&f, f.tlast, f.ylast);
      res->wall_s = now_s() - wall0;
      return fail_cvode(&f, fl, "CVodeGetDky failed inside the last step");
    }
    f.tlast = tret;
    memcpy(f.ylast, y, sizeof f.ylast);
    if (aborted)
      break;

    if (flag == CV_ROOT_RETURN) {
      int found[1];
      CV_TRY(CVodeGetRootInfo(s->cv, found));
      if (found[0] != 0 && !s->contact_root) {
        res->end = FZ_END_GROUND;
        done = 1;
      } else if (found[0] != 0) {
        fz_status cst = fz_flight_contact_event(&f, &tret, y, &done);
        if (cst != FZ_OK) {
          res->wall_s = now_s() - wall0;
          return cst;
        }
      }
    }
    if (!done && (flag == CV_TSTOP_RETURN || tret >= o->t_max)) {
      res->end = FZ_END_TMAX;
      done = 1;
    }
    if (!done)
      CV_TRY(tumble_check(&f, tret));
    if (!done) {
      long nst = 0;
      CV_TRY(CVodeGetNumSteps(s->cv, &nst));
      nst += s->steps_before;
      if (nst >= o->max_steps) {
        /* The same condition CVODE reports as CV_TOO_MUCH_WORK in CV_NORMAL mode, here for the
         * whole flight. */
        fz_flight_finish(&f, f.tlast, f.ylast);
        res->wall_s = now_s() - wall0;
        snprintf(s->cvmsg, sizeof s->cvmsg,
                 "max_steps = %ld internal steps reached before the flight ended (t = %.9g s)",
                 o->max_steps, tret);
        return fail_cvode(&f, CV_TOO_MUCH_WORK, "");
      }
    }
  }

  fz_flight_finish(&f, f.tlast, f.ylast);
  if (!aborted && sample && o->dt_out > 0.0 && f.t_sampled != f.tlast &&
      fz_flight_emit_sample(&f, f.tlast, f.ylast) != 0)
    aborted = 1;
  res->wall_s = now_s() - wall0;
  if (aborted) {
    res->end = FZ_END_FAILED;
    res->cvode_flag = 0;
    snprintf(res->reason, sizeof res->reason, "stopped by the sample callback at t = %.9g s",
             f.t_sampled);
    return fz_error_set(err, FZ_ESOLVER, "flight %s", res->reason);
  }
  return FZ_OK;
}

/* Flight (docs/model.md sec. 5 and 6): trajectories against closed forms, events, dense output,
 * bad input, solver failure and solver reuse. */
#include <criterion/criterion.h>
#include <criterion/redirect.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fragzone.h"
#include "fz_test.h"
#include <cvode/cvode.h> /* CVODE's return flags */

static const double deg = M_PI / 180.0;

/* The paper fragment: semi-axes 10, 6, 4 mm, m = 7.89 g. */
static void rig_init(rig *r, fz_aero_preset preset) {
  fzt_rig_init(r, 0.010, 0.006, 0.004, 7.89e-3, NULL, preset);
}

static void rig_vacuum(rig *r) {
  r->atm.model = FZ_ATM_CONSTANT;
  r->atm.rho = 0.0;
}

/* rtol 1e-10 with absolute tolerances far below it: the default atol_r = 1e-4 m would
 * otherwise dominate on a 100 m trajectory. */
static void vacuum_tolerances(fz_flight_opts *o) {
  o->rtol = 1e-10;
  o->atol_r = o->atol_v = 1e-10;
}

static void rig_free(rig *r) {
  fzt_rig_free(r);
}

/* The paper's 15 degree case (docs/model.md sec. 1 and the source paper): V0 = 1000 m/s in the x-z
 * plane from z0 = 0.2 m, alpha = beta = gamma = 45 deg, omega = 314.16 rad/s about each axis,
 * g0 = 9.80352, US 1976 at 518 m (Sarajevo), newtonian preset. */
static fz_state paper_state(double elev_deg) {
  fz_state s = {{0.0, 0.0, 0.2},
                {1000.0 * cos(elev_deg * deg), 0.0, 1000.0 * sin(elev_deg * deg)},
                {1.0, 0.0, 0.0, 0.0},
                {314.16, 314.16, 314.16}};
  fz_quat_from_abg(45 * deg, 45 * deg, 45 * deg, s.q);
  return s;
}

static void rig_paper(rig *r) {
  rig_init(r, FZ_AERO_NEWTONIAN);
  r->atm.site_altitude = 518.0;
  r->o.g0 = 9.80352;
}

static double relerr(double x, double ref) {
  return fabs(x - ref) / fabs(ref);
}

/* ------------------------------------------------------------------ */
/* Vacuum: the parabola                                                */
/* ------------------------------------------------------------------ */

typedef struct {
  double g, z0, vx, vz;
} parabola;

static double par_tof(const parabola *k) {
  return (k->vz + sqrt(k->vz * k->vz + 2.0 * k->g * k->z0)) / k->g;
}
static double par_apex(const parabola *k) {
  return k->z0 + k->vz * k->vz / (2.0 * k->g);
}

/* 100 m/s at 30 deg from 2 m: no spin, so CVODE's steps are long (the motion is a polynomial)
 * and the apex lies deep inside a step: only the dense refinement finds it to 1e-8. */
static void fly_vacuum(rig *r, parabola *k, fz_flight_result *res, trace *tr) {
  rig_init(r, FZ_AERO_NEWTONIAN);
  rig_vacuum(r);
  r->o.g0 = 9.81;
  vacuum_tolerances(&r->o);
  k->g = 9.81;
  k->z0 = 2.0;
  k->vx = 100.0 * cos(30 * deg);
  k->vz = 100.0 * sin(30 * deg);
  const fz_state s0 = {{0.0, 0.0, k->z0}, {k->vx, 0.0, k->vz}, {1.0, 0.0, 0.0, 0.0}, {0, 0, 0}};
  fz_error err;
  cr_assert_eq(fz_fly(r->s, &r->p, &s0, &r->o, tr ? collect : NULL, tr, res, &err), FZ_OK, "%s",
               err.msg);
  cr_assert_eq(res->end, FZ_END_GROUND);
}

/* Tolerance 1e-8 (the brief's requirement): the integrator reproduces a quadratic to round-off,
 * root finding and bisection are converged to ~1e-14 in t, so 1e-8 is loose but a step-end
 * apex or ground time would miss by ~1e-3. */
Test(flight, vacuum_time_of_flight_is_analytic) {
  rig r;
  parabola k;
  fz_flight_result res;
  fly_vacuum(&r, &k, &res, NULL);
  cr_assert(relerr(res.t, par_tof(&k)) <= 1e-8, "t %.15g vs %.15g", res.t, par_tof(&k));
  cr_assert(fabs(res.final.r[2]) <= 1e-8, "ends on the ground, z = %.3g", res.final.r[2]);
  rig_free(&r);
}

Test(flight, vacuum_range_is_analytic) {
  rig r;
  parabola k;
  fz_flight_result res;
  fly_vacuum(&r, &k, &res, NULL);
  const double range = k.vx * par_tof(&k);
  cr_assert(relerr(res.range, range) <= 1e-8, "range %.15g vs %.15g", res.range, range);
  rig_free(&r);
}

Test(flight, vacuum_apex_is_analytic) {
  rig r;
  parabola k;
  fz_flight_result res;
  fly_vacuum(&r, &k, &res, NULL);
  cr_assert(res.steps < 200, "expected long steps in vacuum, got %ld", res.steps);
  cr_assert(relerr(res.apex, par_apex(&k)) <= 1e-8, "apex %.15g vs %.15g", res.apex, par_apex(&k));
  rig_free(&r);
}

/* In vacuum the speed is smallest at the apex, where it equals the horizontal speed. */
Test(flight, vacuum_minimum_speed_is_horizontal_speed) {
  rig r;
  parabola k;
  fz_flight_result res;
  fly_vacuum(&r, &k, &res, NULL);
  cr_assert(relerr(res.vmin, k.vx) <= 1e-8, "vmin %.15g vs %.15g", res.vmin, k.vx);
  rig_free(&r);
}

/* extrema = 0 (the hazard farm) reads apex and minimum speed at step ends only: a lower bound
 * of the apex and an upper bound of the minimum speed. With fewer than 200 steps over the
 * parabola no step ends within 1e-9 of the apex, so both bounds are strict (while extrema = 1
 * meets the closed forms to 1e-8, the tests above). 1e-12: rounding of the closed form. */
Test(flight, extrema_off_reads_apex_and_vmin_at_step_ends) {
  rig r;
  parabola k;
  fz_flight_result on, off;
  fly_vacuum(&r, &k, &on, NULL);
  r.o.extrema = 0;
  fz_error err;
  const fz_state s0 = {{0.0, 0.0, k.z0}, {k.vx, 0.0, k.vz}, {1.0, 0.0, 0.0, 0.0}, {0, 0, 0}};
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, NULL, NULL, &off, &err), FZ_OK, "%s", err.msg);
  cr_expect(off.apex <= par_apex(&k) * (1 + 1e-12) && off.apex < on.apex - 1e-9,
            "step-end apex %.15g, interpolated %.15g", off.apex, on.apex);
  cr_expect(off.vmin >= k.vx * (1 - 1e-12) && off.vmin > on.vmin + 1e-9,
            "step-end vmin %.15g, interpolated %.15g", off.vmin, on.vmin);
  cr_expect(relerr(off.range, on.range) <= 1e-12, "range does not depend on extrema");
  rig_free(&r);
}

/* Impact angle and speed at the end, from the parabola: tan = v_z(T) / v_x. */
Test(flight, vacuum_impact_angle_and_speed_are_analytic) {
  rig r;
  parabola k;
  fz_flight_result res;
  fly_vacuum(&r, &k, &res, NULL);
  const double vzT = k.vz - k.g * par_tof(&k);
  cr_assert(relerr(res.impact_angle, atan2(-vzT, k.vx)) <= 1e-8);
  cr_assert(relerr(res.speed, hypot(k.vx, vzT)) <= 1e-8);
  rig_free(&r);
}

/* Dense output: samples at k dt_out plus the end point, each on the parabola. */
Test(flight, dense_samples_on_parabola_at_fixed_interval) {
  rig r;
  parabola k;
  fz_flight_result res;
  trace tr = {0};
  rig_init(&r, FZ_AERO_NEWTONIAN);
  rig_vacuum(&r);
  r.o.g0 = k.g = 9.81;
  vacuum_tolerances(&r.o);
  r.o.dt_out = 0.25;
  k.z0 = 2.0;
  k.vx = 100.0 * cos(30 * deg);
  k.vz = 100.0 * sin(30 * deg);
  const fz_state s0 = {{0.0, 0.0, k.z0}, {k.vx, 0.0, k.vz}, {1, 0, 0, 0}, {0, 0, 0}};
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, collect, &tr, &res, &err), FZ_OK, "%s", err.msg);
  const double T = par_tof(&k);
  const int n_expect = (int)floor(T / 0.25) + 2; /* t = 0, 0.25, ..., and the end point */
  cr_assert_eq(tr.n, n_expect, "%d samples, expected %d", tr.n, n_expect);
  for (int i = 0; i < tr.n; i++) {
    const fz_sample *s = &tr.s[i];
    const double t = i < tr.n - 1 ? 0.25 * i : T;
    /* Sample times are exact multiples (no accumulated sums); the end is the located root,
     * as accurate as the time of flight (1e-8 above). */
    cr_assert(fabs(s->t - t) <= (i < tr.n - 1 ? 1e-14 : 1e-8) * fmax(1.0, t),
              "sample %d at t = %.15g, not %.15g", i, s->t, t);
    const double z = k.z0 + k.vz * t - 0.5 * k.g * t * t;
    /* 1e-9 m on a 130 m parabola: interpolation of a quadratic is exact to round-off. */
    cr_assert(fabs(s->r[0] - k.vx * t) <= 1e-9 * 1e3 && fabs(s->r[2] - z) <= 1e-9 * 1e3,
              "sample %d off the parabola", i);
    cr_assert(fabs(s->v[2] - (k.vz - k.g * t)) <= 1e-9 * 1e2, "sample %d v_z", i);
    cr_assert(relerr(s->ke_trans, 0.5 * r.body.mass * s->speed * s->speed) <= 1e-14);
    cr_assert(s->mach > 0.0 && s->area > 0.0, "mach and area are defined in vacuum");
  }
  free(tr.s);
  rig_free(&r);
}

/* Rings: the first crossing of each horizontal radius, located by CVODE's root finding on the
 * interpolant, against the parabola (tolerance as above). The shot leaves from (3, -4) at
 * azimuth 30 deg so that the distance is measured from the start, not the origin. */
Test(flight, ring_crossings_match_vacuum_parabola) {
  rig r;
  rig_init(&r, FZ_AERO_NEWTONIAN);
  rig_vacuum(&r);
  const double g = 9.81, z0 = 2.0, vh = 100.0 * cos(30 * deg), vz = 100.0 * sin(30 * deg);
  r.o.g0 = g;
  vacuum_tolerances(&r.o);
  r.o.n_rings = 4;
  const double R[4] = {50.0, 300.0, 150.0, 5000.0}; /* any order; the last is never reached */
  memcpy(r.o.rings, R, sizeof R);
  const double az = 30 * deg;
  const fz_state s0 = {
      {3.0, -4.0, z0}, {vh * cos(az), vh * sin(az), vz}, {1, 0, 0, 0}, {0.0, 0.0, 50.0}};
  fz_flight_result res;
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, NULL, NULL, &res, &err), FZ_OK, "%s", err.msg);
  cr_assert_eq(res.n_rings, 4);
  for (int i = 0; i < 3; i++) {
    const fz_ring *rg = &res.rings[i];
    const double t = R[i] / vh, vzt = vz - g * t;
    cr_assert(rg->crossed, "ring %g not crossed", R[i]);
    cr_assert_eq(rg->radius, R[i]);
    cr_assert(relerr(rg->t, t) <= 1e-8, "ring %g: t %.15g vs %.15g", R[i], rg->t, t);
    cr_assert(relerr(rg->z, z0 + vz * t - 0.5 * g * t * t) <= 1e-8, "ring %g: z", R[i]);
    cr_assert(relerr(rg->v[2], vzt) <= 1e-8 && relerr(rg->v[1], vh * sin(az)) <= 1e-8);
    const double ke = 0.5 * r.body.mass * (vh * vh + vzt * vzt);
    cr_assert(relerr(rg->ke, ke) <= 1e-8, "ring %g: ke %.15g vs %.15g", R[i], rg->ke, ke);
    cr_assert(relerr(rg->speed, sqrt(vh * vh + vzt * vzt)) <= 1e-8);
  }
  cr_assert(!res.rings[3].crossed, "5 km is beyond the range %.1f m", res.range);
  rig_free(&r);
}

/* Rings centred on a given point (the burst point of a hazard study) rather than the start:
 * a vacuum flight along +x from x = 10 crosses the 50 m ring about the origin at x = 50, where
 * the parabola is known exactly (same 1e-8 bound as above). */
Test(flight, rings_about_a_given_origin_are_crossed_at_that_distance) {
  rig r;
  rig_init(&r, FZ_AERO_NEWTONIAN);
  rig_vacuum(&r);
  const double g = 9.81, z0 = 2.0, vh = 80.0, vz = 40.0;
  r.o.g0 = g;
  vacuum_tolerances(&r.o);
  r.o.n_rings = 1;
  r.o.rings[0] = 50.0;
  r.o.ring_origin_set = 1;
  r.o.ring_origin[0] = 0.0;
  r.o.ring_origin[1] = 0.0;
  const fz_state s0 = {{10.0, 0.0, z0}, {vh, 0.0, vz}, {1, 0, 0, 0}, {0.0, 0.0, 0.0}};
  fz_flight_result res;
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, NULL, NULL, &res, &err), FZ_OK, "%s", err.msg);
  const fz_ring *rg = &res.rings[0];
  const double t = 40.0 / vh;
  cr_assert(rg->crossed);
  cr_assert(relerr(rg->t, t) <= 1e-8, "t %.15g vs %.15g", rg->t, t);
  cr_assert(relerr(rg->x, 50.0) <= 1e-8 && fabs(rg->y) <= 1e-9, "x %.15g y %g", rg->x, rg->y);
  cr_assert(relerr(rg->z, z0 + vz * t - 0.5 * g * t * t) <= 1e-8);
  /* the range stays measured from the start */
  cr_assert(relerr(res.range, res.final.r[0] - 10.0) <= 1e-12);
  rig_free(&r);
}

/* ------------------------------------------------------------------ */
/* Attitude                                                            */
/* ------------------------------------------------------------------ */

/* Identity attitude spinning about zeta (the largest axis, stable): theta = 0 of the Z-X-Z
 * angles for the whole flight, where the paper's eq. 33 divides by sin(theta) = 0. The
 * quaternion model must fly it at default tolerances and keep |q| within 1e-9
 * (docs/model.md sec. 1); the stored sample q is the integrated one, not a re-normalised copy. */
Test(flight, gimbal_lock_theta_zero_flies_with_unit_quaternion) {
  rig r;
  trace tr = {0};
  fz_flight_result res;
  rig_init(&r, FZ_AERO_NEWTONIAN);
  rig_vacuum(&r);
  r.o.dt_out = 0.01;
  r.o.t_max = 20.0;
  const fz_state s0 = {{0, 0, 1.0}, {100.0, 0, 50.0}, {1, 0, 0, 0}, {0.0, 0.0, 314.16}};
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, collect, &tr, &res, &err), FZ_OK, "%s", err.msg);
  cr_assert_eq(res.end, FZ_END_GROUND);
  double worst = 0.0, theta_max = 0.0;
  for (int i = 0; i < tr.n; i++) {
    const double *q = tr.s[i].q;
    worst = fmax(worst, fabs(sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) - 1.0));
    theta_max = fmax(theta_max, tr.s[i].theta);
  }
  const double *q = res.final.q;
  const double qe = fabs(sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) - 1.0);
  cr_assert(theta_max < 1e-9, "the flight should stay at theta = 0 (max %.3g)", theta_max);
  cr_assert(worst <= 1e-9, "max ||q| - 1| over the samples %.3g", worst);
  cr_assert(qe <= 1e-9, "||q| - 1| at the end %.3g", qe);
  /* The spin is resolved: 314.16 rad/s over the flight, revolutions = angle / 2 pi. */
  cr_assert(relerr(res.rotation, 314.16 * res.t) <= 1e-6);
  cr_assert(relerr(res.revolutions, res.rotation / (2 * M_PI)) <= 1e-15);
  free(tr.s);
  rig_free(&r);
}

/* Tumbling in air at default tolerances (the paper case): |q| stays within 1e-9 of 1 at every
 * sample and at the end (docs/model.md sec. 1), the job of the norm stabiliser. */
Test(flight, quaternion_norm_stays_unit_in_paper_flight) {
  rig r;
  trace tr = {0};
  fz_flight_result res;
  rig_paper(&r);
  r.o.dt_out = 0.01;
  const fz_state s0 = paper_state(15.0);
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, collect, &tr, &res, &err), FZ_OK, "%s", err.msg);
  cr_assert_eq(res.end, FZ_END_GROUND);
  double worst = 0.0;
  for (int i = 0; i < tr.n; i++) {
    const double *q = tr.s[i].q;
    worst = fmax(worst, fabs(sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) - 1.0));
  }
  cr_assert(res.revolutions > 100.0, "the fragment should tumble (%.1f rev)", res.revolutions);
  cr_assert(worst <= 1e-9, "max ||q| - 1| over the samples %.3g", worst);
  free(tr.s);
  rig_free(&r);
}

/* beta unwrapped: a sphere (equal inertia, so any spin is steady) turning about the Earth y
 * axis at 10 rad/s has R = Ry(10 t): beta = 10 t continuous through +-pi/2 and over several
 * turns, alpha = gamma = 0. 1e-8 rad: the rotation is integrated at rtol 1e-12. */
Test(flight, beta_is_unwrapped_and_continuous) {
  rig r;
  fz_error err;
  trace tr = {0};
  fz_flight_result res;
  memset(&r, 0, sizeof r);
  cr_assert_eq(fz_body_init(&r.body, 0.005, 0.005, 0.005, 1e-3, 0.0, NULL, &err), FZ_OK);
  fz_aero_model m;
  fz_aero_model_preset(&m, FZ_AERO_NEWTONIAN);
  r.aero = fz_aero_create(&m, &r.body, &err);
  cr_assert_not_null(r.aero, "%s", err.msg);
  fz_atmosphere_default(&r.atm);
  rig_vacuum(&r);
  r.p = (fz_flight_problem){&r.body, r.aero, &r.atm};
  fz_flight_opts_default(&r.o);
  r.o.g0 = 0.0;
  r.o.t_max = 2.0;
  r.o.dt_out = 0.01; /* 0.1 rad per sample: unambiguous */
  r.o.rtol = 1e-12;
  r.o.atol_q = 1e-14;
  r.o.atol_w = 1e-12;
  r.s = fz_solver_create(&err);
  const fz_state s0 = {{0, 0, 1.0}, {0, 0, 0}, {1, 0, 0, 0}, {0.0, 10.0, 0.0}};
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, collect, &tr, &res, &err), FZ_OK, "%s", err.msg);
  for (int i = 0; i < tr.n; i++) {
    const fz_sample *s = &tr.s[i];
    cr_assert(fabs(s->beta - 10.0 * s->t) <= 1e-8, "t = %g: beta %.12g vs %.12g", s->t, s->beta,
              10.0 * s->t);
    cr_assert(fabs(s->alpha) <= 1e-8 && fabs(s->gamma) <= 1e-8, "t = %g: alpha %g gamma %g", s->t,
              s->alpha, s->gamma);
  }
  cr_assert(tr.s[tr.n - 1].beta > 19.9, "beta should reach 20 rad (3 turns)");
  free(tr.s);
  rig_free(&r);
}

/* ------------------------------------------------------------------ */
/* Drag                                                                */
/* ------------------------------------------------------------------ */

/* Point mass with constant Cd and the mean presented area A = S/4, no gravity, constant
 * density: m dv/dt = -(1/2) rho Cd A v^2 gives v = V0 exp(-x / L), L = 2 m / (rho Cd A).
 * Checked at rings (root-located) and at every dense sample. rtol 1e-10 makes the
 * integration error ~1e-9, so 1e-6 is the brief's bound with margin. */
/* The point mass on the mean area does not depend on the attitude (fz_aero_uses_attitude = 0):
 * the attitude and spin are held, so a 3650 rev/s spin neither changes the path nor costs steps. */
Test(flight, point_mass_holds_attitude_and_spin_costs_no_steps) {
  rig r;
  rig_init(&r, FZ_AERO_POINT_MASS);
  cr_assert_eq(fz_aero_uses_attitude(r.p.aero), 0);
  const fz_state still = {{0, 0, 1.0}, {600.0, 0, 200.0}, {1, 0, 0, 0}, {0.0, 0.0, 0.0}};
  fz_state spin = still;
  spin.w[0] = spin.w[1] = spin.w[2] = 2 * M_PI * 3650.0;
  fz_flight_result a, b;
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &still, &r.o, NULL, NULL, &a, &err), FZ_OK, "%s", err.msg);
  cr_assert_eq(fz_fly(r.s, &r.p, &spin, &r.o, NULL, NULL, &b, &err), FZ_OK, "%s", err.msg);
  /* The same translation ODE: the paths agree to the solver's tolerance (rtol 1e-6 default). */
  cr_expect(relerr(b.range, a.range) <= 1e-5, "range %.10g vs %.10g", b.range, a.range);
  cr_expect(b.steps <= a.steps + a.steps / 10, "steps %ld with spin, %ld without", b.steps,
            a.steps);
  for (int i = 0; i < 4; i++)
    cr_expect_eq(b.final.q[i], spin.q[i], "attitude held");
  cr_expect(relerr(b.revolutions, 3650.0 * sqrt(3.0) * b.t) <= 1e-6, "revolutions %g",
            b.revolutions);
  rig_free(&r);
}

Test(flight, point_mass_speed_decays_exponentially_with_distance) {
  rig r;
  trace tr = {0};
  fz_flight_result res;
  rig_init(&r, FZ_AERO_POINT_MASS);
  r.atm.model = FZ_ATM_CONSTANT;
  r.atm.rho = 1.2;
  r.o.g0 = 0.0;
  r.o.rtol = 1e-10;
  r.o.atol_r = r.o.atol_v = 1e-10;
  r.o.dt_out = 0.05;
  r.o.t_max = 2.0;
  fz_aero_model m;
  fz_aero_model_preset(&m, FZ_AERO_POINT_MASS);
  cr_assert_eq(m.table.n, 0, "the point-mass preset should use the constant Cd");
  const double L = 2.0 * r.body.mass / (r.atm.rho * m.cd_const * r.body.S / 4.0);
  r.o.n_rings = 3;
  r.o.rings[0] = 0.5 * L;
  r.o.rings[1] = L;
  r.o.rings[2] = 2.0 * L;
  const double V0 = 800.0;
  /* Tumbling attitude: the law holds in any attitude only if V_B = R^T v and F_E = R F_B use
   * the same rotation (a transposed one would bend the path). */
  fz_state s0 = {{0, 0, 1.0}, {V0, 0, 0}, {1, 0, 0, 0}, {30.0, -20.0, 50.0}};
  fz_quat_from_abg(0.3, 0.5, 0.7, s0.q);
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, collect, &tr, &res, &err), FZ_OK, "%s", err.msg);
  cr_assert_eq(res.end, FZ_END_TMAX);
  for (int k = 0; k < 3; k++) {
    const double v = V0 * exp(-r.o.rings[k] / L);
    cr_assert(res.rings[k].crossed);
    cr_assert(relerr(res.rings[k].speed, v) <= 1e-6, "ring %g m: %.10g vs %.10g", r.o.rings[k],
              res.rings[k].speed, v);
  }
  cr_assert(tr.s[tr.n - 1].r[0] > 2.0 * L, "should fly past 2 L");
  for (int i = 0; i < tr.n; i++) {
    const double v = V0 * exp(-tr.s[i].r[0] / L);
    cr_assert(relerr(tr.s[i].speed, v) <= 1e-6, "t = %g: %.10g vs %.10g", tr.s[i].t, tr.s[i].speed,
              v);
    /* The sample's Cd is the diagnostic on the current area A(u) (docs/model.md sec. 4), while the
     * force uses S/4: Cd A(u) = Cd_const S/4, to round-off. */
    cr_assert(relerr(tr.s[i].cd * tr.s[i].area, m.cd_const * r.body.S / 4.0) <= 1e-12,
              "sample Cd %.15g on A = %.6g", tr.s[i].cd, tr.s[i].area);
  }
  free(tr.s);
  rig_free(&r);
}

/* ------------------------------------------------------------------ */
/* The tumbling switch (docs/model.md sec. 4.10)                        */
/* ------------------------------------------------------------------ */

/* A flat natural fragment (10 g, c/a 0.13, b/a 0.6) at 1000 m/s with a random-looking attitude
 * and a 50 rev/s spin in sea-level air, g0 = 0: the default fragment preset. */
static void rig_flat_fragment(rig *r, fz_state *s0) {
  const double a = 0.0157;
  fzt_rig_init(r, a, 0.6 * a, 0.13 * a, 0.010, NULL, FZ_AERO_FRAGMENT);
  r->atm.model = FZ_ATM_CONSTANT;
  r->o.g0 = 0.0;
  r->o.t_max = 0.5;
  r->o.dt_out = 1e-4;
  const fz_state st = {{0, 0, 10.0}, {1000.0, 0, 0}, {1, 0, 0, 0}, {180.0, -250.0, 120.0}};
  *s0 = st;
  fz_quat_from_abg(0.7, -0.4, 1.9, s0->q);
}

Test(flight, fragment_switches_to_the_tumble_average_and_holds_its_attitude) {
  rig r;
  fz_state s0;
  rig_flat_fragment(&r, &s0);
  trace tr = {0};
  fz_flight_result res;
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, collect, &tr, &res, &err), FZ_OK, "%s", err.msg);
  cr_assert(res.t_tumble > 0.0 && res.t_tumble < r.o.t_max, "t_tumble = %g", res.t_tumble);
  int before = 0, after = 0;
  const fz_sample *first = NULL;
  for (int i = 0; i < tr.n; i++) {
    const fz_sample *sm = &tr.s[i];
    cr_assert_eq(sm->tumbling, sm->t > res.t_tumble, "t = %g: tumbling flag %d", sm->t,
                 sm->tumbling);
    if (!sm->tumbling) {
      before++;
      continue;
    }
    after++;
    if (!first)
      first = sm;
    /* held to the bit: the right-hand side is zero for them */
    for (int k = 0; k < 4; k++)
      cr_assert_eq(sm->q[k], first->q[k]);
    for (int k = 0; k < 3; k++)
      cr_assert_eq(sm->w[k], first->w[k]);
    /* the sample's Cd is the tumble average's, on S/4 */
    cr_assert_float_eq(sm->area, 0.25 * r.body.S, 1e-18);
    cr_assert_float_eq(sm->cd, fz_cd_table_eval(&fz_cd_fragment_tp12, sm->mach), 1e-12);
  }
  cr_assert(before > 3 && after > 100, "%d samples before the switch, %d after", before, after);
  free(tr.s);
  rig_free(&r);
}

Test(flight, after_the_switch_the_flight_is_the_tp12_point_mass) {
  /* From the state at the switch on, the flight obeys the point mass on S/4 with the TP-12
   * table (Zaker 1975 after Dunn & Porter 1955): flown from that state with the point-mass
   * preset, the end state agrees to the solver's tolerance (rtol 1e-6, atol 1e-4: 1e-5 of the
   * speed covers the accumulated error over 0.5 s) */
  rig r;
  fz_state s0;
  rig_flat_fragment(&r, &s0);
  r.o.dt_out = 0.0;
  r.o.t_max = 0.3;
  fz_flight_result res;
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, NULL, NULL, &res, &err), FZ_OK, "%s", err.msg);
  cr_assert(res.t_tumble > 0.0);
  fz_aero_model pm;
  fz_aero_model_preset(&pm, FZ_AERO_POINT_MASS);
  pm.table = fz_cd_fragment_tp12;
  fz_aero *ae = fz_aero_create(&pm, &r.body, &err);
  cr_assert_not_null(ae);
  const fz_flight_problem p2 = {&r.body, ae, &r.atm};
  fz_flight_opts o2 = r.o;
  o2.t_max = r.o.t_max - res.t_tumble;
  fz_flight_result r2;
  cr_assert_eq(fz_fly(r.s, &p2, &res.at_tumble, &o2, NULL, NULL, &r2, &err), FZ_OK, "%s", err.msg);
  cr_assert(relerr(r2.speed, res.speed) < 1e-5, "speed %.9g after the switch, point mass %.9g",
            res.speed, r2.speed);
  for (int k = 0; k < 3; k++)
    cr_assert(fabs(r2.final.r[k] - res.final.r[k]) < 1e-3, "r[%d]: %.9g vs %.9g", k, res.final.r[k],
              r2.final.r[k]);
  fz_aero_free(ae);
  rig_free(&r);
}

Test(flight, newtonian_never_switches_to_the_tumble_average) {
  rig r;
  rig_paper(&r);
  r.o.t_max = 0.5;
  fz_state s0 = paper_state(15.0);
  fz_flight_result res;
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, NULL, NULL, &res, &err), FZ_OK, "%s", err.msg);
  cr_assert_eq(res.t_tumble, -1.0);
  rig_free(&r);
}

/* Constant wind W along +x, a point mass released at rest, g0 = 0: the air-relative velocity
 * u = v - W obeys du/dt = u^2 / L (docs/model.md sec. 3: drag on v - w), so u = -W / (1 + W t / L)
 * and x = W t - L ln(1 + W t / L). Tolerance as in the point-mass test. */
Test(flight, wind_drives_point_mass_downwind_analytic) {
  rig r;
  trace tr = {0};
  fz_flight_result res;
  rig_init(&r, FZ_AERO_POINT_MASS);
  r.atm.model = FZ_ATM_CONSTANT;
  r.atm.rho = 1.2;
  r.atm.wind = FZ_WIND_CONSTANT;
  r.atm.wind_speed = 20.0;
  r.atm.wind_to_deg = 0.0;
  r.o.g0 = 0.0;
  r.o.rtol = 1e-10;
  r.o.atol_r = r.o.atol_v = 1e-10;
  r.o.dt_out = 0.1;
  r.o.t_max = 3.0;
  fz_aero_model m;
  fz_aero_model_preset(&m, FZ_AERO_POINT_MASS);
  const double L = 2.0 * r.body.mass / (r.atm.rho * m.cd_const * r.body.S / 4.0), W = 20.0;
  const fz_state s0 = {{0, 0, 1.0}, {0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0}};
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, collect, &tr, &res, &err), FZ_OK, "%s", err.msg);
  for (int i = 1; i < tr.n; i++) {
    const double t = tr.s[i].t, v = W - W / (1.0 + W * t / L);
    const double x = W * t - L * log(1.0 + W * t / L);
    cr_assert(relerr(tr.s[i].v[0], v) <= 1e-6, "t = %g: v %.10g vs %.10g", t, tr.s[i].v[0], v);
    cr_assert(relerr(tr.s[i].r[0], x) <= 1e-6, "t = %g: x %.10g vs %.10g", t, tr.s[i].r[0], x);
    cr_assert(fabs(tr.s[i].r[1]) < 1e-12 && fabs(tr.s[i].r[2] - 1.0) < 1e-12);
  }
  free(tr.s);
  rig_free(&r);
}

/* The wind profile is taken at the height above the ground plane: with z_ground = 100 m, a
 * point mass at z = 110 m moving with the power-law wind at 10 m above the ground (= wind_speed
 * at z_ref) feels no air speed, so its velocity stays exactly constant. Using z = 110 m instead
 * would give 20 (11)^0.14 = 27.9 m/s of wind and a drag of order 1e2 m/s^2. */
Test(flight, wind_uses_height_above_ground_plane) {
  rig r;
  fz_flight_result res;
  rig_init(&r, FZ_AERO_POINT_MASS);
  r.atm.model = FZ_ATM_CONSTANT;
  r.atm.wind = FZ_WIND_POWER;
  r.atm.wind_speed = 20.0;
  r.atm.wind_to_deg = 90.0; /* toward +y */
  r.o.g0 = 0.0;
  r.o.z_ground = 100.0;
  r.o.t_max = 1.0;
  const fz_state s0 = {{0, 0, 110.0}, {0, 20.0, 0}, {1, 0, 0, 0}, {0, 0, 0}};
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, NULL, NULL, &res, &err), FZ_OK, "%s", err.msg);
  cr_assert_eq(res.end, FZ_END_TMAX);
  cr_assert(fabs(res.final.v[1] - 20.0) <= 1e-9 && fabs(res.final.v[0]) <= 1e-9,
            "v = (%.12g, %.12g)", res.final.v[0], res.final.v[1]);
  rig_free(&r);
}

/* ------------------------------------------------------------------ */
/* Start on the ground                                                 */
/* ------------------------------------------------------------------ */

Test(flight, start_on_ground_moving_down_is_impact_at_start) {
  rig r;
  fz_flight_result res;
  rig_init(&r, FZ_AERO_NEWTONIAN);
  r.o.z_ground = 5.0;
  const fz_state s0 = {{1, 2, 5.0}, {100, 0, -1}, {1, 0, 0, 0}, {0, 0, 0}};
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, NULL, NULL, &res, &err), FZ_OK, "%s", err.msg);
  cr_assert_eq(res.end, FZ_END_GROUND);
  cr_assert_eq(res.t, 0.0);
  cr_assert_eq(res.range, 0.0);
  rig_free(&r);
}

Test(flight, start_on_ground_moving_up_flies_and_lands) {
  rig r;
  fz_flight_result res;
  rig_init(&r, FZ_AERO_NEWTONIAN);
  rig_vacuum(&r);
  r.o.z_ground = 5.0;
  vacuum_tolerances(&r.o);
  const fz_state s0 = {{0, 0, 5.0}, {10, 0, 9.80665}, {1, 0, 0, 0}, {0, 0, 0}};
  fz_error err;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, NULL, NULL, &res, &err), FZ_OK, "%s", err.msg);
  cr_assert_eq(res.end, FZ_END_GROUND);
  cr_assert(relerr(res.t, 2.0) <= 1e-8, "time of flight %.15g s, expected 2 s", res.t);
  rig_free(&r);
}

/* ------------------------------------------------------------------ */
/* Bad input                                                           */
/* ------------------------------------------------------------------ */

static fz_status fly_bad(rig *r, const fz_state *s0, fz_error *err) {
  fz_flight_result res;
  return fz_fly(r->s, &r->p, s0, &r->o, NULL, NULL, &res, err);
}

static const fz_state good_start = {{0, 0, 1.0}, {100, 0, 10}, {1, 0, 0, 0}, {0, 0, 0}};

Test(flight, extrema_other_than_0_or_1_is_input_error) {
  rig r;
  fz_error err;
  rig_init(&r, FZ_AERO_NEWTONIAN);
  r.o.extrema = 2;
  cr_assert_eq(fly_bad(&r, &good_start, &err), FZ_EINPUT);
  cr_assert(strstr(err.msg, "extrema") != NULL, "message: %s", err.msg);
  rig_free(&r);
}

Test(flight, negative_tmax_is_input_error) {
  rig r;
  fz_error err;
  rig_init(&r, FZ_AERO_NEWTONIAN);
  r.o.t_max = -1.0;
  cr_assert_eq(fly_bad(&r, &good_start, &err), FZ_EINPUT);
  cr_assert(strstr(err.msg, "t_max") != NULL, "message: %s", err.msg);
  rig_free(&r);
}

Test(flight, nonpositive_rtol_is_input_error) {
  rig r;
  fz_error err;
  rig_init(&r, FZ_AERO_NEWTONIAN);
  r.o.rtol = 0.0;
  cr_assert_eq(fly_bad(&r, &good_start, &err), FZ_EINPUT);
  cr_assert(strstr(err.msg, "rtol") != NULL, "message: %s", err.msg);
  r.o.rtol = -1e-6;
  cr_assert_eq(fz_flight_opts_check(&r.o, &err), FZ_EINPUT);
  cr_assert(strstr(err.msg, "rtol") != NULL, "message: %s", err.msg);
  rig_free(&r);
}

Test(flight, start_below_ground_is_input_error) {
  rig r;
  fz_error err;
  rig_init(&r, FZ_AERO_NEWTONIAN);
  r.o.z_ground = 2.0;
  cr_assert_eq(fly_bad(&r, &good_start, &err), FZ_EINPUT);
  cr_assert(strstr(err.msg, "below the ground") != NULL && strstr(err.msg, "z_ground") != NULL,
            "message: %s", err.msg);
  rig_free(&r);
}

Test(flight, nonfinite_state_is_input_error) {
  rig r;
  fz_error err;
  rig_init(&r, FZ_AERO_NEWTONIAN);
  fz_state s0 = good_start;
  s0.v[1] = NAN;
  cr_assert_eq(fly_bad(&r, &s0, &err), FZ_EINPUT);
  cr_assert(strstr(err.msg, "v[1]") != NULL, "message: %s", err.msg);
  s0 = good_start;
  s0.w[2] = INFINITY;
  cr_assert_eq(fly_bad(&r, &s0, &err), FZ_EINPUT);
  cr_assert(strstr(err.msg, "w[2]") != NULL, "message: %s", err.msg);
  rig_free(&r);
}

Test(flight, defaults_pass_the_check) {
  fz_flight_opts o;
  fz_error err;
  fz_flight_opts_default(&o);
  cr_assert_eq(fz_flight_opts_check(&o, &err), FZ_OK, "%s", err.msg);
  cr_assert_eq(o.t_max, 600.0);
  cr_assert_eq(o.g0, 9.80665);
}

/* ------------------------------------------------------------------ */
/* Solver failure and reuse                                            */
/* ------------------------------------------------------------------ */

Test(flight, too_few_steps_fails_with_cv_too_much_work) {
  rig r;
  fz_flight_result res;
  fz_error err;
  rig_paper(&r);
  r.o.max_steps = 10;
  const fz_state s0 = paper_state(15.0);
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, NULL, NULL, &res, &err), FZ_ESOLVER);
  cr_assert_eq(res.end, FZ_END_FAILED);
  cr_assert_eq(res.cvode_flag, CV_TOO_MUCH_WORK);
  cr_assert(strstr(res.reason, "CV_TOO_MUCH_WORK") != NULL, "reason: %s", res.reason);
  cr_assert(strstr(err.msg, "CV_TOO_MUCH_WORK") != NULL, "message: %s", err.msg);
  cr_assert_eq(res.steps, 10);
  cr_assert(res.t > 0.0 && res.t < 1.0, "the result holds the last good state (t = %g)", res.t);
  rig_free(&r);
}

/* An accuracy request below machine precision: CVODE itself fails (CV_TOO_MUCH_ACC); its
 * message reaches the result and nothing is printed on stderr. */
Test(flight, cvode_failure_is_reported_not_printed, .init = cr_redirect_stderr) {
  rig r;
  fz_flight_result res;
  fz_error err;
  rig_init(&r, FZ_AERO_NEWTONIAN);
  rig_vacuum(&r);
  r.o.rtol = 1e-20;
  r.o.atol_r = r.o.atol_v = r.o.atol_q = r.o.atol_w = 1e-300;
  cr_assert_eq(fz_fly(r.s, &r.p, &good_start, &r.o, NULL, NULL, &res, &err), FZ_ESOLVER);
  cr_assert_eq(res.end, FZ_END_FAILED);
  cr_assert(strstr(res.reason, "CV_TOO_MUCH_ACC") != NULL, "reason: %s", res.reason);
  cr_assert(strlen(res.reason) > strlen("CV_TOO_MUCH_ACC: ") + 10, "CVODE's message is missing");
  fflush(stderr);
  cr_assert_stderr_eq_str("");
  rig_free(&r);
}

/* Everything except the wall-clock time must repeat bit for bit. */
static void assert_same_result(const fz_flight_result *a, const fz_flight_result *b) {
  fz_flight_result x = *a, y = *b;
  x.wall_s = y.wall_s = 0.0;
  cr_assert(memcmp(&x, &y, sizeof x) == 0, "results differ: t %.17g vs %.17g, range %.17g vs %.17g",
            x.t, y.t, x.range, y.range);
}

/* CVodeReInit reuse (docs/model.md sec. 6): the same flight before and after a different one on the
 * same solver, and on a fresh solver, is bit-identical. */
Test(flight, solver_reuse_is_bit_identical) {
  rig r;
  fz_error err;
  fz_flight_result a1, b, a2, a3;
  trace t1 = {0}, t2 = {0};
  rig_paper(&r);
  r.o.dt_out = 0.05;
  r.o.n_rings = 2;
  r.o.rings[0] = 100.0;
  r.o.rings[1] = 400.0;
  const fz_state sa = paper_state(15.0), sb = paper_state(40.0);
  cr_assert_eq(fz_fly(r.s, &r.p, &sa, &r.o, collect, &t1, &a1, &err), FZ_OK, "%s", err.msg);
  fz_flight_opts ob = r.o;
  ob.n_rings = 5;
  for (int k = 0; k < 5; k++)
    ob.rings[k] = 50.0 * (k + 1);
  ob.rtol = 1e-8;
  ob.max_order = 5;
  ob.dt_out = 0.0;
  cr_assert_eq(fz_fly(r.s, &r.p, &sb, &ob, NULL, NULL, &b, &err), FZ_OK, "%s", err.msg);
  cr_assert_eq(fz_fly(r.s, &r.p, &sa, &r.o, collect, &t2, &a2, &err), FZ_OK, "%s", err.msg);
  assert_same_result(&a1, &a2);
  cr_assert_eq(t1.n, t2.n);
  cr_assert(memcmp(t1.s, t2.s, (size_t)t1.n * sizeof *t1.s) == 0, "samples differ");
  fz_solver *fresh = fz_solver_create(&err);
  cr_assert_eq(fz_fly(fresh, &r.p, &sa, &r.o, NULL, NULL, &a3, &err), FZ_OK, "%s", err.msg);
  assert_same_result(&a1, &a3);
  cr_assert(a1.rings[0].crossed && a1.rings[1].crossed);
  fz_solver_free(fresh);
  free(t1.s);
  free(t2.s);
  rig_free(&r);
}

/* t_max is CVODE's stop time, one-shot and cleared by CVodeReInit (SUNDIALS 6.4 has no
 * CVodeClearStopTime): a flight that reaches it ends there exactly, on the first and on a
 * reused solver. */
Test(flight, tmax_end_is_exact_on_reused_solver) {
  rig r;
  fz_flight_result res;
  fz_error err;
  rig_init(&r, FZ_AERO_NEWTONIAN);
  rig_vacuum(&r);
  r.o.g0 = 0.0;
  r.o.t_max = 1.5;
  const fz_state s0 = {{0, 0, 1.0}, {10.0, 0, 0}, {1, 0, 0, 0}, {0, 0, 20.0}};
  for (int k = 0; k < 2; k++) {
    cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, NULL, NULL, &res, &err), FZ_OK, "%s", err.msg);
    cr_assert_eq(res.end, FZ_END_TMAX);
    cr_assert_eq(res.t, 1.5, "flight %d ended at t = %.17g", k, res.t);
    cr_assert(relerr(res.range, 15.0) <= 1e-12, "range %.15g", res.range);
  }
  rig_free(&r);
}

/* The defaults: the paper's 15 degree range agrees with a tight-tolerance reference to 1e-4
 * relative (the requirement; measured ~1e-9: atol_q = 1e-11, set for |q| (docs/model.md sec. 1),
 * resolves the tumbling far better than the range needs; the tumbling flight amplifies
 * perturbations, so agreement below ~1e-6 is not meaningful anyway). */
Test(flight, default_tolerances_converge_paper_range) {
  rig r;
  fz_error err;
  fz_flight_result def, ref;
  rig_paper(&r);
  const fz_state s0 = paper_state(15.0);
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, NULL, NULL, &def, &err), FZ_OK, "%s", err.msg);
  r.o.rtol = 1e-10;
  r.o.atol_r = r.o.atol_v = 1e-8;
  r.o.atol_q = 1e-11;
  r.o.atol_w = 1e-8;
  cr_assert_eq(fz_fly(r.s, &r.p, &s0, &r.o, NULL, NULL, &ref, &err), FZ_OK, "%s", err.msg);
  cr_assert(relerr(def.range, ref.range) <= 1e-4, "range %.9g vs reference %.9g", def.range,
            ref.range);
  rig_free(&r);
}

/* A sample callback that returns non-zero stops the flight, and the result says so. */
static int stop_at_third(void *user, const fz_sample *s) {
  int *n = user;
  (void)s;
  return ++*n >= 3;
}

Test(flight, sample_callback_can_stop_the_flight) {
  rig r;
  fz_error err;
  fz_flight_result res;
  int n = 0;
  rig_init(&r, FZ_AERO_NEWTONIAN);
  rig_vacuum(&r);
  r.o.dt_out = 0.1;
  cr_assert_eq(fz_fly(r.s, &r.p, &good_start, &r.o, stop_at_third, &n, &res, &err), FZ_ESOLVER);
  cr_assert_eq(n, 3);
  cr_assert_eq(res.end, FZ_END_FAILED);
  cr_assert(strstr(res.reason, "sample callback") != NULL, "reason: %s", res.reason);
  rig_free(&r);
}

/* Torque-free rigid body (docs/model.md sec. 5, Euler's equations, paper eq. 26) flown through
 * fz_fly in vacuum with g0 = 0, so that only the attitude and spin equations act.
 *
 * Tolerances: these tests run CVODE at rtol = 1e-12 with tiny absolute tolerances (tight on
 * purpose: they test the equations, not the default accuracy). Measured: energy and |L_E|
 * change by ~2e-12, the top's phase error is ~2e-10 rad after 720 rad. The bounds (1e-8, 1e-7 rad)
 * leave two to four orders for other compilers and CVODE builds, yet are far below what a wrong
 * gyroscopic term, a transposed rotation or a missing inertia factor gives (O(1)). */
#include <criterion/criterion.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fragzone.h"
#include "fz_test.h"

/* Vacuum, no gravity, tight tolerances; inertia (may be NULL) overrides eq. 27. */
static void rig_init(rig *r, double a, double b, double c, const double *inertia) {
  fzt_rig_vacuum(r, a, b, c, inertia);
  r->o.g0 = 0.0;
  r->o.t_max = 10.0;
  r->o.rtol = 1e-12;
  r->o.atol_r = 1e-12;
  r->o.atol_v = 1e-12;
  r->o.atol_q = 1e-14;
  r->o.atol_w = 1e-12;
  r->o.dt_out = 0.01;
}

static void rig_free(rig *r) {
  fzt_rig_free(r);
}

static void fly_spin(rig *r, const double w[3], trace *tr, fz_flight_result *res) {
  fz_state s0 = {{0.0, 0.0, 1.0}, {0.0, 0.0, 0.0}, {1.0, 0.0, 0.0, 0.0}, {w[0], w[1], w[2]}};
  fz_quat_from_abg(0.3, -0.4, 1.1, s0.q); /* a generic start attitude */
  fz_error err;
  cr_assert_eq(fz_fly(r->s, &r->p, &s0, &r->o, collect, tr, res, &err), FZ_OK, "%s", err.msg);
  cr_assert_eq(res->end, FZ_END_TMAX);
  cr_assert(tr->n > 900, "expected a sample every 0.01 s, got %d", tr->n);
}

static double ke_rot(const fz_body *b, const double w[3]) {
  return 0.5 * (b->I[0] * w[0] * w[0] + b->I[1] * w[1] * w[1] + b->I[2] * w[2] * w[2]);
}

/* Earth-frame angular momentum L_E = R(q) I omega. */
static void momentum(const fz_body *b, const double q[4], const double w[3], double L[3]) {
  double R[9];
  fz_quat_to_matrix(q, R);
  const double Iw[3] = {b->I[0] * w[0], b->I[1] * w[1], b->I[2] * w[2]};
  for (int i = 0; i < 3; i++)
    L[i] = R[3 * i] * Iw[0] + R[3 * i + 1] * Iw[1] + R[3 * i + 2] * Iw[2];
}

/* The paper fragment (10, 6, 4 mm: I1 < I2 < I3) tumbling about all three axes. */
static const double tumble_w[3] = {20.0, 15.0, 25.0};

Test(rigid, torque_free_kinetic_energy_conserved) {
  rig r;
  trace tr = {0};
  fz_flight_result res;
  rig_init(&r, 0.010, 0.006, 0.004, NULL);
  fly_spin(&r, tumble_w, &tr, &res);
  const double e0 = ke_rot(&r.body, tumble_w);
  double worst = 0.0;
  for (int i = 0; i < tr.n; i++)
    worst = fmax(worst, fabs(tr.s[i].ke_rot / e0 - 1.0));
  cr_assert(worst <= 1e-8, "max relative change of the rotational energy %.3g > 1e-8", worst);
  cr_assert(fabs(res.ke_rot / e0 - 1.0) <= 1e-8);
  free(tr.s);
  rig_free(&r);
}

Test(rigid, torque_free_earth_frame_angular_momentum_conserved) {
  rig r;
  trace tr = {0};
  fz_flight_result res;
  rig_init(&r, 0.010, 0.006, 0.004, NULL);
  fly_spin(&r, tumble_w, &tr, &res);
  double L0[3], L[3];
  momentum(&r.body, tr.s[0].q, tr.s[0].w, L0);
  const double n0 = sqrt(L0[0] * L0[0] + L0[1] * L0[1] + L0[2] * L0[2]);
  double worst = 0.0;
  for (int i = 0; i < tr.n; i++) {
    momentum(&r.body, tr.s[i].q, tr.s[i].w, L);
    const double d[3] = {L[0] - L0[0], L[1] - L0[1], L[2] - L0[2]};
    worst = fmax(worst, sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / n0);
  }
  /* The body frame components change by O(1) (tumbling); only R(q) I w is invariant. */
  cr_assert(fabs(tr.s[tr.n / 2].w[0] - tumble_w[0]) > 1.0, "the body did not tumble");
  cr_assert(worst <= 1e-8, "max relative change of |L_E| %.3g > 1e-8", worst);
  free(tr.s);
  rig_free(&r);
}

/* Symmetric top I1 = I2 (a = b): Euler's equations give w3 constant and (w1, w2) turning at
 * lambda = (I3 - I1) / I1 w3 in body axes: w1 + i w2 = (w1(0) + i w2(0)) exp(i lambda t). */
Test(rigid, symmetric_top_precesses_in_body_at_analytic_rate) {
  rig r;
  trace tr = {0};
  fz_flight_result res;
  rig_init(&r, 0.010, 0.010, 0.004, NULL);
  const double w[3] = {10.0, 0.0, 100.0};
  fly_spin(&r, w, &tr, &res);
  const double I1 = r.body.I[0], I3 = r.body.I[2];
  cr_assert(fabs(r.body.I[1] / I1 - 1.0) < 1e-14, "a = b must give I1 = I2");
  const double lambda = (I3 - I1) / I1 * w[2];
  double worst_phase = 0.0, worst_amp = 0.0;
  for (int i = 0; i < tr.n; i++) {
    const double t = tr.s[i].t, *wi = tr.s[i].w;
    const double ph = atan2(wi[1], wi[0]) - lambda * t;
    worst_phase = fmax(worst_phase, fabs(remainder(ph, 2.0 * M_PI)));
    worst_amp = fmax(worst_amp, fabs(hypot(wi[0], wi[1]) / w[0] - 1.0));
  }
  /* lambda t reaches ~720 rad over the flight; a phase error of 1e-7 rad is a relative rate
   * error of ~1e-10, while a wrong rate law (e.g. (I3 - I1)/I3) is off by tens of radians. */
  cr_assert(worst_phase <= 1e-7, "body-frame precession phase error %.3g rad", worst_phase);
  cr_assert(worst_amp <= 1e-8, "transverse spin amplitude changed by %.3g", worst_amp);
  free(tr.s);
  rig_free(&r);
}

/* Spin about one principal axis with a 1e-3 perturbation of the others. */
static void axis_spin(int axis, double *wmin, double *wmax) {
  rig r;
  trace tr = {0};
  fz_flight_result res;
  rig_init(&r, 0.010, 0.006, 0.004, NULL); /* I1 < I2 < I3: eta is the intermediate axis */
  double w[3] = {0.02, 0.02, 0.02};
  w[axis] = 20.0;
  fly_spin(&r, w, &tr, &res);
  *wmin = *wmax = w[axis];
  for (int i = 0; i < tr.n; i++) {
    *wmin = fmin(*wmin, tr.s[i].w[axis]);
    *wmax = fmax(*wmax, tr.s[i].w[axis]);
  }
  free(tr.s);
  rig_free(&r);
}

/* Dzhanibekov effect: the intermediate axis is unstable (growth rate
 * 20 sqrt((I2-I1)(I3-I2)/(I1 I3)) ~ 8.5 /s here, so 1e-3 grows to O(1) within ~1 s of the
 * 10 s flight) and the spin component along it reverses. */
Test(rigid, intermediate_axis_spin_flips) {
  double lo, hi;
  axis_spin(1, &lo, &hi);
  cr_assert(lo < -0.9 * 20.0, "w2 should reverse (min %.3g rad/s)", lo);
}

/* About the largest and the smallest axis the spin is stable: the perturbation stays of order
 * 1e-3 and the spin component changes only at second order, O(1e-6) relative; 1e-3 is far above
 * that and far below a flip. */
Test(rigid, largest_axis_spin_is_stable) {
  double lo, hi;
  axis_spin(2, &lo, &hi);
  cr_assert(lo > 20.0 * (1.0 - 1e-3), "w3 should stay near 20 rad/s (min %.6g)", lo);
}

Test(rigid, smallest_axis_spin_is_stable) {
  double lo, hi;
  axis_spin(0, &lo, &hi);
  cr_assert(lo > 20.0 * (1.0 - 1e-3), "w1 should stay near 20 rad/s (min %.6g)", lo);
}

/* The same law with the inertia override (docs/model.md sec. 2): a sphere's shape with a triaxial
 * inertia whose intermediate axis is xi must flip about xi. */
Test(rigid, inertia_override_sets_the_unstable_axis) {
  rig r;
  trace tr = {0};
  fz_flight_result res;
  const double I[3] = {2e-7, 1e-7, 2.5e-7}; /* I2 < I1 < I3 */
  rig_init(&r, 0.006, 0.006, 0.006, I);
  const double w[3] = {20.0, 0.02, 0.02};
  fly_spin(&r, w, &tr, &res);
  double lo = w[0];
  for (int i = 0; i < tr.n; i++)
    lo = fmin(lo, tr.s[i].w[0]);
  cr_assert(lo < -0.9 * 20.0, "w1 about the intermediate (override) axis should reverse (min %.3g)",
            lo);
  free(tr.s);
  rig_free(&r);
}

/* aero.c -- aerodynamic force and moment on a tri-axial ellipsoid (docs/model.md sec. 4).
 *
 * The surface x = D s, s on the unit sphere, D = diag(a, b, c), has the exact
 * outward vector area element n dA = a b c D^-1 s dOmega. With y = D^-1 s and
 * V_p = V + omega x x the windward test is h = y . V_p > 0 and (n . V_p)^2 =
 * h^2 / |y|^2, so the Newtonian pressure force is
 *     dF = -(1/2) rho K Cpmax a b c (max(0, h)^2 / |y|^2) y dOmega,
 * and x x y = (s1 s2 (b/c - c/b), s0 s2 (c/a - a/c), s0 s1 (a/b - b/a)), so the
 * moment needs only products of the components of s. The spin enters h as
 * h = (D^-1 V) . s + s^T S s with S the symmetric part of D^-1 [omega]x D.
 * (aero_reference.c integrates exactly this, in the body's own coordinates.)
 *
 * Fast rule (fz_aero_eval). A product rule aligned with the windward pole in s
 * (docs/model.md sec. 4) needs ~1/(c/a) nodes per direction because 1/|y|^2 peaks in a band
 * of width ~c/a around the rim. fragzone instead integrates over a unit vector m
 * with s = P m / |P m|, P = D^alpha (alpha = 0.4): the rim band widens to
 * ~(c/a)^(1-alpha) while the flat faces, whose area the map crowds into a cap
 * of width ~(c/a)^alpha, stay resolved; alpha = 0 is that product rule, alpha = 1
 * the Gauss map. With z = D^(alpha-1) m (along the normal), x = D^(alpha+1) m /
 * |P m| and dOmega_s = det P / |P m|^3 dOmega_m (Jacobian of m -> Pm/|Pm|):
 *     n dA = a b c det P z / |P m|^4 dOmega_m,  (n . V_p)^2 = (z . V_p)^2 / |z|^2,
 *     z . V_p = g . m + m^T S m / |P m|,  g = D^(alpha-1) V,
 * S the symmetric part of D^(alpha-1) [omega]x D^(alpha+1). The windward set
 * without spin is exactly the half-sphere g . m > 0, so a product rule aligned
 * with w = g / |g| (Gauss-Legendre in mu = m . w, trapezoid in azimuth) is still
 * exact for a sphere (P is then a multiple of I). With spin |m^T S m| / |P m|
 * <= ||S||_2 / min|P m| with ||S||_2 <= sqrt(2/3) ||S||_F (S is traceless), so
 * the windward set lies in mu > -mu0: the mu interval is extended down to -mu0
 * and max(0, z . V_p)^2 is evaluated at the nodes, so no windward area is
 * missed. The moment needs x x z = (kx_0 m1 m2, kx_1 m0 m2, kx_2 m0 m1) / |P m|
 * only. The rule size is chosen from the body's flatness (min/max semi-axis) by
 * measurement (bench/bench_aero.c) so that the accuracy requirement of
 * docs/model.md sec. 4 holds with margin. Node tables are built once in fz_aero_create.
 */
#include "aero_internal.h"
#include "fragzone.h"
#include "quadrature.h"
#include "vec.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* DDESB TP-12 (Zaker 1975) Fig. 3, after Dunn & Porter, BRL MR 915 (1955): drag
 * of randomly tumbling steel fragments on mean presented area; a copy of
 * data/drag_fragment_tp12.csv (the library does no I/O; a test checks the copy). */
const fz_cd_table fz_cd_fragment_tp12 = {
    10,
    {0.0, 0.5, 0.8, 1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 10.0},
    {1.079, 1.079, 1.124, 1.233, 1.351, 1.399, 1.346, 1.302, 1.280, 1.280},
};

/* Skin friction of the fragment preset: the turbulent flat-plate mean skin-friction coefficient
 * at the Reynolds numbers of steel fragments in flight, Re = V l / nu ~ 1e6 (1000 m/s, 20 mm),
 * from the Prandtl-Schlichting law C_f = 0.455 / (log10 Re)^2.58 (Schlichting, Boundary-Layer
 * Theory, ch. 21): 0.0043 at Re = 1e6, 0.0035 at 4e6; compressibility lowers it further at
 * supersonic speeds. It enters the drag of a tumbling fragment by only (3 pi/8) cf = 0.5 % of
 * Cd_ref (K is reduced to keep the tumble average on the table), but it is the drag of a
 * fragment that flies edge-on, where the pressure drag vanishes (docs/model.md sec. 4.4). */
#define FZ_CF_FRAGMENT 0.004

/* Tumbling switch of the fragment preset: one full sweep of the flow direction over the body,
 * i.e. the fragment has turned through about one revolution relative to the air and its attitude
 * no longer remembers the launch attitude (docs/model.md sec. 4.10). While the attitude is
 * resolved, the Newtonian static moment draws flat fragments toward broadside and their drag
 * exceeds the measured tumbling drag; the population study (docs/validation.md: natural
 * fragments c/a 0.1-0.3, b/a 0.4-0.8, 1-300 g, Mach 0.5-4, 400 per band) gives the largest
 * excess over 0-50 m, against DDESB TP-12, of 13.4 % at 1440 deg, 11.1 % at 720, 7.4 % at 360
 * and 4.5 % at 180. 360 is the longest resolved launch transient that keeps every band within
 * 10 % with a margin of more than two standard errors. */
#define FZ_TUMBLE_DEG_FRAGMENT 360.0

/* The uniform-attitude average of the friction drag on S/4 per unit cf: each element sees
 * mu = n . u uniform in [-1, 1]; the windward half contributes (1 - mu^2)^(3/2), whose mean over
 * [0, 1] is 3 pi / 16, on S/2, i.e. (3 pi / 8) on S/4 (docs/model.md eq. 4.11). */
#define FZ_FRICTION_TUMBLE (3.0 * M_PI / 8.0)

/* Largest explicit rule accepted: far beyond any accuracy need (the error
 * of docs/model.md sec. 4 has converged by 32 x 64), small enough to stay a cheap allocation. */
#define FZ_AERO_MAX_MU 1024
#define FZ_AERO_MAX_LAMBDA 4096

struct fz_aero {
  fz_aero_model model;
  fz_body body;
  int n_mu, n_lambda;
  double d[3];            /* semi-axes */
  double p[3], p2[3];     /* P = D^alpha and its square */
  double z[3];            /* D^(alpha-1): z = D^(alpha-1) m is along the normal */
  double x[3];            /* D^(alpha+1): x = D^(alpha+1) m / |P m| */
  double kx[3];           /* x x z = kx * (m1 m2, m0 m2, m0 m1) / |P m| */
  double abc, detp, pmin; /* a b c, det P, min |P m| over the sphere */
  double zp[3];           /* D^(alpha-1) P^-1 = D^-1 */
  double r2[3];           /* D^(2 alpha - 2) P^-2 = D^-2 */
  double pp[3];           /* 1 / (p_j p_k), (i, j, k) cyclic */
  double *gx, *gw;        /* Gauss-Legendre nodes and weights on [-1, 1], n_mu */
  double *cl, *sl;        /* cos and sin of the azimuth nodes, n_lambda */
};

/* ------------------------------------------------------------------ */
/* Coefficients                                                         */
/* ------------------------------------------------------------------ */

double fz_cpmax(double mach, double gamma) {
  const double g = gamma;
  if (!(g > 1.0) || !(mach >= 0.0))
    return NAN;
  if (mach == 0.0)
    return 1.0;
  if (isinf(mach)) /* the limit of the Rayleigh pitot formula */
    return 4.0 / (g + 1.0) * pow((g + 1.0) * (g + 1.0) / (4.0 * g), g / (g - 1.0));
  const double m2 = mach * mach;
  if (mach < 1.0) {
    /* (1 + x)^e - 1 as expm1(e log1p(x)): no cancellation as M -> 0, where the
     * textbook form loses all digits (Cpmax = 1 + M^2/4 + (2-g) M^4/24 + ...). */
    const double x = 0.5 * (g - 1.0) * m2;
    return 2.0 / (g * m2) * expm1(g / (g - 1.0) * log1p(x));
  }
  const double r = (g + 1.0) * (g + 1.0) * m2 / (4.0 * g * m2 - 2.0 * (g - 1.0));
  return 2.0 / (g * m2) * (pow(r, g / (g - 1.0)) * (1.0 - g + 2.0 * g * m2) / (g + 1.0) - 1.0);
}

double fz_cd_table_eval(const fz_cd_table *t, double mach) {
  if (t->n <= 0)
    return NAN;
  if (t->n == 1 || mach <= t->mach[0])
    return t->cd[0];
  if (mach >= t->mach[t->n - 1])
    return t->cd[t->n - 1];
  int lo = 0, hi = t->n - 1; /* mach[lo] < mach < mach[hi] */
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    if (t->mach[mid] <= mach)
      lo = mid;
    else
      hi = mid;
  }
  const double f = (mach - t->mach[lo]) / (t->mach[hi] - t->mach[lo]);
  return t->cd[lo] + f * (t->cd[hi] - t->cd[lo]);
}

void fz_aero_model_preset(fz_aero_model *model, fz_aero_preset preset) {
  memset(model, 0, sizeof *model);
  model->preset = preset;
  model->K = 1.0;
  model->cpb = 0.0;
  model->cf = 0.0;
  model->cd_const = 1.28; /* DDESB TP-12's recommended constant */
  model->pm_current_area = 0;
  model->gamma = 1.4;
  model->n_mu = 0;
  model->n_lambda = 0;
  model->damping = 1.0;
  model->tumble_deg = 0.0;
  if (preset == FZ_AERO_FRAGMENT) {
    model->K = 0.0; /* K(M) from the table: the tumble average is Cd_ref(M) */
    model->table = fz_cd_fragment_tp12;
    model->cf = FZ_CF_FRAGMENT;
    model->damping = 0.0;
    model->tumble_deg = FZ_TUMBLE_DEG_FRAGMENT;
  }
}

static const char *const preset_names[] = {"newtonian", "fragment", "point-mass", "custom"};

fz_status fz_aero_preset_parse(const char *name, fz_aero_preset *out, fz_error *err) {
  for (int i = 0; i < 4; ++i) {
    if (name != NULL && strcmp(name, preset_names[i]) == 0) {
      *out = (fz_aero_preset)i;
      return FZ_OK;
    }
  }
  return fz_error_set(err, FZ_EINPUT,
                      "aero preset '%s' is unknown (allowed: newtonian, fragment, point-mass, "
                      "custom)",
                      name != NULL ? name : "(null)");
}

const char *fz_aero_preset_name(fz_aero_preset p) {
  if ((int)p < 0 || (int)p > 3)
    return "unknown";
  return preset_names[p];
}

static fz_status check_table(const fz_cd_table *t, fz_error *err) {
  if (t->n < 0 || t->n > FZ_TABLE_MAX)
    return fz_error_set(err, FZ_EINPUT, "aero.table: %d points is out of range (allowed: 0 to %d)",
                        t->n, FZ_TABLE_MAX);
  for (int i = 0; i < t->n; ++i) {
    if (!isfinite(t->mach[i]) || t->mach[i] < 0.0)
      return fz_error_set(err, FZ_EINPUT,
                          "aero.table: mach[%d] = %g is out of range (allowed: finite, >= 0)", i,
                          t->mach[i]);
    if (!isfinite(t->cd[i]) || t->cd[i] < 0.0)
      return fz_error_set(err, FZ_EINPUT,
                          "aero.table: cd[%d] = %g is out of range (allowed: finite, >= 0)", i,
                          t->cd[i]);
    if (i > 0 && !(t->mach[i] > t->mach[i - 1]))
      return fz_error_set(err, FZ_EINPUT,
                          "aero.table: Mach numbers must be strictly increasing, but mach[%d] = %g "
                          "follows mach[%d] = %g",
                          i, t->mach[i], i - 1, t->mach[i - 1]);
  }
  return FZ_OK;
}

fz_status fz_aero_model_check(const fz_aero_model *m, fz_error *err) {
  if ((int)m->preset < 0 || (int)m->preset > 3)
    return fz_error_set(err, FZ_EINPUT,
                        "aero.preset = %d is unknown (allowed: newtonian, fragment, point-mass, "
                        "custom)",
                        (int)m->preset);
  fz_status st = check_table(&m->table, err);
  if (st != FZ_OK)
    return st;
  if (!(m->gamma > 1.0 && m->gamma <= 3.0))
    return fz_error_set(err, FZ_EINPUT, "aero.gamma = %g is out of range (allowed: 1 < gamma <= 3)",
                        m->gamma);
  if (m->preset == FZ_AERO_POINT_MASS) {
    if (m->table.n == 0 && !(isfinite(m->cd_const) && m->cd_const >= 0.0))
      return fz_error_set(err, FZ_EINPUT,
                          "aero.cd_const = %g is out of range (allowed: finite, >= 0; or give "
                          "aero.table)",
                          m->cd_const);
    if (m->pm_current_area != 0 && m->pm_current_area != 1)
      return fz_error_set(err, FZ_EINPUT,
                          "aero.pm_current_area = %d is out of range (allowed: 0 = mean area S/4, "
                          "1 = current A(u))",
                          m->pm_current_area);
    return FZ_OK;
  }
  if (!isfinite(m->K))
    return fz_error_set(err, FZ_EINPUT,
                        "aero.K = %g is out of range (allowed: finite; > 0 a constant, <= 0 from "
                        "aero.table)",
                        m->K);
  if (m->K <= 0.0 && m->table.n == 0)
    return fz_error_set(err, FZ_EINPUT,
                        "aero.K = %g asks for K(M) from the Cd table, but aero.table is empty "
                        "(allowed: K > 0, or a table with 1 to %d points)",
                        m->K, FZ_TABLE_MAX);
  if (!(isfinite(m->cpb) && m->cpb <= 0.0))
    return fz_error_set(err, FZ_EINPUT,
                        "aero.cpb = %g is out of range (allowed: base pressure coefficient <= 0)",
                        m->cpb);
  if (!(isfinite(m->cf) && m->cf >= 0.0))
    return fz_error_set(err, FZ_EINPUT,
                        "aero.cf = %g is out of range (allowed: skin friction coefficient >= 0)",
                        m->cf);
  if (!(isfinite(m->damping) && m->damping >= 0.0 && m->damping <= 1.0))
    return fz_error_set(
        err, FZ_EINPUT,
        "aero.damping = %g is out of range (allowed: 0 = freestream pressure, to 1 = "
        "the local-velocity Newtonian law)",
        m->damping);
  if (!(isfinite(m->tumble_deg) && m->tumble_deg >= 0.0 && m->tumble_deg <= 1e7))
    return fz_error_set(err, FZ_EINPUT,
                        "aero.tumble_deg = %g is out of range (allowed: 0 = never, or up to 1e7 "
                        "deg)",
                        m->tumble_deg);
  /* K(M) from the table must stay positive: the friction and base drag cannot exceed the
   * table's drag */
  for (int i = 0; m->K <= 0.0 && i < m->table.n; ++i)
    if (!(m->table.cd[i] + m->cpb - FZ_FRICTION_TUMBLE * m->cf > 0.0))
      return fz_error_set(err, FZ_EINPUT,
                          "aero.cf = %g and aero.cpb = %g leave no pressure drag at table point %d "
                          "(Cd = %g at Mach %g): K(M) = 2 (Cd + cpb - (3 pi/8) cf) / Cpmax must be "
                          "positive (allowed: (3 pi/8) cf - cpb < Cd)",
                          m->cf, m->cpb, i, m->table.cd[i], m->table.mach[i]);
  if (m->n_mu < 0 || m->n_mu > FZ_AERO_MAX_MU)
    return fz_error_set(err, FZ_EINPUT,
                        "aero.n_mu = %d is out of range (allowed: 0 = automatic, or 1 to %d)",
                        m->n_mu, FZ_AERO_MAX_MU);
  if (m->n_lambda < 0 || m->n_lambda > FZ_AERO_MAX_LAMBDA)
    return fz_error_set(err, FZ_EINPUT,
                        "aero.n_lambda = %d is out of range (allowed: 0 = 2 n_mu, or 3 to %d)",
                        m->n_lambda, FZ_AERO_MAX_LAMBDA);
  if (m->n_lambda > 0 && m->n_lambda < 3)
    return fz_error_set(err, FZ_EINPUT,
                        "aero.n_lambda = %d is out of range (allowed: 0 = 2 n_mu, or 3 to %d)",
                        m->n_lambda, FZ_AERO_MAX_LAMBDA);
  if (m->n_mu == 0 && m->n_lambda != 0)
    return fz_error_set(err, FZ_EINPUT,
                        "aero.n_lambda = %d needs an explicit aero.n_mu (n_mu = 0 is the "
                        "automatic rule, which chooses both)",
                        m->n_lambda);
  return FZ_OK;
}

/* ------------------------------------------------------------------ */
/* Shared pieces of an evaluation                                       */
/* ------------------------------------------------------------------ */

int fz_aero_begin(const fz_aero_model *model, const fz_body *body, const double V[3], double rho,
                  double sound, fz_aero_result *out) {
  const double speed = fz_v3_norm(V);
  memset(out, 0, sizeof *out);
  if (speed == 0.0)
    out->mach = 0.0;
  else
    out->mach = sound > 0.0 ? speed / sound : INFINITY;
  out->cpmax = fz_cpmax(out->mach, model->gamma);
  if (model->preset == FZ_AERO_POINT_MASS)
    out->K = 0.0; /* no pressure law */
  else if (model->K > 0.0)
    out->K = model->K;
  else /* docs/model.md eq. (4.12): the tumble average of the pressure law is the table */
    out->K =
        2.0 *
        (fz_cd_table_eval(&model->table, out->mach) + model->cpb - FZ_FRICTION_TUMBLE * model->cf) /
        out->cpmax;
  /* With no direction the mean presented area S/4 is the only meaningful area. */
  out->area = speed > 0.0 ? fz_body_projected_area(body, V) : 0.25 * body->S;
  return speed > 0.0 && rho != 0.0;
}

void fz_aero_point_mass(const fz_aero_model *model, const fz_body *body, const double V[3],
                        double rho, fz_aero_result *out) {
  const double speed = fz_v3_norm(V);
  const double cd =
      model->table.n > 0 ? fz_cd_table_eval(&model->table, out->mach) : model->cd_const;
  const double aref = model->pm_current_area ? out->area : 0.25 * body->S;
  const double f = -0.5 * rho * cd * aref * speed;
  fz_v3_scale(V, f, out->F);
  out->M[0] = out->M[1] = out->M[2] = 0.0;
}

void fz_aero_add_base_pressure(const fz_aero_model *model, const fz_body *body, const double V[3],
                               double rho, fz_aero_result *out) {
  if (model->cpb == 0.0)
    return;
  const double d[3] = {body->a, body->b, body->c};
  double g[3];
  for (int k = 0; k < 3; ++k)
    g[k] = V[k] / d[k];
  const double pb = 0.5 * rho * fz_v3_dot(V, V) * model->cpb;
  const double f = M_PI * body->a * body->b * body->c * pb / fz_v3_norm(g);
  for (int k = 0; k < 3; ++k)
    out->F[k] += f * g[k] / d[k];
}

void fz_aero_finish(const double V[3], double rho, fz_aero_result *out) {
  const double speed = fz_v3_norm(V);
  const double q = 0.5 * rho * speed * speed;
  out->cd = -fz_v3_dot(out->F, V) / (speed * q * out->area);
}

void fz_aero_spin_tensor(const double d[3], const double w[3], double S[9]) {
  /* W = [omega]x; (D^-1 W D)_ij = W_ij d_j / d_i, its symmetric part
   * S_ij = W_ij (d_j/d_i - d_i/d_j) / 2 (W antisymmetric). */
  const double W[9] = {0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      S[3 * i + j] = 0.5 * W[3 * i + j] * (d[j] / d[i] - d[i] / d[j]);
}

/* ------------------------------------------------------------------ */
/* The fast rule                                                        */
/* ------------------------------------------------------------------ */

/* Exponent of the intermediate parametrisation s = D^FZ_ALPHA m / |D^FZ_ALPHA m|
 * (see the file comment); 0.4 measured best over alpha in [0, 0.8]. */
#define FZ_ALPHA 0.4

/* Automatic rule size from the flatness r = min/max semi-axis, measured with
 * bench/bench_aero.c against the reference over random directions, shapes
 * b/a in [0.2, 1] and spin ratios up to 0.2 (its "fixed rules" table). Worst
 * force (moment) error in each band at spin ratio <= 0.05 / <= 0.2:
 *   c/a [0.05, 0.07) 16 x 32: 1.1e-4 (8.0e-5) / 1.6e-3 (6.3e-4)
 *   c/a [0.07, 0.1)  16 x 32: 1.9e-5 (1.4e-5) / 1.1e-3 (1.0e-3)
 *   c/a [0.1, 0.2)   12 x 24: 7.1e-5 (7.6e-5) / 5.4e-4 (5.4e-4)
 *   c/a [0.2, 0.3)    8 x 16: 1.1e-4 (5.4e-5) / 8.1e-4 (3.6e-4)
 *   c/a >= 0.3        8 x 16: 4.0e-6 (1.1e-5) / 5.0e-5 (8.4e-5)
 * i.e. at least 6x below docs/model.md sec. 4's 1e-3 / 1e-2 for the force and further below
 * 1e-2 / 3e-2 for the moment: the smallest rule of the table with that margin,
 * since the evaluation's cost is proportional to the node count. Below
 * c/a = 0.05 (outside the requirement) larger rules keep the error small.
 * n_lambda = 2 n_mu: the azimuth circle is twice as long as the mu range. */
static void auto_rule(double r, int *n_mu, int *n_lambda) {
  int n;
  if (r >= 0.2)
    n = 8;
  else if (r >= 0.1)
    n = 12;
  else if (r >= 0.05)
    n = 16;
  else if (r >= 0.035)
    n = 24;
  else
    n = 32;
  *n_mu = n;
  *n_lambda = 2 * n;
}

fz_aero *fz_aero_create(const fz_aero_model *model, const fz_body *body, fz_error *err) {
  if (fz_aero_model_check(model, err) != FZ_OK)
    return NULL;
  if (!(body->a > 0.0 && body->b > 0.0 && body->c > 0.0 && isfinite(body->a) && isfinite(body->b) &&
        isfinite(body->c) && body->S > 0.0 && isfinite(body->S))) {
    fz_error_set(err, FZ_EINPUT,
                 "aero: body semi-axes (%g, %g, %g) m and surface area %g m^2 must be positive "
                 "and finite (initialise the body with fz_body_init)",
                 body->a, body->b, body->c, body->S);
    return NULL;
  }
  int n_mu = model->n_mu, n_lambda = model->n_lambda;
  const double dmin = fmin(body->a, fmin(body->b, body->c));
  if (n_mu == 0) {
    const double dmax = fmax(body->a, fmax(body->b, body->c));
    auto_rule(dmin / dmax, &n_mu, &n_lambda);
  } else if (n_lambda == 0) {
    n_lambda = 2 * n_mu;
  }
  fz_aero *ae = calloc(1, sizeof *ae);
  double *buf = malloc(sizeof(double) * (size_t)(2 * n_mu + 2 * n_lambda));
  if (ae == NULL || buf == NULL) {
    free(ae);
    free(buf);
    fz_error_set(err, FZ_ENOMEM, "aero: out of memory for a %d x %d rule", n_mu, n_lambda);
    return NULL;
  }
  ae->model = *model;
  ae->body = *body;
  ae->n_mu = n_mu;
  ae->n_lambda = n_lambda;
  ae->gx = buf;
  ae->gw = buf + n_mu;
  ae->cl = buf + 2 * n_mu;
  ae->sl = buf + 2 * n_mu + n_lambda;
  fz_quad_gauss_legendre(n_mu, ae->gx, ae->gw);
  for (int l = 0; l < n_lambda; ++l) {
    const double lam = 2.0 * M_PI * l / n_lambda;
    ae->cl[l] = cos(lam);
    ae->sl[l] = sin(lam);
  }
  const double al = FZ_ALPHA;
  ae->d[0] = body->a;
  ae->d[1] = body->b;
  ae->d[2] = body->c;
  for (int k = 0; k < 3; ++k) {
    ae->p[k] = pow(ae->d[k], al);
    ae->p2[k] = ae->p[k] * ae->p[k];
    ae->z[k] = pow(ae->d[k], al - 1.0);
    ae->x[k] = pow(ae->d[k], al + 1.0);
  }
  /* (x x z)_i = kx_i m_j m_k / |P m| for (i, j, k) cyclic */
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    ae->kx[i] = ae->x[j] * ae->z[k] - ae->x[k] * ae->z[j];
    ae->zp[i] = ae->z[i] / ae->p[i];
    ae->r2[i] = (ae->z[i] * ae->z[i]) / ae->p2[i];
    ae->pp[i] = 1.0 / (ae->p[j] * ae->p[k]);
  }
  ae->abc = body->a * body->b * body->c;
  ae->detp = ae->p[0] * ae->p[1] * ae->p[2];
  ae->pmin = pow(dmin, al);
  return ae;
}

void fz_aero_free(fz_aero *aero) {
  if (aero == NULL)
    return;
  free(aero->gx);
  free(aero);
}

int fz_aero_uses_attitude(const fz_aero *aero) {
  return !(aero->model.preset == FZ_AERO_POINT_MASS && !aero->model.pm_current_area);
}

void fz_aero_rule(const fz_aero *aero, int *n_mu, int *n_lambda) {
  const int pm = aero->model.preset == FZ_AERO_POINT_MASS;
  if (n_mu != NULL)
    *n_mu = pm ? 0 : aero->n_mu;
  if (n_lambda != NULL)
    *n_lambda = pm ? 0 : aero->n_lambda;
}

/* Orthonormal e1, e2 completing w (unit) to a right-handed frame. */
static void complete_frame(const double w[3], double e1[3], double e2[3]) {
  /* Cross with the coordinate axis least aligned with w: well conditioned. */
  double t[3] = {0.0, 0.0, 0.0};
  const double ax = fabs(w[0]), ay = fabs(w[1]), az = fabs(w[2]);
  t[(ax <= ay && ax <= az) ? 0 : (ay <= az ? 1 : 2)] = 1.0;
  fz_v3_cross(w, t, e1);
  fz_v3_scale(e1, 1.0 / fz_v3_norm(e1), e1);
  fz_v3_cross(w, e1, e2);
}

/* The rule's frame for one evaluation: pole w along g = D^(alpha-1) V, the
 * spin tensor and the lower end of the mu interval. */
typedef struct {
  double g[3], gn, w[3], e1[3], e2[3];
  double S[9];  /* symmetric part of D^(alpha-1) [omega]x D^(alpha+1) */
  double mu_lo; /* -mu0, mu0 bounding the spin term */
} rule_frame;

static void make_frame(const fz_aero *ae, const double V[3], const double om[3], rule_frame *fr) {
  for (int k = 0; k < 3; ++k)
    fr->g[k] = V[k] * ae->z[k];
  fr->gn = fz_v3_norm(fr->g);
  fz_v3_scale(fr->g, 1.0 / fr->gn, fr->w);
  complete_frame(fr->w, fr->e1, fr->e2);
  const double W[9] = {0.0, -om[2], om[1], om[2], 0.0, -om[0], -om[1], om[0], 0.0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      fr->S[3 * i + j] = 0.5 * W[3 * i + j] * (ae->z[i] * ae->x[j] - ae->z[j] * ae->x[i]);
  /* |m^T S m| / |P m| <= ||S||_2 / min|P m| and ||S||_2 <= sqrt(2/3) ||S||_F
   * for a traceless symmetric S (its diagonal is zero). */
  const double sf2 = 2.0 * (fr->S[1] * fr->S[1] + fr->S[2] * fr->S[2] + fr->S[5] * fr->S[5]);
  fr->mu_lo = -fmin(1.0, sqrt(2.0 / 3.0 * sf2) / (ae->pmin * fr->gn));
}

/* The pressure rule over the whole mu x lambda grid in one call, branch-free
 * (max(0, h) = (h + |h|) / 2, exact) over structure-of-arrays node tables.
 *
 * Variables. A node m = mu w + rho (cos(lambda) e1 + sin(lambda) e2) enters
 * only through n = P m / rho = (mu / rho) P w + u(lambda), u = P (cos e1 +
 * sin e2): |P m|^2 = rho^2 |n|^2, |z|^2 = rho^2 sum_k n_k^2 / d_k^2, and the
 * force and moment terms are homogeneous in n (degree -5 after the weights),
 * so the factors P^-1 (force, moment, S) are applied once per evaluation and
 * rho^-5 and the row weight w_i go into the row's constants: h is scaled by
 * s_i = sqrt(w_i rho^-5) / 2. rho > 0: mu = mu_lo + (1 - mu_lo) (x_i + 1) / 2
 * with the Gauss nodes x_i at least ~2e-6 inside (-1, 1) for n_mu <= 1024.
 * The same integrand at the same nodes, in 26 multiplications, one sqrt and
 * one division per node instead of 36.
 *
 * Loops. u(lambda) is tabulated per evaluation in chunks of FZ_CHUNK nodes and
 * the row constants in chunks of FZ_ROWS rows (a vectorised loop, so no
 * row waits for its own sqrt and division chain). The azimuth loop runs in
 * blocks of FZ_LANES nodes into per-lane accumulators that persist across the
 * rows: one horizontal reduction per evaluation, not one per row, and the CPU
 * overlaps consecutive rows. n_lambda % FZ_LANES nodes per row go through the
 * same code as a scalar tail (explicit rules of any size).
 *
 * GCC vectorises the loops only without errno for sqrt (-fno-math-errno: 1.5 to
 * 2x faster, measured); a function attribute cannot switch that for a builtin,
 * so it is left to the build flags. The function is compiled three times
 * (AVX-512, AVX2+FMA, baseline x86-64) and the loader picks the widest the CPU
 * has. ns per evaluation on this machine's EPYC, medians of bench_aero (`make
 * -j2 build/rel/bench/bench_aero && FZ_PROG=$PWD/bin/fragzone FZ_ROOT=$PWD
 * build/rel/bench/bench_aero`), 8 x 16 / 12 x 24 / 16 x 32: one call per row
 * with a reduction per row 560 / 845 / 1270; this function, before the change
 * of variables and the row tables 440 / 680 / 1050; now 290 / 445 / 670 on a
 * quiet machine (up to 370 / 590 / 800 with other VMs busy; interleaved runs
 * of old and new code: 1.9x faster for all three). */
typedef struct {
  const double *gx, *gw; /* Gauss-Legendre nodes and weights on [-1, 1] */
  const double *cl, *sl; /* cos and sin of the azimuth nodes */
  int n_mu, n_lambda;
  double w[3], e1[3], e2[3]; /* P w, P e1, P e2 */
  double gn, mu_lo, half;    /* |g|, mu interval [mu_lo, 1], its half length */
  double s01, s02, s12;      /* 2 S_ij / (p_i p_j) */
  double r[3];               /* d_k^-2 = D^(2 alpha - 2) / P^2 */
} grid_args;

#define FZ_LANES 8  /* accumulator lanes: one AVX-512 vector, two AVX2 ones */
#define FZ_ROWS 32  /* rows whose constants are tabulated at a time */
#define FZ_CHUNK 64 /* azimuth nodes tabulated at a time (a multiple of FZ_LANES) */

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(FZ_NO_CLONES)
#define FZ_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define FZ_SIMD_CLONES
#endif

/* The clone the loader's resolver picks: GCC's target_clones resolver takes the first of the
 * list, in order of priority, whose ISA level the CPU supports (__builtin_cpu_supports of the
 * same names), so asking the same questions names the code that runs. */
const char *fz_aero_simd_path(void) {
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(FZ_NO_CLONES)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("x86-64-v4"))
    return "x86-64-v4 (AVX-512)";
  if (__builtin_cpu_supports("x86-64-v3"))
    return "x86-64-v3 (AVX2, FMA)";
  return "x86-64 (SSE2)";
#else
  return "single build (no clones)";
#endif
}

/* One row's constants: n = b + u(lambda); hmu = s_i g . m, the spin
 * coefficients times s_i rho. */
typedef struct {
  double b0, b1, b2, hmu, s01, s02, s12;
} grid_row;

/* One node's six terms: f n_k and f n_i n_j / |n| for the force and moment,
 * f = (h + |h|)^2 / (|z|^2 |n|^4) in the scaled variables (module comment).
 * One sqrt and one division per node: inv = 1 / (|z|^2 |n|^5). */
#define FZ_NODE_TERMS(ga, rw, u0, u1, u2, t0, t1, t2, t3, t4, t5)                                  \
  do {                                                                                             \
    const double n0 = (rw).b0 + (u0);                                                              \
    const double n1 = (rw).b1 + (u1);                                                              \
    const double n2 = (rw).b2 + (u2);                                                              \
    const double nn0 = n0 * n0, nn1 = n1 * n1, nn2 = n2 * n2;                                      \
    const double q2m = nn0 + nn1 + nn2;                                        /* |n|^2 */         \
    const double z2m = (ga)->r[0] * nn0 + (ga)->r[1] * nn1 + (ga)->r[2] * nn2; /* |z|^2 */         \
    const double qn = sqrt(q2m), zq4 = z2m * q2m * q2m;                                            \
    const double inv = 1.0 / (zq4 * qn);                                                           \
    const double rq = inv * zq4; /* 1 / |n| */                                                     \
    const double n12 = n1 * n2, n02 = n0 * n2, n01 = n0 * n1;                                      \
    double h = (rw).hmu + ((rw).s01 * n01 + (rw).s02 * n02 + (rw).s12 * n12) * rq; /* s z.V_p */   \
    h = h + fabs(h);                                                                               \
    const double fq = h * h * inv; /* f / |n| */                                                   \
    const double f = fq * qn;                                                                      \
    (t0) += f * n0;                                                                                \
    (t1) += f * n1;                                                                                \
    (t2) += f * n2;                                                                                \
    (t3) += fq * n12;                                                                              \
    (t4) += fq * n02;                                                                              \
    (t5) += fq * n01;                                                                              \
  } while (0)

FZ_SIMD_CLONES static void pressure_grid(const grid_args *ga, double out[6]) {
  double a0[FZ_LANES], a1[FZ_LANES], a2[FZ_LANES], a3[FZ_LANES], a4[FZ_LANES], a5[FZ_LANES];
  for (int j = 0; j < FZ_LANES; ++j)
    a0[j] = a1[j] = a2[j] = a3[j] = a4[j] = a5[j] = 0.0;
  double t0 = 0.0, t1 = 0.0, t2 = 0.0, t3 = 0.0, t4 = 0.0, t5 = 0.0;
  double u0[FZ_CHUNK], u1[FZ_CHUNK], u2[FZ_CHUNK];
  for (int c0 = 0; c0 < ga->n_lambda; c0 += FZ_CHUNK) {
    const int nc = ga->n_lambda - c0 < FZ_CHUNK ? ga->n_lambda - c0 : FZ_CHUNK;
    const int nv = nc - nc % FZ_LANES;
    for (int l = 0; l < nc; ++l) {
      const double c = ga->cl[c0 + l], s = ga->sl[c0 + l];
      u0[l] = ga->e1[0] * c + ga->e2[0] * s;
      u1[l] = ga->e1[1] * c + ga->e2[1] * s;
      u2[l] = ga->e1[2] * c + ga->e2[2] * s;
    }
    for (int i0 = 0; i0 < ga->n_mu; i0 += FZ_ROWS) {
      const int nr = ga->n_mu - i0 < FZ_ROWS ? ga->n_mu - i0 : FZ_ROWS;
      double rb0[FZ_ROWS], rb1[FZ_ROWS], rb2[FZ_ROWS], rhm[FZ_ROWS], r01[FZ_ROWS], r02[FZ_ROWS],
          r12[FZ_ROWS];
#pragma omp simd
      for (int i = 0; i < nr; ++i) {
        const double mu = ga->mu_lo + ga->half * (ga->gx[i0 + i] + 1.0);
        const double rr = 1.0 - mu * mu;
        const double rho = sqrt(rr > 0.0 ? rr : 0.0), ir = 1.0 / rho;
        const double sw = 0.5 * sqrt(ga->gw[i0 + i] * ga->half * ir) * ir * ir;
        const double sr = sw * rho;
        rb0[i] = mu * ga->w[0] * ir;
        rb1[i] = mu * ga->w[1] * ir;
        rb2[i] = mu * ga->w[2] * ir;
        rhm[i] = sw * ga->gn * mu;
        r01[i] = sr * ga->s01;
        r02[i] = sr * ga->s02;
        r12[i] = sr * ga->s12;
      }
      for (int i = 0; i < nr; ++i) {
        const grid_row rw = {rb0[i], rb1[i], rb2[i], rhm[i], r01[i], r02[i], r12[i]};
        for (int l0 = 0; l0 < nv; l0 += FZ_LANES) {
#pragma omp simd
          for (int j = 0; j < FZ_LANES; ++j)
            FZ_NODE_TERMS(ga, rw, u0[l0 + j], u1[l0 + j], u2[l0 + j], a0[j], a1[j], a2[j], a3[j],
                          a4[j], a5[j]);
        }
        for (int l = nv; l < nc; ++l)
          FZ_NODE_TERMS(ga, rw, u0[l], u1[l], u2[l], t0, t1, t2, t3, t4, t5);
      }
    }
  }
  for (int j = 0; j < FZ_LANES; ++j) {
    t0 += a0[j];
    t1 += a1[j];
    t2 += a2[j];
    t3 += a3[j];
    t4 += a4[j];
    t5 += a5[j];
  }
  out[0] = t0;
  out[1] = t1;
  out[2] = t2;
  out[3] = t3;
  out[4] = t4;
  out[5] = t5;
}

/* Windward pressure part: F and M per unit (-(1/2) rho K Cpmax a b c det P). */
/* The grid arguments of one evaluation (pressure_grid, friction_grid). */
static void grid_setup(const fz_aero *ae, const rule_frame *fr, grid_args *ga) {
  ga->gx = ae->gx;
  ga->gw = ae->gw;
  ga->cl = ae->cl;
  ga->sl = ae->sl;
  ga->n_mu = ae->n_mu;
  ga->n_lambda = ae->n_lambda;
  for (int k = 0; k < 3; ++k) {
    ga->w[k] = ae->p[k] * fr->w[k];
    ga->e1[k] = ae->p[k] * fr->e1[k];
    ga->e2[k] = ae->p[k] * fr->e2[k];
    ga->r[k] = ae->r2[k];
  }
  ga->gn = fr->gn;
  ga->mu_lo = fr->mu_lo;
  ga->half = 0.5 * (1.0 - fr->mu_lo);
  ga->s01 = 2.0 * fr->S[1] * ae->pp[2];
  ga->s02 = 2.0 * fr->S[2] * ae->pp[1];
  ga->s12 = 2.0 * fr->S[5] * ae->pp[0];
}

static void pressure_sums(const fz_aero *ae, const rule_frame *fr, double F[3], double M[3]) {
  grid_args ga;
  grid_setup(ae, fr, &ga);
  double acc[6];
  pressure_grid(&ga, acc);
  const double wl = 2.0 * M_PI / ae->n_lambda;
  for (int k = 0; k < 3; ++k) {
    F[k] = wl * acc[k] * ae->zp[k];
    M[k] = wl * acc[3 + k] * ae->kx[k] * ae->pp[k];
  }
}

/* Skin friction without spin, over the pressure rule's grid in its scaled variables (the
 * comment of pressure_grid): with the surface's rotation left out of the local velocity (damping
 * = 0, or no spin) the windward side is exactly the rule's mu > 0, so every node is windward and
 * the shear integrand is smooth there: it converges with the rule like the pressure. With
 * n = b + u(lambda) (P m = rho n), D^-1 n is along the normal, x = D n / |n|, and the element is
 * dA = a b c det P rho |D^-1 n| / (rho |n|)^4 dOmega_m; with nv = (D^-1 n) . V and dd = |D^-1 n|^2
 * the tangential velocity is V_t = V - (nv / dd) D^-1 n. Per node, f = w |V_t| |D^-1 n| / (rho^3
 * |n|^4) and g = f nv / dd; the sums give F = det P (sum f V - sum g D^-1 n) and M = det P (sum f x
 * x V - sum g x x D^-1 n), x x D^-1 n = n_j n_k (d_j/d_k - d_k/d_j) / |n| for (i, j, k) cyclic,
 * in the units of friction_sums. Measured: the same integral as friction_sums to 1e-13 (test),
 * at the cost of the pressure kernel instead of 16 times it. */
typedef struct {
  double b0, b1, b2, c; /* b = mu P w / rho, c = w_i / rho^3 */
} fgrid_row;

FZ_SIMD_CLONES static void friction_grid(const grid_args *ga, const double d[3], const double V[3],
                                         double out[10]) {
  double a0[FZ_LANES], a1[FZ_LANES], a2[FZ_LANES], a3[FZ_LANES], a4[FZ_LANES], a5[FZ_LANES],
      a6[FZ_LANES], a7[FZ_LANES], a8[FZ_LANES], a9[FZ_LANES];
  for (int j = 0; j < FZ_LANES; ++j)
    a0[j] = a1[j] = a2[j] = a3[j] = a4[j] = a5[j] = a6[j] = a7[j] = a8[j] = a9[j] = 0.0;
  double t0 = 0.0, t1 = 0.0, t2 = 0.0, t3 = 0.0, t4 = 0.0, t5 = 0.0, t6 = 0.0, t7 = 0.0, t8 = 0.0,
         t9 = 0.0;
  const double id0 = 1.0 / d[0], id1 = 1.0 / d[1], id2 = 1.0 / d[2];
  const double V0 = V[0], V1 = V[1], V2 = V[2], VV = V0 * V0 + V1 * V1 + V2 * V2;
  double u0[FZ_CHUNK], u1[FZ_CHUNK], u2[FZ_CHUNK];
#define FZ_FRICTION_NODE(rw, e0, e1, e2, s0, s1, s2, s3, s4, s5, s6, s7, s8, s9)                   \
  do {                                                                                             \
    const double n0 = (rw).b0 + (e0), n1 = (rw).b1 + (e1), n2 = (rw).b2 + (e2);                    \
    const double dn0 = n0 * id0, dn1 = n1 * id1, dn2 = n2 * id2;                                   \
    const double dd = dn0 * dn0 + dn1 * dn1 + dn2 * dn2;                                           \
    const double nv = dn0 * V0 + dn1 * V1 + dn2 * V2;                                              \
    const double q2 = n0 * n0 + n1 * n1 + n2 * n2;                                                 \
    const double qn = sqrt(q2), sdd = sqrt(dd);                                                    \
    const double q4 = q2 * q2, inv = 1.0 / (dd * q4 * qn);                                         \
    const double rd = inv * q4 * qn, rq = inv * dd * q4, r4 = inv * dd * qn;                       \
    const double vt2 = VV - nv * nv * rd;                                                          \
    const double f = (rw).c * sqrt(vt2 > 0.0 ? vt2 : 0.0) * sdd * r4;                              \
    const double g = f * nv * rd, gq = g * rq, fq = f * rq;                                        \
    (s0) += f;                                                                                     \
    (s1) += fq * n0;                                                                               \
    (s2) += fq * n1;                                                                               \
    (s3) += fq * n2;                                                                               \
    (s4) += g * dn0;                                                                               \
    (s5) += g * dn1;                                                                               \
    (s6) += g * dn2;                                                                               \
    (s7) += gq * n1 * n2;                                                                          \
    (s8) += gq * n0 * n2;                                                                          \
    (s9) += gq * n0 * n1;                                                                          \
  } while (0)
  for (int c0 = 0; c0 < ga->n_lambda; c0 += FZ_CHUNK) {
    const int nc = ga->n_lambda - c0 < FZ_CHUNK ? ga->n_lambda - c0 : FZ_CHUNK;
    const int nvl = nc - nc % FZ_LANES;
    for (int l = 0; l < nc; ++l) {
      const double c = ga->cl[c0 + l], sn = ga->sl[c0 + l];
      u0[l] = ga->e1[0] * c + ga->e2[0] * sn;
      u1[l] = ga->e1[1] * c + ga->e2[1] * sn;
      u2[l] = ga->e1[2] * c + ga->e2[2] * sn;
    }
    for (int i = 0; i < ga->n_mu; ++i) {
      const double mu = ga->mu_lo + ga->half * (ga->gx[i] + 1.0);
      const double rr = 1.0 - mu * mu;
      const double rho = sqrt(rr > 0.0 ? rr : 0.0), ir = 1.0 / rho;
      const fgrid_row rw = {mu * ga->w[0] * ir, mu * ga->w[1] * ir, mu * ga->w[2] * ir,
                            ga->gw[i] * ga->half * ir * ir * ir};
      for (int l0 = 0; l0 < nvl; l0 += FZ_LANES) {
#pragma omp simd
        for (int j = 0; j < FZ_LANES; ++j)
          FZ_FRICTION_NODE(rw, u0[l0 + j], u1[l0 + j], u2[l0 + j], a0[j], a1[j], a2[j], a3[j],
                           a4[j], a5[j], a6[j], a7[j], a8[j], a9[j]);
      }
      for (int l = nvl; l < nc; ++l)
        FZ_FRICTION_NODE(rw, u0[l], u1[l], u2[l], t0, t1, t2, t3, t4, t5, t6, t7, t8, t9);
    }
  }
#undef FZ_FRICTION_NODE
  for (int j = 0; j < FZ_LANES; ++j) {
    t0 += a0[j];
    t1 += a1[j];
    t2 += a2[j];
    t3 += a3[j];
    t4 += a4[j];
    t5 += a5[j];
    t6 += a6[j];
    t7 += a7[j];
    t8 += a8[j];
    t9 += a9[j];
  }
  const double r[10] = {t0, t1, t2, t3, t4, t5, t6, t7, t8, t9};
  for (int k = 0; k < 10; ++k)
    out[k] = r[k];
}

/* The friction of friction_grid in the units of friction_sums. */
static void friction_fast(const fz_aero *ae, const rule_frame *fr, const double V[3], double F[3],
                          double M[3]) {
  grid_args ga;
  grid_setup(ae, fr, &ga);
  double a[10];
  friction_grid(&ga, ae->d, V, a);
  const double wl = 2.0 * M_PI / ae->n_lambda * ae->detp;
  const double ax[3] = {a[1] * ae->d[0], a[2] * ae->d[1], a[3] * ae->d[2]}; /* sum f x */
  double xv[3];
  fz_v3_cross(ax, V, xv);
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const double kd = ae->d[j] / ae->d[k] - ae->d[k] / ae->d[j];
    F[i] = wl * (a[0] * V[i] - a[4 + i]);
    M[i] = wl * (xv[i] - kd * a[7 + i]);
  }
}

/* Skin friction (optional, docs/model.md sec. 4): shear Cf (1/2) rho |V_t|^2 against
 * V_t on the windward side; F and M per unit (-(1/2) rho Cf a b c). The
 * windward indicator is evaluated at the nodes, so with spin this part
 * converges only algebraically (default cf = 0). */
static void friction_sums(const fz_aero *ae, const rule_frame *fr, const double V[3],
                          const double om[3], double F[3], double M[3]) {
  const double half = 0.5 * (1.0 - fr->mu_lo);
  const double wl = 2.0 * M_PI / ae->n_lambda;
  for (int k = 0; k < 3; ++k)
    F[k] = M[k] = 0.0;
  for (int i = 0; i < ae->n_mu; ++i) {
    const double mu = fr->mu_lo + half * (ae->gx[i] + 1.0);
    const double rho = sqrt(fmax(0.0, 1.0 - mu * mu));
    const double wi = ae->gw[i] * half * wl;
    for (int l = 0; l < ae->n_lambda; ++l) {
      double m[3], s[3], x[3], y[3], Vp[3], t[3], dF[3], dM[3];
      for (int k = 0; k < 3; ++k)
        m[k] = mu * fr->w[k] + rho * (fr->e1[k] * ae->cl[l] + fr->e2[k] * ae->sl[l]);
      double q2m = 0.0;
      for (int k = 0; k < 3; ++k)
        q2m += ae->p2[k] * m[k] * m[k];
      const double q = sqrt(q2m);
      for (int k = 0; k < 3; ++k) {
        s[k] = ae->p[k] * m[k] / q;
        x[k] = ae->d[k] * s[k];
        y[k] = s[k] / ae->d[k];
      }
      fz_v3_cross(om, x, t);
      for (int k = 0; k < 3; ++k)
        Vp[k] = V[k] + t[k];
      const double h = fz_v3_dot(y, Vp);
      if (!(h > 0.0))
        continue;
      const double yn = fz_v3_norm(y);
      const double vn = h / yn; /* n . V_p */
      for (int k = 0; k < 3; ++k)
        t[k] = Vp[k] - vn * y[k] / yn; /* V_t */
      /* |V_t| V_t dA / (abc dOmega_m), dA = abc |y| dOmega_s, dOmega_s = det P / q^3 dOmega_m */
      fz_v3_scale(t, wi * fz_v3_norm(t) * yn * ae->detp / (q2m * q), dF);
      fz_v3_cross(x, dF, dM);
      for (int k = 0; k < 3; ++k) {
        F[k] += dF[k];
        M[k] += dM[k];
      }
    }
  }
}

double fz_aero_tumble_cd(const fz_aero *ae, double mach) {
  const fz_aero_model *m = &ae->model;
  if (m->preset == FZ_AERO_POINT_MASS)
    return m->table.n > 0 ? fz_cd_table_eval(&m->table, mach) : m->cd_const;
  if (m->K <= 0.0) /* the identity (4.11) with K(M) of (4.12) */
    return fz_cd_table_eval(&m->table, mach);
  return 0.5 * m->K * fz_cpmax(mach, m->gamma) - m->cpb + FZ_FRICTION_TUMBLE * m->cf;
}

void fz_aero_eval_tumbling(const fz_aero *ae, const double V[3], double rho, double sound,
                           fz_aero_result *out) {
  if (!fz_aero_begin(&ae->model, &ae->body, V, rho, sound, out))
    return;
  out->area = 0.25 * ae->body.S;
  const double f = -0.5 * rho * fz_aero_tumble_cd(ae, out->mach) * out->area * fz_v3_norm(V);
  fz_v3_scale(V, f, out->F);
  fz_aero_finish(V, rho, out);
}

double fz_aero_tumble_angle(const fz_aero *ae) {
  return ae->model.preset == FZ_AERO_POINT_MASS ? 0.0 : ae->model.tumble_deg * (M_PI / 180.0);
}

void fz_aero_eval(const fz_aero *ae, const double V[3], const double omega[3], double rho,
                  double sound, fz_aero_result *out) {
  const fz_aero_model *model = &ae->model;
  if (!fz_aero_begin(model, &ae->body, V, rho, sound, out))
    return;
  if (model->preset == FZ_AERO_POINT_MASS) {
    fz_aero_point_mass(model, &ae->body, V, rho, out);
    fz_aero_finish(V, rho, out);
    return;
  }
  /* The surface's rotational velocity enters the local velocity with the factor damping
   * (docs/model.md eq. 4.3): 0 evaluates the pressure in the freestream alone. */
  const double kd = model->damping;
  const double om_p[3] = {kd * omega[0], kd * omega[1], kd * omega[2]};
  omega = om_p;
  rule_frame fr;
  make_frame(ae, V, omega, &fr);
  double F[3], M[3];
  pressure_sums(ae, &fr, F, M);
  const double cp = -0.5 * rho * out->K * out->cpmax * ae->abc * ae->detp;
  for (int k = 0; k < 3; ++k) {
    out->F[k] = cp * F[k];
    out->M[k] = cp * M[k];
  }
  if (model->cf > 0.0) {
    if (fr.mu_lo == 0.0)
      friction_fast(ae, &fr, V, F, M);
    else
      friction_sums(ae, &fr, V, omega, F, M);
    const double cfc = -0.5 * rho * model->cf * ae->abc;
    for (int k = 0; k < 3; ++k) {
      out->F[k] += cfc * F[k];
      out->M[k] += cfc * M[k];
    }
  }
  fz_aero_add_base_pressure(model, &ae->body, V, rho, out);
  fz_aero_finish(V, rho, out);
}

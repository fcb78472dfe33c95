/* warhead.c -- the munition as a fragment source (docs/model.md sec. 7): explosives,
 * frustum-shell segments, Gurney launch speed, Mott mass distribution, Taylor
 * angle. Pure functions of their arguments; no I/O. */
#include "fz_hazard.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* data/explosives.csv compiled in (keep the two identical: a test compares them).
 * Gurney sqrt(2E): Kennedy, SC-RR-70-790 (1970), Table 2 (TNT, Comp B, RDX, HMX, PETN);
 * IATG 01.80 cl. 7.2 as quoted publicly (Tritonal, C-4, Octol, Tetryl; H-6 from DDESB
 * TP-12 Table 2, 8380 ft/s). Published values differ by up to ~10 % between sources.
 * Detonation velocity and density: commonly published handbook values.
 * Mott B [kg^1/2 m^-7/6] = 12.227 x the oz^1/2 in^-7/6 values recalled from the TM5-1300 /
 * UFC 3-340-02 table (TNT 0.303, Comp B 0.222, Tritonal 0.305, H-6 0.256), NOT checked
 * against that table: indicative only; 0 = not tabulated. */
static const fz_explosive explosives[] = {
    {"TNT", 2370, 6900, 1630, 3.70}, {"CompB", 2710, 7980, 1720, 2.71},
    {"RDX", 2830, 8750, 1760, 0},    {"HMX", 2970, 9100, 1890, 0},
    {"PETN", 2930, 8260, 1760, 0},   {"Tritonal", 2316, 6700, 1720, 3.73},
    {"C4", 2530, 8040, 1590, 0},     {"Octol", 2896, 8480, 1800, 0},
    {"Tetryl", 2499, 7570, 1710, 0}, {"H6", 2554, 7190, 1760, 3.13},
};
#define N_EXPLOSIVES ((int)(sizeof explosives / sizeof explosives[0]))

const fz_explosive *fz_explosive_table(int *n) {
  if (n)
    *n = N_EXPLOSIVES;
  return explosives;
}

static int name_eq(const char *a, const char *b) {
  for (; *a && *b; a++, b++)
    if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
      return 0;
  return *a == *b;
}

fz_status fz_explosive_lookup(const char *name, fz_explosive *out, fz_error *err) {
  for (int i = 0; name && i < N_EXPLOSIVES; i++)
    if (name_eq(name, explosives[i].name)) {
      *out = explosives[i];
      return FZ_OK;
    }
  char known[256] = "";
  size_t used = 0;
  for (int i = 0; i < N_EXPLOSIVES && used < sizeof known; i++) {
    const int w =
        snprintf(known + used, sizeof known - used, "%s%s", i ? ", " : "", explosives[i].name);
    used += w > 0 ? (size_t)w : 0;
  }
  return fz_error_set(err, FZ_EINPUT, "explosive \"%s\": unknown; known explosives: %s",
                      name ? name : "(null)", known);
}

static int bad(double x, double lo, double hi) {
  return !isfinite(x) || x <= lo || x > hi;
}

fz_status fz_explosive_check(const fz_explosive *e, fz_error *err) {
  if (bad(e->gurney, 0, 10000))
    return fz_error_set(err, FZ_EINPUT, "explosive.gurney = %g m/s: must be within (0, 10000]",
                        e->gurney);
  if (bad(e->detonation, 0, 20000))
    return fz_error_set(err, FZ_EINPUT, "explosive.detonation = %g m/s: must be within (0, 20000]",
                        e->detonation);
  if (bad(e->density, 0, 5000))
    return fz_error_set(err, FZ_EINPUT, "explosive.density = %g kg/m^3: must be within (0, 5000]",
                        e->density);
  if (!isfinite(e->mott_b) || e->mott_b < 0 || e->mott_b > 100)
    return fz_error_set(err, FZ_EINPUT,
                        "explosive.mott_b = %g kg^1/2 m^-7/6: must be within [0, 100] (0 = none)",
                        e->mott_b);
  return FZ_OK;
}

/* Gurney (1943); forms as in Kennedy SC-RR-70-790. 1/sqrt(inf) = 0: inert gives 0, not NaN. */
double fz_gurney_cylinder(double gurney, double mc) {
  return gurney / sqrt(mc + 0.5);
}
double fz_gurney_sphere(double gurney, double mc) {
  return gurney / sqrt(mc + 0.6);
}
double fz_gurney_plate(double gurney, double mc) {
  return gurney / sqrt(mc + 1.0 / 3.0);
}

/* Mott (1947) as used in TM5-1300 / UFC 3-340-02: mu^1/2 = B t^5/6 d^1/3 (1 + t/d). */
double fz_mott_mu(double B, double t, double d) {
  const double s = B * pow(t, 5.0 / 6.0) * cbrt(d) * (1.0 + t / d);
  return s * s;
}

/* N(>m) = N0 exp(-(m/mu)^1/2): the count in [lo, hi] as exp(-s_lo) (1 - exp(-(s_hi - s_lo)))
 * with expm1, so that a far-tail interval is not lost to cancellation. */
double fz_mott_count(double n0, double mu, double lo, double hi) {
  if (!(hi > lo) || !(mu > 0))
    return 0.0;
  const double slo = sqrt(lo / mu), shi = sqrt(hi / mu);
  return n0 * exp(-slo) * -expm1(-(shi - slo));
}

double fz_mass_table_count(const double *edges, const double *counts, int bins, double lo,
                           double hi) {
  double n = 0.0;
  for (int i = 0; i < bins; i++) {
    const double a = fmax(edges[i], lo), b = fmin(edges[i + 1], hi);
    if (b > a)
      n += counts[i] * log(b / a) / log(edges[i + 1] / edges[i]);
  }
  return n;
}

/* Taylor (1941): the casing element turns by 2 delta, its velocity by delta from the normal. */
double fz_taylor_angle(double v0, double D) {
  const double s = v0 / (2.0 * D);
  return s <= 1.0 ? asin(s) : NAN;
}

void fz_segment_default(fz_segment *seg) {
  memset(seg, 0, sizeof *seg);
  seg->rho_casing = 7850.0;
  seg->fill = FZ_FILL_VOLUME;
}

void fz_munition_default(fz_munition *m) {
  memset(m, 0, sizeof *m);
  m->initiation = FZ_INIT_NOSE;
  m->explosive = explosives[0];
}

/* Inner radii as the segment gives them (t_wall radial, or the diameters). */
static void inner_radii(const fz_segment *g, double *ri0, double *ri1) {
  if (g->t_wall > 0) {
    *ri0 = 0.5 * g->d_out0 - g->t_wall;
    *ri1 = 0.5 * g->d_out1 - g->t_wall;
  } else {
    *ri0 = 0.5 * g->d_in0;
    *ri1 = 0.5 * g->d_in1;
  }
}

static double frustum_volume(double L, double r0, double r1) {
  return M_PI * L / 3.0 * (r0 * r0 + r0 * r1 + r1 * r1);
}

static fz_status segment_check(const fz_munition *m, int k, fz_error *err) {
  const fz_segment *g = &m->segments[k];
  if (!isfinite(g->x0) || fabs(g->x0) > 100)
    return fz_error_set(err, FZ_EINPUT, "segment[%d].x0 = %g m: must be within [-100, 100]", k,
                        g->x0);
  if (!isfinite(g->x1) || g->x1 <= g->x0 || g->x1 - g->x0 > 100)
    return fz_error_set(err, FZ_EINPUT,
                        "segment[%d].x1 = %g m: must be within (x0, x0 + 100] = (%g, %g]", k, g->x1,
                        g->x0, g->x0 + 100);
  if (bad(g->d_out0, 0, 10))
    return fz_error_set(err, FZ_EINPUT, "segment[%d].d_out0 = %g m: must be within (0, 10]", k,
                        g->d_out0);
  if (bad(g->d_out1, 0, 10))
    return fz_error_set(err, FZ_EINPUT, "segment[%d].d_out1 = %g m: must be within (0, 10]", k,
                        g->d_out1);
  if (!isfinite(g->t_wall) || g->t_wall < 0)
    return fz_error_set(err, FZ_EINPUT,
                        "segment[%d].t_wall = %g m: must be >= 0 (0 = give d_in0 and d_in1)", k,
                        g->t_wall);
  if (g->t_wall > 0) {
    const double dmin = fmin(g->d_out0, g->d_out1);
    if (2 * g->t_wall > dmin)
      return fz_error_set(err, FZ_EINPUT,
                          "segment[%d].t_wall = %g m: must be within (0, %g] (half the smaller "
                          "outer diameter)",
                          k, g->t_wall, 0.5 * dmin);
  } else {
    if (!isfinite(g->d_in0) || g->d_in0 < 0 || g->d_in0 >= g->d_out0)
      return fz_error_set(err, FZ_EINPUT,
                          "segment[%d].d_in0 = %g m: must be within [0, d_out0 = %g) m", k,
                          g->d_in0, g->d_out0);
    if (!isfinite(g->d_in1) || g->d_in1 < 0 || g->d_in1 >= g->d_out1)
      return fz_error_set(err, FZ_EINPUT,
                          "segment[%d].d_in1 = %g m: must be within [0, d_out1 = %g) m", k,
                          g->d_in1, g->d_out1);
  }
  if (bad(g->rho_casing, 0, 25000))
    return fz_error_set(err, FZ_EINPUT,
                        "segment[%d].rho_casing = %g kg/m^3: must be within (0, 25000]", k,
                        g->rho_casing);
  double ri0, ri1;
  inner_radii(g, &ri0, &ri1);
  switch (g->fill) {
  case FZ_FILL_VOLUME:
    if (!(ri0 + ri1 > 0))
      return fz_error_set(err, FZ_EINPUT,
                          "segment[%d].fill = volume: the inner volume is 0 (solid segment); "
                          "give fill = mass or none",
                          k);
    break;
  case FZ_FILL_MASS:
    if (bad(g->fill_mass, 0, 1e5))
      return fz_error_set(err, FZ_EINPUT,
                          "segment[%d].fill_mass = %g kg: must be within (0, 100000]", k,
                          g->fill_mass);
    break;
  case FZ_FILL_NONE:
    break;
  default:
    return fz_error_set(err, FZ_EINPUT,
                        "segment[%d].fill = %d: must be volume (0), mass (1) or none (2)", k,
                        (int)g->fill);
  }
  if (!isfinite(g->mott_mu) || g->mott_mu < 0 || g->mott_mu > 100)
    return fz_error_set(err, FZ_EINPUT,
                        "segment[%d].mott_mu = %g kg: must be within [0, 100] (0 = from B)", k,
                        g->mott_mu);
  if (!isfinite(g->mott_b) || g->mott_b < 0 || g->mott_b > 100)
    return fz_error_set(err, FZ_EINPUT,
                        "segment[%d].mott_b = %g kg^1/2 m^-7/6: must be within [0, 100] "
                        "(0 = the explosive's)",
                        k, g->mott_b);
  if (g->mass_bins < 0 || g->mass_bins > 10000)
    return fz_error_set(err, FZ_EINPUT, "segment[%d].mass_bins = %d: must be within [0, 10000]", k,
                        g->mass_bins);
  if (g->mass_bins > 0) {
    if (!g->mass_edges || !g->mass_counts)
      return fz_error_set(err, FZ_EINPUT, "segment[%d]: mass table with %d bins but no arrays", k,
                          g->mass_bins);
    double total = 0;
    for (int i = 0; i <= g->mass_bins; i++)
      if (!isfinite(g->mass_edges[i]) || g->mass_edges[i] <= 0 ||
          (i > 0 && g->mass_edges[i] <= g->mass_edges[i - 1]))
        return fz_error_set(err, FZ_EINPUT,
                            "segment[%d].mass_edges[%d] = %g kg: edges must be > 0 and strictly "
                            "increasing",
                            k, i, g->mass_edges[i]);
    for (int i = 0; i < g->mass_bins; i++) {
      if (!isfinite(g->mass_counts[i]) || g->mass_counts[i] < 0)
        return fz_error_set(err, FZ_EINPUT, "segment[%d].mass_counts[%d] = %g: must be >= 0", k, i,
                            g->mass_counts[i]);
      total += g->mass_counts[i];
    }
    if (!(total > 0))
      return fz_error_set(
          err, FZ_EINPUT,
          "segment[%d].mass_counts: every bin of the mass table counts 0 fragments: "
          "nothing to sample (for an inert segment set fill = "
          "\"none\" instead)",
          k);
  } else if (g->fill != FZ_FILL_NONE && g->mott_mu <= 0) {
    const double B = g->mott_b > 0 ? g->mott_b : m->explosive.mott_b;
    if (!(B > 0))
      return fz_error_set(err, FZ_EINPUT,
                          "segment[%d]: no Mott parameter: set mott_mu or mott_b (explosive %s "
                          "has no tabulated B) or give a mass table",
                          k, m->explosive.name);
    if (!(ri0 + ri1 > 0))
      return fz_error_set(err, FZ_EINPUT,
                          "segment[%d]: Mott mu from B needs an inner diameter > 0; set mott_mu",
                          k);
  }
  return FZ_OK;
}

fz_status fz_munition_check(const fz_munition *m, fz_error *err) {
  for (int i = 0; i < 3; i++)
    if (!isfinite(m->burst[i]) || fabs(m->burst[i]) > 1e6)
      return fz_error_set(err, FZ_EINPUT, "munition.burst[%d] = %g m: must be within [-1e6, 1e6]",
                          i, m->burst[i]);
  if (!isfinite(m->elevation) || fabs(m->elevation) > 0.5 * M_PI + 1e-12)
    return fz_error_set(err, FZ_EINPUT, "munition.elevation = %g rad: must be within [-pi/2, pi/2]",
                        m->elevation);
  if (!isfinite(m->azimuth) || fabs(m->azimuth) > 4 * M_PI)
    return fz_error_set(err, FZ_EINPUT, "munition.azimuth = %g rad: must be within [-4 pi, 4 pi]",
                        m->azimuth);
  for (int i = 0; i < 3; i++)
    if (!isfinite(m->velocity[i]) || fabs(m->velocity[i]) > 5000)
      return fz_error_set(err, FZ_EINPUT,
                          "munition.velocity[%d] = %g m/s: must be within [-5000, 5000]", i,
                          m->velocity[i]);
  if (m->initiation != FZ_INIT_NOSE && m->initiation != FZ_INIT_BASE)
    return fz_error_set(err, FZ_EINPUT, "munition.initiation = %d: must be nose (0) or base (1)",
                        (int)m->initiation);
  fz_status st = fz_explosive_check(&m->explosive, err);
  if (st)
    return st;
  if (m->n_segments < 1 || m->n_segments > FZ_MAX_SEGMENTS || !m->segments)
    return fz_error_set(err, FZ_EINPUT, "munition.segments: %d given, must be 1 to %d",
                        m->n_segments, FZ_MAX_SEGMENTS);
  for (int k = 0; k < m->n_segments; k++)
    if ((st = segment_check(m, k, err)))
      return st;
  return FZ_OK;
}

fz_status fz_segment_info_compute(const fz_munition *m, int k, const fz_frag_opts *o,
                                  fz_segment_info *out, fz_error *err) {
  fz_status st = fz_munition_check(m, err);
  if (st)
    return st;
  if ((st = fz_frag_opts_check(o, err)))
    return st;
  if (k < 0 || k >= m->n_segments)
    return fz_error_set(err, FZ_EINPUT, "segment index %d: must be within [0, %d]", k,
                        m->n_segments - 1);
  const fz_segment *g = &m->segments[k];
  memset(out, 0, sizeof *out);
  out->x0 = g->x0;
  out->x1 = g->x1;
  out->length = g->x1 - g->x0;
  out->r_out0 = 0.5 * g->d_out0;
  out->r_out1 = 0.5 * g->d_out1;
  inner_radii(g, &out->r_in0, &out->r_in1);
  out->cone = atan2(out->r_out1 - out->r_out0, out->length);
  const double v_in = frustum_volume(out->length, out->r_in0, out->r_in1);
  out->casing_mass = g->rho_casing * (frustum_volume(out->length, out->r_out0, out->r_out1) - v_in);
  out->charge_mass = g->fill == FZ_FILL_MASS     ? g->fill_mass
                     : g->fill == FZ_FILL_VOLUME ? m->explosive.density * v_in
                                                 : 0.0;
  out->inert = !(out->charge_mass > 0);
  out->charge_to_casing = out->charge_mass / out->casing_mass;
  /* Gurney cylinder with M/C = casing / charge; written with the masses so that inert gives
   * exactly 0 (docs/model.md sec. 7). */
  out->v0 = out->inert ? 0.0
                       : m->explosive.gurney *
                             sqrt(out->charge_mass / (out->casing_mass + 0.5 * out->charge_mass));
  out->taylor = fz_taylor_angle(out->v0, m->explosive.detonation);
  if (!isfinite(out->taylor))
    return fz_error_set(err, FZ_EINPUT,
                        "segment[%d]: Gurney speed %g m/s exceeds twice the detonation velocity "
                        "%g m/s (no Taylor angle): check explosive.gurney and detonation",
                        k, out->v0, m->explosive.detonation);
  out->t_mott = 0.5 * ((out->r_out0 - out->r_in0) + (out->r_out1 - out->r_in1));
  out->d_mott = out->r_in0 + out->r_in1;
  if (g->mass_bins > 0) {
    out->mu = 0.0;
    out->n0 = fz_mass_table_count(g->mass_edges, g->mass_counts, g->mass_bins, 0, INFINITY);
    out->count =
        fz_mass_table_count(g->mass_edges, g->mass_counts, g->mass_bins, o->m_min, o->m_max);
  } else {
    if (g->mott_mu > 0)
      out->mu = g->mott_mu;
    else if (out->d_mott > 0) {
      const double B = g->mott_b > 0 ? g->mott_b : m->explosive.mott_b;
      out->mu = B > 0 ? fz_mott_mu(B, out->t_mott, out->d_mott) : 0.0;
    }
    out->n0 = out->mu > 0 ? out->casing_mass / (2.0 * out->mu) : 0.0;
    out->count = fz_mott_count(out->n0, out->mu, o->m_min, o->m_max);
  }
  if (out->inert)
    out->count = 0.0; /* an unfilled segment is not driven by its own charge: no fragments */
  if (out->count <= 0 && !out->inert)
    return fz_error_set(err, FZ_EINPUT,
                        "segment[%d]: no fragments between m_min = %g kg and m_max = %g kg "
                        "(mass table or Mott mu = %g kg): widen the mass range",
                        k, o->m_min, o->m_max, out->mu);
  return FZ_OK;
}

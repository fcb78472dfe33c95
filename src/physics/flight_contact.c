/*
 * flight_contact.c -- a ground contact inside a flight (docs/model.md sec. 9,
 * docs/ground-and-criteria.md sec. 1): the root of the ground found by CVODE is handed to the
 * contact law (fz_ground_contact, ground.c) with the body it meets, and the flight either ends on
 * the ground or, after a ricochet, goes on from the exit state with CVODE restarted there.
 */
#include "flight_internal.h"

#include <math.h>
#include <stdio.h> /* snprintf only: no I/O */
#include <string.h>

/* After a ricochet: the integration restarts at (t, y), the exit state (fz_flight_restart), and the
 * step's bookkeeping starts there: the ring bracket from the exit position, and output samples
 * from the first after t (CVODE's interpolant does not cover the contact). */
static int reinit_at(fz_flight *f, double t, const double *y) {
  fz_solver *s = f->s;
  memcpy(NV_DATA_S(s->y), y, NEQ * sizeof(double));
  const int flag = fz_flight_restart(f, t);
  f->tlast = t;
  memcpy(f->ylast, y, sizeof f->ylast);
  const double dx = y[IR] - s->x0, dy = y[IR + 1] - s->y0;
  f->g_ring_a = dx * dx + dy * dy;
  if (f->o->dt_out > 0.0)
    while ((double)f->next_k * f->o->dt_out <= t)
      f->next_k++;
  return flag;
}

static int ground_contact(fz_flight *f, double *t, double *y, fz_status *st);

/* The body the contact law meets (docs/ground-and-criteria.md sec. 1.1): the ellipsoid at its
 * attitude while the flight integrates the attitude. Once the attitude is held (after the
 * tumbling switch, or with the point-mass model) it says nothing about the attitude the fragment
 * meets the ground with, and contacts at one frozen attitude would repeat (a fragment held face
 * down skipping again and again); the contact is then that of the sphere with the fragment's
 * mass and mean presented area S/4, the area of the tumble average and of TP-12's point mass
 * (cubes behave as spheres in Knock et al.'s debris bounces). The sphere starts on the surface;
 * the fragment keeps its held attitude and leaves with its lowest point where the sphere's is. */
static fz_status contact_of(fz_flight *f, const double *y, double g0, double zg, fz_contact *c) {
  const fz_body *b = f->p->body;
  const fz_ground *g = &f->o->ground;
  if (!f->s->tumbling && fz_aero_uses_attitude(f->p->aero))
    return fz_ground_contact(g, b, g0, zg, y, c, f->err);
  fz_body sph;
  const double r = sqrt(b->S / (4.0 * pi));
  fz_status st = fz_body_init(&sph, r, r, r, b->mass, 0.0, NULL, f->err);
  if (st != FZ_OK)
    return st;
  double ys[NEQ];
  memcpy(ys, y, sizeof ys);
  ys[IR + 2] = zg + r;
  st = fz_ground_contact(g, &sph, g0, zg, ys, c, f->err);
  c->y[IR + 2] += fz_ground_support(b, y + IQ) - r;
  for (int i = 0; i < 4; i++)
    c->y[IQ + i] = y[IQ + i];
  return st;
}

/* The rotation Q (rows of a row-major 3 x 3) taking the unit normal n to +z about the axis
 * n x e_z (the smallest rotation that does: Rodrigues' formula for two unit vectors,
 * Q = I + [v]x + [v]x^2 / (1 + n_z) with v = n x e_z), and its quaternion qQ (R(qQ) = Q). */
static void surface_frame(const double n[3], double Q[9], double qQ[4]) {
  const double k = 1.0 / (1.0 + n[2]);
  const double M[9] = {1.0 - n[0] * n[0] * k,
                       -n[0] * n[1] * k,
                       -n[0],
                       -n[0] * n[1] * k,
                       1.0 - n[1] * n[1] * k,
                       -n[1],
                       n[0],
                       n[1],
                       n[2]};
  memcpy(Q, M, sizeof M);
  /* angle theta with cos theta = n_z about (n_y, -n_x, 0) / sin theta */
  const double s = hypot(n[0], n[1]), sh = sqrt(0.5 * (1.0 - n[2]));
  qQ[0] = sqrt(0.5 * (1.0 + n[2]));
  qQ[1] = n[1] / s * sh;
  qQ[2] = -n[0] / s * sh;
  qQ[3] = 0.0;
}

/* The state y (Earth frame) in the surface frame of (Q, qQ) about the point p0, or back
 * (inverse = 1): position and velocity rotated, the attitude composed with the rotation; the
 * body rates and the rotation angle are frame-free. */
static void to_surface(const double Q[9], const double qQ[4], const double p0[3], const double *y,
                       double *out, int inverse) {
  double d[3];
  memcpy(out, y, NEQ * sizeof(double));
  if (!inverse) {
    for (int i = 0; i < 3; i++)
      d[i] = y[IR + i] - p0[i];
    fz_m3_mul(Q, d, out + IR);
    fz_m3_mul(Q, y + IV, out + IV);
    fz_q_mul(qQ, y + IQ, out + IQ);
    return;
  }
  fz_m3_tmul(Q, y + IR, d);
  for (int i = 0; i < 3; i++)
    out[IR + i] = p0[i] + d[i];
  fz_m3_tmul(Q, y + IV, out + IV);
  const double qc[4] = {qQ[0], -qQ[1], -qQ[2], -qQ[3]};
  fz_q_mul(qc, y + IQ, out + IQ);
}

/* The exit state lifted vertically until its gap is not negative: x, y and the attitude stay,
 * and with them the surface's height and normal and the body's extent along it, so the gap
 * grows with z alone (the last ulps by nextafter). An exit on the surface or above it does not
 * move, as on level ground. */
static void onto_surface(const fz_flight *f, double *y) {
  const double gap = fz_flight_gap(f, y);
  if (!(gap < 0.0))
    return;
  double n[3];
  (void)fz_terrain_height(f->o->terrain, f->o->z_ground, y[IR], y[IR + 1], n);
  y[IR + 2] -= gap / n[2];
  for (int k = 0; k < 64 && fz_flight_gap(f, y) < 0.0; k++)
    y[IR + 2] = nextafter(y[IR + 2], INFINITY);
}

/* The frame of the surface with upward normal n: surface_frame, or the Earth frame where the
 * surface is level (there the rotation's axis is undefined). */
static void frame_of(const double n[3], double Q[9], double qQ[4]) {
  if (n[0] == 0.0 && n[1] == 0.0) {
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(Q, I, sizeof I);
    qQ[0] = 1.0;
    qQ[1] = qQ[2] = qQ[3] = 0.0;
    return;
  }
  surface_frame(n, Q, qQ);
}

/* The exit state y of a ricochet that met the ground where its normal was n0 carried onto the
 * surface where it leaves (docs/model.md sec. 9.1). The contact is resolved on the tangent plane
 * at its point (contact_on_surface) and the body slides along that plane while it lasts, up to
 * metres at a grazing incidence. Where the terrain curves up (a concave slope, the foot of a
 * hill, a cell's edge of a DEM) the surface where it leaves is above that plane, by a fraction
 * of a millimetre on the hill of docs/gis.md sec. 3.1, and tilted from it by more than the
 * grazing exit angle. An exit state under the surface, or moving into it, starts CVODE's root
 * function negative (or at zero and falling), where it never sees the gap fall through zero
 * (direction -1): the fragment fell under the terrain and on until t_max. The surface is taken
 * to turn with the body over the slide: the velocity and the attitude are turned from the
 * entry's surface frame to the exit's (their angles to the surface kept, the body rates are
 * frame-free), and the body is lifted onto the surface there. Where the normal is the entry's
 * (level ground, one plane) nothing turns. */
static void follow_surface(const fz_flight *f, const double n0[3], double *y) {
  double n1[3];
  (void)fz_terrain_height(f->o->terrain, f->o->z_ground, y[IR], y[IR + 1], n1);
  if (!(n1[0] == n0[0] && n1[1] == n0[1] && n1[2] == n0[2])) {
    double Q0[9], q0[4], Q1[9], q1[4], vs[3], qs[4];
    frame_of(n0, Q0, q0);
    frame_of(n1, Q1, q1);
    fz_m3_mul(Q0, y + IV, vs);
    fz_m3_tmul(Q1, vs, y + IV);
    fz_q_mul(q0, y + IQ, qs);
    const double c1[4] = {q1[0], -q1[1], -q1[2], -q1[3]};
    fz_q_mul(c1, qs, y + IQ);
  }
  onto_surface(f, y);
}

/* The contact at y on the ground's surface (docs/model.md sec. 9.1). Where it is level (the
 * plane z = z_ground, or a level stretch of terrain) the contact law as it is. On a slope the
 * contact law's plane is the tangent plane at the point below the centre: the state is
 * rotated into the frame whose z is the surface normal, with the origin on that point, met by
 * the law's plane z = 0 there, and rotated back. The law's gravity is the normal component
 * g0 n_z; the tangential one, g0 sin(slope), is neglected over the contact (milliseconds). */
static fz_status contact_on_surface(fz_flight *f, const double *y, fz_contact *c) {
  double n[3];
  const double zg = fz_terrain_height(f->o->terrain, f->o->z_ground, y[IR], y[IR + 1], n);
  if (n[0] == 0.0 && n[1] == 0.0)
    return contact_of(f, y, f->o->g0, zg, c);
  double Q[9], qQ[4], ys[NEQ];
  const double p0[3] = {y[IR], y[IR + 1], zg};
  surface_frame(n, Q, qQ);
  to_surface(Q, qQ, p0, y, ys, 0);
  fz_status st = contact_of(f, ys, f->o->g0 * n[2], 0.0, c);
  if (st == FZ_OK) {
    memcpy(ys, c->y, sizeof ys);
    to_surface(Q, qQ, p0, ys, c->y, 1);
  }
  return st;
}

/* A ground contact at (*t, y) inside fz_fly's loop: either the fragment stays (the flight ends
 * on the ground at its rest state) or it ricocheted and the integration goes on from the exit
 * state (*t is then the exit time). FZ_OK, or the failure (recorded in the result). */
fz_status fz_flight_contact_event(fz_flight *f, double *t, double *y, int *done) {
  fz_status st = FZ_OK;
  const int stays = ground_contact(f, t, y, &st);
  if (stays < 0) {
    fz_flight_finish(f, f->tlast, f->ylast);
    f->res->end = FZ_END_FAILED;
    snprintf(f->res->reason, sizeof f->res->reason, "ground contact at t = %.9g s failed", *t);
    return st;
  }
  if (stays) {
    f->tlast = *t;
    memcpy(f->ylast, y, sizeof f->ylast);
    f->res->end = FZ_END_GROUND;
    *done = 1;
  } else if (*t >= f->o->t_max) {
    f->res->end = FZ_END_TMAX;
    *done = 1;
  }
  return FZ_OK;
}

/* The ground root was found at (t, y): the contact law decides (fz_ground_contact). Returns 1
 * when the fragment stays down (y and *t then hold its rest state), 0 when it ricocheted and
 * the integration was restarted after the contact, -1 on a failure (err set). */
static int ground_contact(fz_flight *f, double *t, double *y, fz_status *st) {
  fz_flight_result *res = f->res;
  const fz_body *b = f->p->body;
  const double speed_in = fz_v3_norm(y + IV);
  if (res->contacts++ == 0) {
    res->first_t = *t;
    res->first_x = y[IR];
    res->first_y = y[IR + 1];
    res->first_ke = 0.5 * b->mass * speed_in * speed_in;
  }
  res->impact_angle = atan2(-y[IV + 2], hypot(y[IV], y[IV + 1]));
  res->arrival_ke = 0.5 * b->mass * speed_in * speed_in;
  const fz_ground *g = &f->o->ground;
  if (res->ricochets >= g->max_ricochets) {
    res->rest = FZ_REST_LIMIT;
    return 1;
  }
  double n0[3];
  (void)fz_terrain_height(f->o->terrain, f->o->z_ground, y[IR], y[IR + 1], n0);
  fz_contact c;
  *st = contact_on_surface(f, y, &c);
  if (*st != FZ_OK)
    return -1;
  if (c.end != FZ_CONTACT_RICOCHET) {
    res->rest = c.end == FZ_CONTACT_PENETRATED ? FZ_REST_PENETRATED : FZ_REST_STOPPED;
    *t += c.duration;
    memcpy(y, c.y, NEQ * sizeof(double));
    return 1;
  }
  fz_bounce *bo = &res->bounces[res->ricochets++];
  bo->t = *t;
  bo->x = y[IR];
  bo->y = y[IR + 1];
  bo->speed_in = speed_in;
  bo->speed_out = fz_v3_norm(c.y + IV);
  bo->angle_in = res->impact_angle;
  bo->angle_out = atan2(c.y[IV + 2], hypot(c.y[IV], c.y[IV + 1]));
  bo->omega_in = fz_v3_norm(y + IW);
  bo->omega_out = fz_v3_norm(c.y + IW);
  bo->duration = c.duration;
  *t += c.duration;
  memcpy(y, c.y, NEQ * sizeof(double));
  follow_surface(f, n0, y);
  if (reinit_at(f, *t, y) != CV_SUCCESS) {
    *st = fz_error_set(f->err, FZ_ESOLVER, "CVodeReInit failed after a ricochet at t = %.9g s", *t);
    return -1;
  }
  return 0;
}

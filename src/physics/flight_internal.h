/*
 * flight_internal.h -- what the three files of the 6DOF flight (docs/model.md sec. 5 and 6) share
 * (internal): the state's layout, the solver (struct fz_solver) and one flight's bookkeeping.
 *   flight.c          options, the right-hand side, the CVODE callbacks, the solver's lifecycle,
 *                     the tumbling switch, input checks and fz_fly's loop;
 *   flight_observe.c  what is read off CVODE's interpolant inside a step: output samples, apex
 *                     and minimum speed, ring crossings, and the result's fields at the end;
 *   flight_contact.c  a ground contact inside a flight: the body the contact law meets and the
 *                     restart after a ricochet (docs/ground-and-criteria.md sec. 1).
 */
#ifndef FZ_FLIGHT_INTERNAL_H
#define FZ_FLIGHT_INTERNAL_H

#include "fragzone.h"
#include "vec.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>

#include <math.h>

#define NEQ 14
#define IR 0  /* position */
#define IV 3  /* velocity */
#define IQ 6  /* quaternion */
#define IW 10 /* body angular velocity */
#define IA 13 /* accumulated rotation angle */

static const double two_pi = 6.283185307179586476925287;
static const double pi = 3.141592653589793238462643;

struct fz_solver {
  SUNContext ctx;
  void *cv;
  N_Vector y;    /* state, also CVODE's output vector */
  N_Vector atol; /* per-component absolute tolerances */
  N_Vector dky;  /* scratch for CVodeGetDky */
  N_Vector dky1; /* scratch for first derivatives */
  SUNNonlinearSolver nls;
  int initialised; /* CVodeInit done (later flights use CVodeReInit) */
  /* The flight being flown (valid during fz_fly only). */
  const fz_flight_problem *p;
  const fz_flight_opts *o;
  double x0, y0;              /* centre of the rings (the start point unless ring_origin_set) */
  double xs, ys;              /* start point, for the range */
  double ring2[FZ_MAX_RINGS]; /* squared ring radii, ascending */
  int ring_of[FZ_MAX_RINGS];  /* ring2[j] is the square of o->rings[ring_of[j]] */
  int rootdir[1];             /* ground: -1 */
  int contact_root;           /* the root is the body's lowest point, not its centre (a ground
                                 with ricochet; see cv_roots in flight.c) */
  char cvmsg[320];            /* last CVODE error message (routed, never printed) */
  /* The tumbling switch (docs/model.md sec. 4.10), per flight. */
  double tumble_angle;           /* the model's switch angle [rad]; 0 = never */
  int tumbling;                  /* 1 once the flight has switched to the tumble average */
  double swept;                  /* angle swept so far by the body-frame flow direction [rad] */
  double u_last[3];              /* that direction at the end of the last step */
  long steps_before, rhs_before; /* CVODE's counts before its restarts (switch, ricochets) */
};

/* One flight being flown: fz_fly's loop and what it reads off each step. */
typedef struct {
  fz_solver *s;
  const fz_flight_problem *p;
  const fz_flight_opts *o;
  fz_sample_fn sample;
  void *user;
  fz_flight_result *res;
  fz_error *err;
  long next_k;       /* index of the next output sample time k * dt_out */
  double t_sampled;  /* time of the last emitted sample (-1: none) */
  int have_abg;      /* previous absolute angles known (for unwrapping) */
  double abg[3];     /* previous (alpha, beta, gamma), continuous */
  int have_g;        /* g_vmin is known */
  double g_vmin;     /* v . dv/dt at tlast (minimum-speed bracketing) */
  double g_ring_a;   /* d^2 at tlast, d the horizontal distance from the ring centre */
  double tlast;      /* end of the last processed segment */
  double ylast[NEQ]; /* state there */
} fz_flight;

/* Unit quaternion and rotation matrix of the (unnormalised) state quaternion: q is
 * re-normalised wherever it is used (docs/model.md sec. 1). */
static inline void attitude(const double *q, double qu[4], double R[9]) {
  const double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; i++)
    qu[i] = q[i] / n;
  fz_quat_to_matrix(qu, R);
}

/* Air-relative velocity in the body frame, V_B = R^T (v - wind(h)) (docs/model.md sec. 3). */
static inline void relative_velocity(const fz_atmosphere *atm, double h, const double v[3],
                                     const double R[9], double vrel_e[3], double VB[3]) {
  double wind[3];
  fz_atmosphere_wind(atm, h, wind);
  for (int i = 0; i < 3; i++)
    vrel_e[i] = v[i] - wind[i];
  fz_m3_tmul(R, vrel_e, VB);
}

/* flight.c: restart the integration at t from the state in s->y (CVodeReInit) after an event that
 * changes the right-hand side or the state; CVODE's flag. */
int fz_flight_restart(fz_flight *f, double t);

/* flight_observe.c */
/* The squared ring radii in ascending order (s->ring2, s->ring_of). */
void fz_flight_sort_rings(fz_solver *s, const fz_flight_opts *o);
/* Fill a sample from state y at time t and pass it to the sample callback (its return value). */
int fz_flight_emit_sample(fz_flight *f, double t, const double *y);
/* Apex and minimum speed over the segment (ta, tb] of the last step, which ends at yb. */
int fz_flight_scan_extrema(fz_flight *f, double ta, double tb, const double *yb);
/* First outward crossings of the ring radii in (ta, tb]. */
int fz_flight_scan_rings(fz_flight *f, double ta, double tb, const double *yb);
/* Output samples at k * dt_out in (ta, tb]; *aborted = 1 when the callback stopped the flight. */
int fz_flight_emit_samples(fz_flight *f, double tb, int *aborted);
/* Result fields that follow from the end state (t, y). */
void fz_flight_finish(fz_flight *f, double t, const double *y);

/* flight.c: the gap between the body and the ground at state y, CVODE's root function of the
 * ground; negative where the body is in the ground. */
double fz_flight_gap(const fz_flight *f, const double *y);

/* flight_contact.c: a ground contact at (*t, y) inside fz_fly's loop: the fragment stays (*done
 * = 1) or the integration goes on from the exit state; FZ_OK or the failure. */
fz_status fz_flight_contact_event(fz_flight *f, double *t, double *y, int *done);

#endif

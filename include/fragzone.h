/*
 * fragzone.h -- the public API of libfragzone, read as its manual.
 *
 * fragzone flies explosion fragments in six degrees of freedom: each fragment
 * is a tri-axial ellipsoid (semi-axes a >= b >= c not required, any order is
 * accepted) whose aerodynamic force and moment come from integrating a
 * pressure law over its surface (docs/model.md, the source
 * paper's eq. numbers in comments).
 *
 * Conventions used throughout:
 *   - SI units (m, kg, s, rad, N, J) unless a name carries a unit suffix.
 *   - Earth frame E: x, y horizontal, z up, origin on the ground below the
 *     burst point. Body frame B: axes along the semi-axes a, b, c.
 *   - Quaternions are scalar first, q = (q0, q1, q2, q3), and rotate body
 *     vectors into the Earth frame: u_E = R(q) u_B.
 *   - Functions that can fail return an fz_status and fill an fz_error whose
 *     message says what was wrong; they never print and never exit.
 *   - Nothing in this library uses global state: every function is safe to
 *     call from any thread as long as each thread owns the objects it writes
 *     (an fz_solver is per thread; fz_aero and fz_body are read-only after
 *     creation and can be shared).
 */
#ifndef FRAGZONE_H
#define FRAGZONE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FZ_VERSION "0.1.0"

/* ------------------------------------------------------------------ */
/* Status and errors                                                   */
/* ------------------------------------------------------------------ */

/** Result codes. FZ_EINPUT maps to exit status 2, the others to 1. */
typedef enum {
  FZ_OK = 0,
  FZ_EINPUT = 2,   /**< a bad argument or setting (the message names it) */
  FZ_ESOLVER = 3,  /**< the ODE solver failed (the message gives CVODE's reason) */
  FZ_ENOMEM = 4,   /**< out of memory */
  FZ_EIO = 5,      /**< a file could not be read or written (program layer) */
  FZ_EINTERNAL = 6 /**< a broken invariant: a bug */
} fz_status;

/** A message buffer filled by failing calls. */
typedef struct {
  char msg[512];
} fz_error;

/** Fill err with a printf-style message and return code (helper, never NULL-safe-less). */
fz_status fz_error_set(fz_error *err, fz_status code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/** Text quoted from a user or a file, made safe to print: each control character other than a
 *  newline or a tab (an escape sequence retitles or clears a terminal) becomes '?'. Returns s
 *  (NULL stays NULL). fz_error_set applies it to every message. */
char *fz_printable(char *s);

/* ------------------------------------------------------------------ */
/* Atmosphere and wind (docs/model.md sec. 3)                         */
/* ------------------------------------------------------------------ */

typedef enum {
  FZ_ATM_US1976 = 0,  /**< US Standard Atmosphere 1976, 0 to 20 km geometric altitude */
  FZ_ATM_CONSTANT = 1 /**< constant density and speed of sound (rho = 0: vacuum) */
} fz_atm_model;

typedef enum {
  FZ_WIND_NONE = 0,
  FZ_WIND_CONSTANT = 1, /**< w = speed at every height */
  FZ_WIND_POWER = 2     /**< w = speed (max(z, z0) / z_ref)^alpha */
} fz_wind_model;

typedef struct {
  fz_atm_model model;   /**< Default FZ_ATM_US1976. */
  double site_altitude; /**< Altitude of the ground z = 0 above sea level [m]. Default 0. */
  double dT;            /**< Temperature offset added to the standard profile [K]. Default 0. */
  double rho;           /**< FZ_ATM_CONSTANT: density [kg/m^3]. Default 1.225. 0 = vacuum. */
  double sound;         /**< FZ_ATM_CONSTANT: speed of sound [m/s]. Default 340.294. */
  fz_wind_model wind;   /**< Default FZ_WIND_NONE. */
  double wind_speed;    /**< Reference wind speed [m/s]. Default 0. */
  double wind_to_deg;   /**< Direction the wind blows TOWARD, from +x toward +y [deg]. Default 0. */
  double wind_z_ref;    /**< Power law: reference height [m]. Default 10. */
  double wind_alpha;    /**< Power law: exponent. Default 0.14 (open terrain). */
  double wind_z0; /**< Power law: height below which the wind is held constant [m]. Default 1. */
} fz_atmosphere;

/** Local air state. */
typedef struct {
  double T;   /**< temperature [K] */
  double p;   /**< pressure [Pa] */
  double rho; /**< density [kg/m^3] */
  double a;   /**< speed of sound [m/s] = sqrt(1.4 R T), R = 287.05287 J/(kg K) */
} fz_air;

/** Fill atm with the defaults documented above. */
void fz_atmosphere_default(fz_atmosphere *atm);
/** Check ranges (altitude within the 1976 tables, non-negative density, ...). */
fz_status fz_atmosphere_check(const fz_atmosphere *atm, fz_error *err);
/**
 * Air at height z above the ground [m]. US 1976 is evaluated at geometric
 * altitude site_altitude + z (converted to geopotential altitude, r0 = 6356766 m),
 * clamped to [-5 km, 20 km] (the model's documented range is checked by
 * fz_atmosphere_check for the site; the flight may briefly leave it).
 */
fz_air fz_atmosphere_air(const fz_atmosphere *atm, double z);
/** Standard US 1976 air at geometric altitude h [m] with temperature offset dT [K]. */
fz_air fz_us1976(double h, double dT);
/** Horizontal wind vector at height z [m] (Earth frame, w[2] = 0). */
void fz_atmosphere_wind(const fz_atmosphere *atm, double z, double w[3]);

/* ------------------------------------------------------------------ */
/* The ellipsoid body (docs/model.md sec. 2, paper eq. 27, 48-49)     */
/* ------------------------------------------------------------------ */

typedef struct {
  double a, b, c; /**< semi-axes along body xi, eta, zeta [m] */
  double mass;    /**< [kg] */
  double I[3];    /**< principal moments of inertia about xi, eta, zeta [kg m^2] */
  double volume;  /**< (4/3) pi a b c [m^3] */
  double S;       /**< surface area [m^2] (Carlson elliptic integrals) */
} fz_body;

/**
 * Initialise a body. mass > 0 gives the mass; otherwise density > 0 gives it
 * (m = density (4/3) pi a b c, eq. 49). inertia, if not NULL, overrides the
 * uniform-ellipsoid inertia (m/5) diag(b^2+c^2, a^2+c^2, a^2+b^2) (eq. 27);
 * its entries must be positive and satisfy the triangle inequalities.
 */
fz_status fz_body_init(fz_body *body, double a, double b, double c, double mass, double density,
                       const double *inertia, fz_error *err);
/** Exact projected area normal to direction u (body frame, any length > 0) [m^2]. */
double fz_body_projected_area(const fz_body *body, const double u[3]);
/** Surface area of the ellipsoid with semi-axes a, b, c [m^2]. */
double fz_ellipsoid_surface_area(double a, double b, double c);
/** Carlson's symmetric elliptic integral R_F(x, y, z). */
double fz_carlson_rf(double x, double y, double z);
/** Carlson's symmetric elliptic integral R_D(x, y, z). */
double fz_carlson_rd(double x, double y, double z);

/* ------------------------------------------------------------------ */
/* Aerodynamics (docs/model.md sec. 4)                                */
/* ------------------------------------------------------------------ */

typedef enum {
  FZ_AERO_NEWTONIAN = 0,  /**< K = 1, Cpb = 0, Cf = 0: modified Newtonian flow (the paper) */
  FZ_AERO_FRAGMENT = 1,   /**< K(M) = 2 Cd_ref(M) / Cpmax(M) from tumbling-fragment drag data */
  FZ_AERO_POINT_MASS = 2, /**< 3DOF drag -(1/2) rho Cd A |V| V, no moment (DDESB TP-12) */
  FZ_AERO_CUSTOM = 3      /**< surface integral with the explicit K, cpb, cf below */
} fz_aero_preset;

#define FZ_TABLE_MAX 64

/** A table y(M), interpolated linearly in M, constant outside its range. */
typedef struct {
  int n;                     /**< number of points (0 = no table) */
  double mach[FZ_TABLE_MAX]; /**< strictly increasing Mach numbers */
  double cd[FZ_TABLE_MAX];   /**< drag coefficients */
} fz_cd_table;

typedef struct {
  fz_aero_preset preset; /**< Default FZ_AERO_FRAGMENT. */
  /** Surface-integral coefficients. K multiplies Cpmax on the windward side:
   *  K > 0 a constant; K <= 0 means "from the Cd table": K(M) = 2 (Cd(M) + cpb - (3 pi/8) cf)
   *  / Cpmax(M), which makes the drag averaged over uniformly distributed attitudes, on the mean
   *  presented area S/4, equal to the table (fz_aero_tumble_cd, docs/model.md sec. 4). */
  double K;
  double cpb; /**< base pressure coefficient on the leeward side (<= 0). Default 0. */
  /** Skin friction coefficient on the windward side (>= 0). Default 0; FRAGMENT 0.004. */
  double cf;
  /** Share of the surface's own rotational velocity in the local velocity of the pressure law,
   *  V_p = V + damping omega x x, in [0, 1]: 1 = the local-velocity Newtonian law of the source
   *  paper (NEWTONIAN, CUSTOM), 0 = the freestream velocity only (FRAGMENT), which removes the
   *  Newtonian pitch damping (docs/model.md sec. 4). */
  double damping;
  /** Tumbling switch [deg]: once the air-relative flow direction seen in the body frame has swept
   *  this total angle, fz_fly continues with the tumble average of the pressure law
   *  (fz_aero_eval_tumbling) and holds the attitude and body rates. 0 = never (NEWTONIAN,
   *  CUSTOM); FRAGMENT 360. */
  double tumble_deg;
  fz_cd_table table;   /**< FRAGMENT: Cd_ref(M); POINT_MASS: Cd(M) (if n > 0). */
  double cd_const;     /**< POINT_MASS with no table: constant Cd. Default 1.28 (TP-12). */
  int pm_current_area; /**< POINT_MASS: 1 = use A(u), 0 = mean presented area S/4 (default). */
  double gamma;        /**< ratio of specific heats. Default 1.4. */
  /** Quadrature of the surface integral: n_mu Gauss-Legendre nodes in the cosine
   *  of the angle from the windward pole, n_lambda trapezoid nodes in azimuth.
   *  0, 0 (default) = chosen from the body's flatness to meet docs/model.md sec. 4. */
  int n_mu, n_lambda;
} fz_aero_model;

/** The drag data of data/drag_fragment_tp12.csv, compiled in (the core does no I/O). */
extern const fz_cd_table fz_cd_fragment_tp12;

/** Fill model with the given preset's coefficients (see fz_aero_preset). */
void fz_aero_model_preset(fz_aero_model *model, fz_aero_preset preset);
/** Parse a preset name: "newtonian", "fragment", "point-mass", "custom". */
fz_status fz_aero_preset_parse(const char *name, fz_aero_preset *out, fz_error *err);
/** Name of a preset. */
const char *fz_aero_preset_name(fz_aero_preset p);
/** Check a model's coefficients and table. */
fz_status fz_aero_model_check(const fz_aero_model *model, fz_error *err);

/** Stagnation pressure coefficient Cpmax(M): isentropic below M = 1, Rayleigh pitot above. */
double fz_cpmax(double mach, double gamma);
/** Linear interpolation of a Cd table, constant outside. */
double fz_cd_table_eval(const fz_cd_table *t, double mach);

/** Result of one aerodynamic evaluation (body frame). */
typedef struct {
  double F[3];  /**< force [N] */
  double M[3];  /**< moment about the centre of mass [N m] */
  double area;  /**< projected area normal to the relative velocity A(u) [m^2] */
  double cd;    /**< instantaneous drag coefficient on A(u) (diagnostic) */
  double mach;  /**< freestream Mach number */
  double cpmax; /**< stagnation pressure coefficient at that Mach */
  double K;     /**< the K used (1 for newtonian) */
} fz_aero_result;

/** An aerodynamic evaluator for one body shape: quadrature rule and any
 *  precomputed tables. Read-only after creation, so it may be shared by threads. */
typedef struct fz_aero fz_aero;

fz_aero *fz_aero_create(const fz_aero_model *model, const fz_body *body, fz_error *err);
void fz_aero_free(fz_aero *aero);
/** The quadrature actually used (after the automatic choice). */
void fz_aero_rule(const fz_aero *aero, int *n_mu, int *n_lambda);
/** The drag coefficient on S/4 of the model's pressure law averaged over uniformly distributed
 *  attitudes at Mach number mach, without spin: K Cpmax/2 - cpb + (3 pi/8) cf for any convex body
 *  (docs/model.md sec. 4); Cd(M) of the table for FRAGMENT; the point-mass Cd for POINT_MASS. */
double fz_aero_tumble_cd(const fz_aero *aero, double mach);
/** The tumble-averaged force, -(1/2) rho fz_aero_tumble_cd(M) (S/4) |V| V, no moment, with the
 *  diagnostics of fz_aero_eval (area = S/4, cd on it). */
void fz_aero_eval_tumbling(const fz_aero *aero, const double V[3], double rho, double sound,
                           fz_aero_result *out);
/** The tumbling switch of the model [rad] (fz_aero_model.tumble_deg); 0 = never. */
double fz_aero_tumble_angle(const fz_aero *aero);
/** The build of the surface integral that runs on this CPU: "x86-64-v4 (AVX-512)",
 *  "x86-64-v3 (AVX2, FMA)" or "x86-64 (SSE2)" for the three clones of the pressure and
 *  friction integrals the loader picks from (src/physics/aero.c), or "single build (no
 *  clones)" for a compiler or target without them.
 *  The last bits of a flight depend on it, so zone files record it. */
const char *fz_aero_simd_path(void);
/** 0 when the force depends on neither the attitude nor the spin (the point-mass preset on the
 *  mean presented area), 1 otherwise. fz_fly then holds the attitude and the body rates at their
 *  initial values instead of integrating them: they do not enter that 3DOF model, and resolving
 *  a 50 rev/s spin that nothing damps would set the step size of a translation-only flight. */
int fz_aero_uses_attitude(const fz_aero *aero);

/**
 * Force and moment on the body (body frame) for relative air velocity V
 * (velocity of the body through the air, body frame, [m/s]) and body angular
 * velocity omega [rad/s], in air of density rho and speed of sound sound.
 * |V| = 0 gives zero force and moment.
 */
void fz_aero_eval(const fz_aero *aero, const double V[3], const double omega[3], double rho,
                  double sound, fz_aero_result *out);

/**
 * The converged reference of docs/model.md sec. 4: a composite Gauss rule in the
 * body's own coordinates, clustered at the rim, with the windward boundary
 * found on every azimuth circle, refined until the force and moment change by
 * less than tol (relative). Slow (milliseconds); for tests and accuracy studies.
 * Returns FZ_OK, or FZ_ESOLVER if it did not converge within its refinement limit.
 */
fz_status fz_aero_eval_reference(const fz_aero_model *model, const fz_body *body, const double V[3],
                                 const double omega[3], double rho, double sound, double tol,
                                 fz_aero_result *out);

/* ------------------------------------------------------------------ */
/* Attitude helpers                                                    */
/* ------------------------------------------------------------------ */

/** Rotation matrix (row-major, R[3*i+j]) of a unit quaternion (body to Earth). */
void fz_quat_to_matrix(const double q[4], double R[9]);
/** Quaternion of R = Rz(gamma) Ry(beta) Rx(alpha) (the paper's absolute angles) [rad]. */
void fz_quat_from_abg(double alpha, double beta, double gamma, double q[4]);
/** The paper's absolute angles of a rotation matrix (beta in [-pi/2, pi/2]) [rad]. */
void fz_matrix_to_abg(const double R[9], double *alpha, double *beta, double *gamma);
/** The paper's Euler angles R = Rz(psi) Rx(theta) Rz(phi) (eq. 42-44), theta in [0, pi] [rad]. */
void fz_matrix_to_euler(const double R[9], double *psi, double *theta, double *phi);

/* ------------------------------------------------------------------ */
/* Flight (docs/model.md sec. 5 and 6)                                */
/* ------------------------------------------------------------------ */

/** The 13-component state. */
typedef struct {
  double r[3]; /**< position, Earth frame [m] */
  double v[3]; /**< velocity, Earth frame [m/s] */
  double q[4]; /**< attitude quaternion, body to Earth (normalised on use) */
  double w[3]; /**< body angular velocity [rad/s] */
} fz_state;

#define FZ_MAX_RINGS 256

/* ------------------------------------------------------------------ */
/* The ground (docs/ground-and-criteria.md sec. 1)                     */
/* ------------------------------------------------------------------ */

/** Most ricochets one flight records (and the largest max_ricochets). */
#define FZ_MAX_BOUNCES 64

typedef enum {
  FZ_GROUND_ABSORBING = 0, /**< the flight ends where the centre meets the plane (no ricochet) */
  FZ_GROUND_SOIL = 1,      /**< flowing ground, Birkhoff pressure law, soil density */
  FZ_GROUND_SAND = 2,      /**< the same, sand density */
  FZ_GROUND_HARD = 3,      /**< rigid: one impulse, restitution and Coulomb friction */
  FZ_GROUND_WATER = 4      /**< flowing, water density (Johnson and Reid's measurements) */
} fz_ground_type;

/** A ground and its parameters (fz_ground_default fills a type's published defaults). */
typedef struct {
  fz_ground_type type;
  double density;       /**< flowing grounds: bulk density rho_g [kg/m^3] */
  double pressure_coef; /**< flowing grounds: c_p in p = c_p (1/2) rho_g (u . n)^2. Default 1. */
  double restitution;   /**< hard: Newton's e on the contact point's normal velocity, [0, 1] */
  double friction;      /**< hard: Coulomb's mu bounding the tangential impulse, [0, 2] */
  double stop_speed;    /**< below it the fragment stays down [m/s]; 0 = sqrt(2 g0 c), c the
                             smallest semi-axis */
  int max_ricochets;    /**< ricochets after which the next contact ends the flight, 0 to
                             FZ_MAX_BOUNCES. Default 20. */
} fz_ground;

/** Fill g with type t's defaults (absorbing has no parameters). */
void fz_ground_default(fz_ground *g, fz_ground_type t);
/** "soil", "sand", "hard", "water", "absorbing" (case-insensitive). */
fz_status fz_ground_parse(const char *name, fz_ground_type *out, fz_error *err);
const char *fz_ground_name(fz_ground_type t);
/** 1 for the grounds of the pressure law (water, sand, soil). */
int fz_ground_flows(fz_ground_type t);
/** Ranges of g's parameters; the message names the key (ground_density, ...). */
fz_status fz_ground_check(const fz_ground *g, fz_error *err);

/** How a ground contact ended. */
typedef enum {
  FZ_CONTACT_RICOCHET = 0,   /**< the body left the surface, rising: the flight goes on */
  FZ_CONTACT_PENETRATED = 1, /**< wholly below the surface of a flowing ground: it stays */
  FZ_CONTACT_STOPPED = 2     /**< slower than the stop speed, or planing/rolling on: it stays */
} fz_contact_end;

typedef struct {
  fz_contact_end end;
  double y[14];    /**< state at the end of the contact (layout of fz_flight_rhs) */
  double duration; /**< contact time [s] (0 for the impulse of a hard ground) */
  long steps;      /**< integration steps of the contact */
} fz_contact;

/**
 * One ground contact from state y (14 components as fz_flight_rhs; the body's lowest point on
 * the plane z = z_ground), with gravity g0: the pressure law for water, sand and soil, the
 * rigid impulse for hard ground (see ground.c). FZ_EINPUT for bad parameters, FZ_ESOLVER if the
 * contact integration breaks down, FZ_ENOMEM.
 */
fz_status fz_ground_contact(const fz_ground *g, const fz_body *b, double g0, double z_ground,
                            const double y[14], fz_contact *out, fz_error *err);
/** Depth of the body's lowest point below its centre at attitude q [m]. */
double fz_ground_support(const fz_body *b, const double q[4]);
/** The stop speed in effect for this body [m/s]. */
double fz_ground_stop_speed(const fz_ground *g, const fz_body *b, double g0);

/** The ground's surface when it is not the plane z = z_ground (docs/model.md sec. 9.1): its
 *  height above z_ground, z_g(x, y) = z_ground + dz(x, y), on the local frame's x, y. The
 *  caller owns the heights; fz_fly only reads them (one terrain serves every thread). */
typedef enum {
  FZ_TERRAIN_PLANE = 0, /**< dz = sx (x - x0) + sy (y - y0) */
  FZ_TERRAIN_GRID = 1   /**< dz bilinear between nodes (x0 + i dx, y0 + j dy) */
} fz_terrain_kind;

typedef struct {
  fz_terrain_kind kind;
  double x0, y0;   /**< plane: the point where dz = 0; grid: node (0, 0) [m] */
  double sx, sy;   /**< plane: slopes dz/dx, dz/dy */
  double dx, dy;   /**< grid: node spacing [m], > 0 */
  int nx, ny;      /**< grid: nodes along x and y, >= 2 each */
  const double *z; /**< grid: dz at node (i, j) is z[j * nx + i] [m]; beyond the nodes the
                        height of the nearest edge node row or column (a flat continuation) */
} fz_terrain;

/** Height z_g(x, y) of terrain t above the plane z = z_ground (t NULL: z_ground) [m], and
 *  into n (when not NULL) the surface's upward unit normal there. Where the surface is level
 *  (its gradient exactly 0: every point of a flat grid or t NULL), z_g is z_ground + 0.0 and
 *  n is (0, 0, 1) exactly; a grid cell whose four nodes are equal is their height exactly. */
double fz_terrain_height(const fz_terrain *t, double z_ground, double x, double y, double n[3]);
/** FZ_EINPUT unless t's numbers are finite and its grid well formed (t NULL is). The grid's
 *  heights are not scanned (fz_fly checks its options at every flight): finite heights are the
 *  caller's to ensure. */
fz_status fz_terrain_check(const fz_terrain *t, fz_error *err);

/** Solver and event settings.
 *  Air and wind are taken at the height above the ground plane, z - z_ground (the
 *  atmosphere's site altitude is the altitude of that plane). The quaternion is
 *  controlled by atol_q alone, without rtol (its components are bounded by 1):
 *  max ||q| - 1| over a flight is 15 to 35 atol_q; docs/model.md sec. 1 asks 1e-9. */
typedef struct {
  double g0;                  /**< gravity [m/s^2]. Default 9.80665. */
  double z_ground;            /**< ground plane height [m]. Default 0. */
  double t_max;               /**< stop time [s]. Default 600. */
  double rtol;                /**< CVODE relative tolerance. Default 1e-6. */
  double atol_r;              /**< absolute tolerance on position [m]. Default 1e-4. */
  double atol_v;              /**< on velocity [m/s]. Default 1e-4. */
  double atol_q;              /**< on quaternion components (alone). Default 1e-11. */
  double atol_w;              /**< on angular velocity [rad/s]. Default 1e-4. */
  long max_steps;             /**< maximum internal steps over the flight. Default 1000000. */
  int max_order;              /**< Adams order limit (1 to 12). Default 12. */
  double dt_out;              /**< interval of dense output samples [s]; 0 = none. Default 0. */
  int n_rings;                /**< number of ring radii (horizontal distance from the start) */
  double rings[FZ_MAX_RINGS]; /**< ring radii [m], each > 0 */
  /** Centre of the rings: 0 (default) = the start point; 1 = ring_origin (e.g. the ground
   *  point below the burst, so that rings are the danger zone's cylinders). */
  int ring_origin_set;
  double ring_origin[2]; /**< x, y of the ring centre when ring_origin_set [m] */
  /** Apex and minimum speed: 1 (default) = located inside the steps on CVODE's interpolant;
   *  0 = the largest height and smallest speed at step ends only (a lower and an upper bound),
   *  which saves one CVodeGetDky per step (the hazard farm, which uses neither). */
  int extrema;
  /** The ground. Default absorbing (the flight ends at the centre's first contact with the
   *  plane, bit for bit fragzone's behaviour before ground types); the configuration files'
   *  default is soil. Other types continue the flight after each ricochet. */
  fz_ground ground;
  /** The ground's surface: NULL (default) the plane z = z_ground; else the terrain (caller
   *  owned, read only), met by the contact at its local height and slope (docs/model.md
   *  sec. 9.1). Air and wind stay at the height above the plane z = z_ground. */
  const fz_terrain *terrain;
} fz_flight_opts;

void fz_flight_opts_default(fz_flight_opts *o);
fz_status fz_flight_opts_check(const fz_flight_opts *o, fz_error *err);

/** One dense output sample (docs/model.md sec. 6). */
typedef struct {
  double t;                  /**< [s] */
  double r[3], v[3];         /**< Earth frame [m], [m/s] */
  double speed;              /**< |v| [m/s] (Earth frame) */
  double mach;               /**< |v_rel| / a */
  double psi, theta, phi;    /**< paper Euler angles Z-X-Z [rad] */
  double alpha, beta, gamma; /**< paper absolute angles [rad]; beta unwrapped (continuous) */
  double q[4];               /**< attitude quaternion as integrated (not normalised) */
  double w[3];               /**< body angular velocity [rad/s] */
  double omega;              /**< |w| [rad/s] */
  double ke_trans, ke_rot;   /**< kinetic energies [J] */
  double area;               /**< projected area A(u) [m^2] */
  double cd;                 /**< instantaneous Cd on A(u) */
  double rotation;           /**< accumulated rotation angle integral |w| dt [rad] */
  /** 1 after the tumbling switch: the force is the tumble average, area is S/4 and cd its
   *  drag coefficient, and the attitude and body rates are held (docs/model.md sec. 4.10). */
  int tumbling;
  int ricochets; /**< ricochets before this sample (marks the bounces in a series) */
} fz_sample;

/** Called for every dense output sample, in time order; return non-zero to abort. */
typedef int (*fz_sample_fn)(void *user, const fz_sample *s);

/** First crossing of a ring radius. */
typedef struct {
  double radius; /**< [m] */
  int crossed;   /**< 0 if never reached */
  double t;      /**< [s] */
  double x, y;   /**< horizontal position of the crossing [m] */
  double z;      /**< height at the crossing, Earth-frame z [m] */
  double v[3];   /**< velocity [m/s] */
  double speed;  /**< [m/s] */
  double ke;     /**< translational kinetic energy [J] */
} fz_ring;

/** One ricochet of a flight. */
typedef struct {
  double t;         /**< time of the contact [s] */
  double x, y;      /**< centre's horizontal position at the contact [m] */
  double speed_in;  /**< speed at the contact [m/s] */
  double speed_out; /**< speed as it leaves [m/s] */
  double angle_in;  /**< path angle below the horizontal at the contact [rad] */
  double angle_out; /**< path angle above the horizontal as it leaves [rad] */
  double omega_in;  /**< |body rate| at the contact [rad/s] */
  double omega_out; /**< |body rate| as it leaves [rad/s] */
  double duration;  /**< contact time [s] */
} fz_bounce;

/** Why the flight ended on the ground. */
typedef enum {
  FZ_REST_ABSORBED = 0,   /**< absorbing ground: at the first contact of the centre */
  FZ_REST_PENETRATED = 1, /**< went wholly under a flowing ground */
  FZ_REST_STOPPED = 2,    /**< below the stop speed (or planing/rolling on) */
  FZ_REST_LIMIT = 3       /**< the contact after max_ricochets ricochets */
} fz_rest;

typedef enum {
  FZ_END_GROUND = 0, /**< stayed on the ground (absorbing: root of z - z_ground; others: the
                          contact that did not end in a ricochet, see fz_rest) */
  FZ_END_TMAX = 1,   /**< still flying at t_max */
  FZ_END_FAILED = 2  /**< the integration failed; see reason */
} fz_end;

/** The outcome of one flight. */
typedef struct {
  fz_end end;
  int cvode_flag;          /**< CVODE's return flag when end == FZ_END_FAILED */
  char reason[160];        /**< human-readable reason when failed */
  fz_state final;          /**< state at the end */
  double t;                /**< end time [s] */
  double range;            /**< horizontal distance from the start point [m] */
  double speed;            /**< |v| at the end [m/s] */
  double ke_trans, ke_rot; /**< [J] at the end */
  double omega;            /**< |w| at the end [rad/s] */
  double rotation;         /**< integral |w| dt [rad] */
  double revolutions;      /**< rotation / (2 pi) */
  double apex;             /**< maximum height z [m] */
  double vmin;             /**< minimum speed over the flight [m/s] */
  double impact_angle;     /**< angle of v below the horizontal at the end [rad] (at the start
                                of the last contact for a ricochet ground) */
  fz_rest rest;            /**< why it stayed down (end == FZ_END_GROUND) */
  int ricochets;           /**< ricochets: the entries of bounces */
  fz_bounce bounces[FZ_MAX_BOUNCES];
  /** First ground contact (contacts > 0): time, centre position and kinetic energy then. */
  int contacts;
  double first_t, first_x, first_y, first_ke;
  /** Kinetic energy at the start of the last contact, the one after which it stayed (with
   *  contacts > 0; the zone counts it at the rest point) [J]. */
  double arrival_ke;
  int n_rings;
  fz_ring rings[FZ_MAX_RINGS];
  /** Time of the tumbling switch [s] (docs/model.md sec. 4.10); -1 if the flight never switched
   *  (the attitude was resolved to the end). */
  double t_tumble;
  fz_state at_tumble; /**< the state at the switch (when t_tumble >= 0) */
  long steps;         /**< CVODE internal steps */
  long rhs_evals;     /**< right-hand-side evaluations */
  double wall_s;      /**< wall-clock time of the flight [s] */
} fz_flight_result;

/** What is flown: a body, its aerodynamics and the air. Not owned. */
typedef struct {
  const fz_body *body;
  const fz_aero *aero;
  const fz_atmosphere *atm;
} fz_flight_problem;

/** Per-thread CVODE context and memory, reused across flights (CVodeReInit). */
typedef struct fz_solver fz_solver;

fz_solver *fz_solver_create(fz_error *err);
void fz_solver_free(fz_solver *s);

/**
 * Fly one fragment from state s0 at t = 0 until it hits the ground, t_max, or
 * a failure. sample (may be NULL) receives dense output every o->dt_out
 * seconds, starting at t = 0 and including the end point.
 * Returns FZ_OK when the flight ended (ground or t_max) and FZ_ESOLVER when
 * the integration failed (res->end == FZ_END_FAILED, res->reason says why);
 * FZ_EINPUT for bad options or state (a start below the ground plane is bad
 * input; a start on it that is not moving up is an impact at t = 0).
 * If sample returns non-zero the flight stops there: res->end = FZ_END_FAILED,
 * cvode_flag = 0, reason says so, and the return is FZ_ESOLVER.
 * res->steps and res->rhs_evals are CVODE's counts; the aerodynamic evaluations
 * made for output samples are not included.
 */
fz_status fz_fly(fz_solver *s, const fz_flight_problem *p, const fz_state *s0,
                 const fz_flight_opts *o, fz_sample_fn sample, void *user, fz_flight_result *res,
                 fz_error *err);

/** The right-hand side of docs/model.md sec. 5 for state y (14 components: the 13 of
 *  fz_state in order r, v, q, w, then the accumulated rotation angle); dy out.
 *  Exposed for tests and benchmarks. */
void fz_flight_rhs(const fz_flight_problem *p, const fz_flight_opts *o, const double y[14],
                   double dy[14]);

#ifdef __cplusplus
}
#endif
#endif

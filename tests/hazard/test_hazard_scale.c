/*
 * test_hazard_scale.c -- the farm's pieces for long and distributed runs, as a
 * library: the zone's state saved and restored bit for bit, a drive resumed from a
 * checkpoint equal to the uninterrupted drive, blocks packed for another rank that unpack
 * to the same results, rounds of fresh samples with the weights divided by their number,
 * and the convergence-based stopping rule that equals a fixed run of as many rounds.
 *
 * Scenario: the weak-explosive cylinder of test_hazard.c with point-mass aerodynamics
 * (cheap flights), 24 samples per segment in blocks of 8.
 */
#include <criterion/criterion.h>
#include <criterion/logging.h>

#include "fz_hazard.h"
#include "fz_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  fz_munition m;
  fz_segment seg[1];
  fz_frag_opts fo;
  fz_zone_opts zo;
  fz_farm_opts farm;
} scen;

static void scen_default(scen *s, long samples) {
  memset(s, 0, sizeof *s);
  fzt_weak_cylinder(&s->m, s->seg, &s->fo, &s->zo, &s->farm, samples);
  fz_aero_model_preset(&s->farm.aero, FZ_AERO_POINT_MASS);
  s->farm.block = 8;
}

/* The zone's results, flattened for a bitwise comparison: grids, profiles, metrics. */
typedef struct {
  double *v;
  size_t n;
} flat;

static flat flatten(fz_zone *z) {
  fz_zone_output o;
  fz_error err;
  cr_assert_eq(fz_zone_finish(z, &o, &err), FZ_OK, "%s", err.msg);
  const size_t nc = (size_t)o.nx * o.ny, np = (size_t)o.n_r * o.n_phi, nr = (size_t)o.n_r;
  const double *arrs[] = {o.density_all,
                          o.density_hazard,
                          o.density_all_se,
                          o.density_hazard_se,
                          o.ke_mean,
                          o.ke_max,
                          o.polar_density_all,
                          o.polar_density_hazard,
                          o.flux_target_all,
                          o.flux_target_hazard,
                          o.p_hit,
                          o.prof_density_hazard,
                          o.prof_density_hazard_se,
                          o.prof_flux_hazard_se,
                          o.prof_p_hit_se};
  const size_t lens[] = {nc, nc, nc, nc, nc, nc, np, np, np, np, np, nr, nr, nr, nr};
  const size_t nm = sizeof o.metrics / sizeof(double) + 1;
  flat f = {0};
  for (size_t i = 0; i < sizeof lens / sizeof lens[0]; i++)
    f.n += lens[i];
  f.v = malloc((f.n + nm) * sizeof *f.v);
  cr_assert_not_null(f.v);
  size_t k = 0;
  for (size_t i = 0; i < sizeof lens / sizeof lens[0]; i++) {
    memcpy(f.v + k, arrs[i], lens[i] * sizeof(double));
    k += lens[i];
  }
  memset(f.v + k, 0, nm * sizeof(double));
  memcpy(f.v + k, &o.metrics, sizeof o.metrics);
  f.n = k + nm;
  return f;
}

static int same_flat(flat a, flat b) {
  return a.n == b.n && memcmp(a.v, b.v, a.n * sizeof(double)) == 0;
}

/* A drive of s (rounds, target as set) into a new zone; returns the zone. */
static fz_zone *drive(const scen *s, uint64_t seed, fz_farm_stats *st) {
  fz_error err;
  fz_zone *z = fz_zone_create(&s->zo, &err);
  cr_assert_not_null(z, "%s", err.msg);
  fz_farm *f = fz_farm_create(&s->m, &s->fo, seed, &s->zo, &s->farm, &err);
  cr_assert_not_null(f, "%s", err.msg);
  cr_assert_eq(fz_farm_drive(f, z, NULL, NULL, st, &err), FZ_OK, "%s", err.msg);
  fz_farm_free(f);
  return z;
}

TestSuite(hazard_scale);

Test(hazard_scale, zone_state_restored_bitwise_continues_to_identical_results) {
  scen s;
  scen_default(&s, 24);
  fz_error err;
  fz_zone *za = fz_zone_create(&s.zo, &err), *zb = fz_zone_create(&s.zo, &err);
  cr_assert(za && zb);
  fz_farm *f = fz_farm_create(&s.m, &s.fo, 7, &s.zo, &s.farm, &err);
  cr_assert_not_null(f, "%s", err.msg);
  fz_farm_stats st = {0};
  cr_assert_eq(fz_farm_round(f, 0, &err), FZ_OK, "%s", err.msg);
  unsigned char *img = malloc(fz_zone_state_size(za));
  cr_assert_not_null(img);
  for (long start = 0; start < 24; start += 8) {
    fz_farm_fly(f, start, 8);
    cr_assert_eq(fz_farm_commit(f, za, NULL, NULL, &st, &err), FZ_OK, "%s", err.msg);
    if (start == 8) { /* checkpoint after two blocks; the copy takes the rest */
      fz_zone_state_save(za, img);
      cr_assert_eq(fz_zone_state_load(zb, img, fz_zone_state_size(zb), &err), FZ_OK, "%s", err.msg);
    }
    if (start == 16)
      cr_assert_eq(fz_farm_commit(f, zb, NULL, NULL, &st, &err), FZ_OK);
  }
  flat a = flatten(za), b = flatten(zb);
  cr_expect(same_flat(a, b), "a restored zone fed the rest differs from the uninterrupted one");
  free(a.v);
  free(b.v);
  free(img);
  fz_farm_free(f);
  fz_zone_free(za);
  fz_zone_free(zb);
}

Test(hazard_scale, a_zone_state_of_other_settings_is_refused_naming_it) {
  scen s;
  scen_default(&s, 8);
  fz_error err;
  fz_zone *za = fz_zone_create(&s.zo, &err);
  s.zo.e_crit = 80; /* same sizes, another criterion */
  fz_zone *zb = fz_zone_create(&s.zo, &err);
  s.zo.n_r = 50;
  fz_zone *zc = fz_zone_create(&s.zo, &err);
  cr_assert(za && zb && zc);
  unsigned char *img = malloc(fz_zone_state_size(za));
  fz_zone_state_save(za, img);
  cr_expect_eq(fz_zone_state_load(zb, img, fz_zone_state_size(za), &err), FZ_EINPUT);
  cr_expect(strstr(err.msg, "other zone settings") != NULL, "%s", err.msg);
  cr_expect_eq(fz_zone_state_load(zc, img, fz_zone_state_size(za), &err), FZ_EINPUT);
  cr_expect(strstr(err.msg, "bytes") != NULL, "%s", err.msg);
  free(img);
  fz_zone_free(za);
  fz_zone_free(zb);
  fz_zone_free(zc);
}

/* The block hook as a checkpoint writer: keeps the image after block `at`. */
typedef struct {
  fz_zone *z;
  long at, seen;
  unsigned char *img;
  fz_farm_position pos;
  fz_farm_stats st;
} ckpt;

static int on_block(void *user, const fz_farm_position *pos, const fz_farm_stats *st) {
  ckpt *c = user;
  if (++c->seen == c->at) {
    fz_zone_state_save(c->z, c->img);
    c->pos = *pos;
    c->st = *st;
    return 1; /* "killed" here */
  }
  return 0;
}

Test(hazard_scale, a_drive_resumed_from_a_checkpoint_equals_the_uninterrupted_drive) {
  scen s;
  scen_default(&s, 24);
  s.farm.rounds = 2; /* the checkpoint falls in round 1: rounds survive a resume too */
  fz_farm_stats full;
  fz_zone *zf = drive(&s, 11, &full);
  fz_error err;
  fz_zone *z1 = fz_zone_create(&s.zo, &err);
  ckpt c = {.z = z1, .at = 4, .img = malloc(fz_zone_state_size(z1))};
  fz_farm *f = fz_farm_create(&s.m, &s.fo, 11, &s.zo, &s.farm, &err);
  fz_farm_hooks h = {.block = on_block, .user = &c};
  fz_farm_stats st;
  cr_assert_eq(fz_farm_drive(f, z1, NULL, &h, &st, &err), FZ_EIO, "the hook stops the run");
  fz_farm_free(f);
  cr_expect(c.pos.round == 1 && c.pos.next == 8, "checkpoint at round %ld fragment %ld",
            c.pos.round, c.pos.next);
  /* a new process: a new zone and farm, the image, the position and the stats */
  fz_zone *z2 = fz_zone_create(&s.zo, &err);
  cr_assert_eq(fz_zone_state_load(z2, c.img, fz_zone_state_size(z2), &err), FZ_OK, "%s", err.msg);
  f = fz_farm_create(&s.m, &s.fo, 11, &s.zo, &s.farm, &err);
  fz_farm_stats rs = c.st;
  cr_assert_eq(fz_farm_drive(f, z2, &c.pos, NULL, &rs, &err), FZ_OK, "%s", err.msg);
  fz_farm_free(f);
  flat a = flatten(zf), b = flatten(z2);
  cr_expect(same_flat(a, b), "the resumed drive differs from the uninterrupted one");
  cr_expect_eq(rs.flights, full.flights);
  cr_expect_eq(rs.rounds, 2);
  free(a.v);
  free(b.v);
  free(c.img);
  fz_zone_free(zf);
  fz_zone_free(z1);
  fz_zone_free(z2);
}

Test(hazard_scale, packed_blocks_unpack_on_another_farm_to_the_same_results) {
  scen s;
  scen_default(&s, 24);
  fz_error err;
  fz_farm_stats st1 = {0}, st2 = {0};
  fz_zone *za = fz_zone_create(&s.zo, &err), *zb = fz_zone_create(&s.zo, &err);
  fz_farm *fa = fz_farm_create(&s.m, &s.fo, 5, &s.zo, &s.farm, &err);
  fz_farm *fb = fz_farm_create(&s.m, &s.fo, 5, &s.zo, &s.farm, &err); /* "rank 0" */
  cr_assert(fa && fb && za && zb);
  cr_assert_eq(fz_farm_round(fa, 0, &err), FZ_OK);
  for (long start = 0; start < 24; start += 8) {
    fz_farm_fly(fa, start, 8);
    const size_t n = fz_farm_pack(fa, NULL, 0);
    unsigned char *buf = malloc(n);
    cr_assert_eq(fz_farm_pack(fa, buf, n), n);
    /* a record with 60 rings packs to far less than the full slot */
    cr_expect(n < 8 * (sizeof(fz_zone_record) + sizeof(fz_farm_flight) + 600), "%zu bytes", n);
    cr_assert_eq(fz_farm_unpack(fb, buf, n, &err), FZ_OK, "%s", err.msg);
    cr_expect_eq(fz_farm_unpack(fb, buf, n - 1, &err), FZ_EINTERNAL, "a short block is refused");
    cr_assert_eq(fz_farm_unpack(fb, buf, n, &err), FZ_OK);
    free(buf);
    cr_assert_eq(fz_farm_commit(fb, zb, NULL, NULL, &st2, &err), FZ_OK, "%s", err.msg);
    cr_assert_eq(fz_farm_commit(fa, za, NULL, NULL, &st1, &err), FZ_OK, "%s", err.msg);
  }
  flat a = flatten(za), b = flatten(zb);
  cr_expect(same_flat(a, b), "unpacked blocks give other results");
  free(a.v);
  free(b.v);
  fz_farm_free(fa);
  fz_farm_free(fb);
  fz_zone_free(za);
  fz_zone_free(zb);
}

Test(hazard_scale, one_round_equals_the_classic_run_with_the_seed) {
  scen s;
  scen_default(&s, 24);
  fz_farm_stats st;
  fz_zone *za = drive(&s, 9, &st);
  fz_error err;
  fz_sampler *smp = fz_sampler_create(&s.m, &s.fo, 9, &err);
  fz_zone *zb = fz_zone_create(&s.zo, &err);
  cr_assert_eq(fz_farm_run(smp, &s.zo, zb, &s.farm, NULL, NULL, NULL, &st, &err), FZ_OK, "%s",
               err.msg);
  flat a = flatten(za), b = flatten(zb);
  cr_expect(same_flat(a, b));
  cr_expect_eq(fz_round_seed(9, 0), 9);
  cr_expect_neq(fz_round_seed(9, 1), 9);
  cr_expect_neq(fz_round_seed(9, 1), fz_round_seed(9, 2));
  cr_expect_neq(fz_round_seed(9, 1), fz_round_seed(10, 1));
  free(a.v);
  free(b.v);
  fz_sampler_free(smp);
  fz_zone_free(za);
  fz_zone_free(zb);
}

Test(hazard_scale, rounds_divide_the_weights_so_the_real_count_stays) {
  scen s;
  scen_default(&s, 24);
  fz_farm_stats st;
  fz_zone *z1 = drive(&s, 2, &st);
  s.farm.rounds = 3;
  fz_zone *z3 = drive(&s, 2, &st);
  fz_zone_output o1, o3;
  fz_error err;
  fz_zone_finish(z1, &o1, &err);
  const double real1 = o1.metrics.fragments_real.value;
  fz_zone_finish(z3, &o3, &err);
  cr_expect_eq(st.flights, 72);
  cr_expect_eq(o3.metrics.rounds, 3);
  /* each round's weights sum to the count to rounding; 3 rounds / 3 the same */
  cr_expect(fabs(o3.metrics.fragments_real.value - real1) <= 1e-12 * real1, "%.17g vs %.17g",
            o3.metrics.fragments_real.value, real1);
  fz_zone_free(z1);
  fz_zone_free(z3);
}

Test(hazard_scale, target_stderr_stops_at_r_rounds_identical_to_a_fixed_r_round_run) {
  scen s;
  scen_default(&s, 24);
  s.farm.rounds = 50;
  s.farm.target_stderr = 0.1;
  fz_farm_stats st;
  fz_zone *zt = drive(&s, 4, &st);
  cr_assert(st.converged, "not converged in 50 rounds: %g", st.rel_stderr);
  cr_expect(st.rel_stderr < 0.1);
  const long r = st.rounds;
  cr_log_info("target 0.1 reached after %ld rounds: %g", r, st.rel_stderr);
  cr_expect(r > 1 && r < 50, "stopped after %ld rounds", r);
  /* the same with one round fewer did not reach the target */
  s.farm.target_stderr = 0;
  s.farm.rounds = r;
  fz_farm_stats sf;
  fz_zone *zf = drive(&s, 4, &sf);
  flat a = flatten(zt), b = flatten(zf);
  cr_expect(same_flat(a, b), "stopped at %ld rounds, unlike a fixed %ld-round run", r, r);
  cr_expect_eq(sf.flights, st.flights);
  s.farm.rounds = r - 1;
  fz_zone *zp = drive(&s, 4, &sf);
  cr_expect(sf.rel_stderr >= 0.1, "%ld rounds had %g already", r - 1, sf.rel_stderr);
  free(a.v);
  free(b.v);
  fz_zone_free(zt);
  fz_zone_free(zf);
  fz_zone_free(zp);
}

Test(hazard_scale, max_flights_caps_the_rounds) {
  scen s;
  scen_default(&s, 24);
  s.farm.rounds = 100;
  s.farm.target_stderr = 1e-6; /* unreachable */
  s.farm.max_flights = 80;     /* three rounds of 24 fit, a fourth would not */
  fz_farm_stats st;
  fz_zone *z = drive(&s, 4, &st);
  cr_expect_eq(st.rounds, 3);
  cr_expect_eq(st.flights, 72);
  cr_expect_eq(st.converged, 0);
  fz_zone_free(z);
}

Test(hazard_scale, a_run_of_more_flights_than_a_long_counts_is_refused) {
  /* 1e12 samples x 16 segments x 1e6 rounds (each within the schema's range) is 1.6e19
   * flights: the round's flight count times the rounds wrapped */
  scen s;
  scen_default(&s, 1000000000000L);
  fz_segment seg[16];
  for (int k = 0; k < 16; k++)
    seg[k] = s.seg[0];
  s.m.segments = seg;
  s.m.n_segments = 16;
  s.farm.rounds = 1000000;
  fz_error err;
  fz_farm *f = fz_farm_create(&s.m, &s.fo, 7, &s.zo, &s.farm, &err);
  cr_expect_null(f, "a farm of 1.6e19 flights was made");
  cr_expect(strstr(err.msg, "x 1000000 rounds is more than 9223372036854775807 flights") != NULL,
            "%s", err.msg);
  fz_farm_free(f);
}

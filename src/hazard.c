/* hazard.c -- the farm (MODEL.md sec. 7-8): every sampled fragment of a munition flown in
 * 6DOF and added to the danger-zone accumulator, on OpenMP threads, with results that do
 * not depend on the thread count.
 *
 * Why blocks. The zone's floating-point sums depend on the order of the records, and the
 * threads finish flights in no fixed order. So the fragments (segment-major, index-minor)
 * are cut into blocks; the block's flights run in parallel, each writing only its own slot
 * of a per-block array (a slot is a pure function of (seed, segment, index): the sampler is
 * counter-based and a reused solver is re-initialised for each flight), and after the
 * block's barrier one thread adds the slots to the zone in index order. Memory is bounded
 * by the block, whatever the number of samples.
 *
 * Cost notes. An fz_aero is created and freed for every fragment, since its rule and
 * tables depend on the body's shape; that set-up is small next to a flight's thousands of
 * right-hand-side evaluations, but not free (tabulating per shape class would remove it).
 * The solver (CVODE memory) is created once per thread and reused through CVodeReInit
 * inside fz_fly.
 *
 * No I/O here: progress and per-flight records go to the caller's callbacks. */
#include "fz_hazard.h"

#include <math.h>
#include <omp.h>
#include <stdio.h> /* snprintf only: messages are formatted, never printed */
#include <stdlib.h>
#include <string.h>

void fz_farm_opts_default(fz_farm_opts *o) {
  memset(o, 0, sizeof *o);
  o->samples = 0;
  o->threads = 0;
  o->block = 1024;
  fz_aero_model_preset(&o->aero, FZ_AERO_FRAGMENT);
  fz_atmosphere_default(&o->atm);
  fz_flight_opts_default(&o->flight);
}

long fz_farm_fragments(const fz_sampler *s, long samples) {
  long n = 0;
  for (int k = 0; k < fz_sampler_segments(s); k++)
    if (!fz_sampler_segment_info(s, k)->inert)
      n += samples;
  return n;
}

/* One fragment's place in the run and what its flight gave. */
typedef struct {
  fz_status st; /* FZ_OK (including a failed flight) or a hard error in err */
  fz_error err;
  fz_zone_record rec;
  fz_farm_flight row;
} slot;

/* Fragment number p of the run -> (segment, index). */
static void locate(const int *seg, long per, long p, int *k, long *index) {
  *k = seg[p / per];
  *index = p % per;
}

/* Draw, fly and record one fragment into sl (thread-safe: writes only sl and res). */
static void fly_one(const fz_sampler *s, const fz_zone_opts *zo, const fz_farm_opts *o,
                    const fz_flight_opts *fo, fz_solver *solver, fz_flight_result *res, int k,
                    long index, slot *sl) {
  fz_farm_flight *row = &sl->row;
  memset(row, 0, sizeof *row);
  sl->st = fz_sampler_draw(s, k, index, &row->frag, &sl->err);
  if (sl->st != FZ_OK)
    return;
  fz_body body;
  if ((sl->st = fz_fragment_body(&row->frag, &body, &sl->err)) != FZ_OK) {
    fz_error_set(&sl->err, sl->st, "segment %d fragment %ld: %s", k, index, sl->err.msg);
    return;
  }
  fz_aero *aero = fz_aero_create(&o->aero, &body, &sl->err);
  if (!aero) {
    sl->st = fz_error_set(&sl->err, FZ_EINPUT, "segment %d fragment %ld: aerodynamics: %s", k,
                          index, sl->err.msg);
    return;
  }
  fz_flight_problem p = {.body = &body, .aero = aero, .atm = &o->atm};
  fz_status st = fz_fly(solver, &p, &row->frag.s0, fo, NULL, NULL, res, &sl->err);
  fz_aero_free(aero);
  if (st != FZ_OK && st != FZ_ESOLVER) {
    sl->st = fz_error_set(&sl->err, st, "segment %d fragment %ld: %s", k, index, sl->err.msg);
    return;
  }
  if (st == FZ_ESOLVER)
    res->end = FZ_END_FAILED; /* counted, never binned (fz_fly sets it; be explicit) */
  row->end = res->end;
  row->t = res->t;
  row->x = res->final.r[0];
  row->y = res->final.r[1];
  row->z = res->final.r[2];
  row->speed = res->speed;
  row->energy = res->ke_trans;
  row->impact_angle = res->impact_angle;
  row->steps = res->steps;
  row->cvode_flag = res->cvode_flag;
  if (res->end == FZ_END_FAILED)
    memcpy(row->reason, res->reason, sizeof row->reason);
  row->reason[sizeof row->reason - 1] = '\0';
  sl->st = fz_zone_record_from_flight(zo, &row->frag, res, fo, &sl->rec, &sl->err);
}

/* Tally a failed flight by the CVODE flag name that starts its reason. */
static void tally(fz_farm_stats *st, const fz_farm_flight *f) {
  char name[32];
  size_t n = strcspn(f->reason, ":");
  if (n == 0 || n >= sizeof name)
    snprintf(name, sizeof name, "%s", f->reason[0] ? "other" : "unknown");
  else
    snprintf(name, sizeof name, "%.*s", (int)n, f->reason);
  int i = 0;
  while (i < st->n_reasons && strcmp(st->reasons[i].name, name) != 0)
    i++;
  if (i == st->n_reasons) {
    if (st->n_reasons == FZ_FARM_MAX_REASONS - 1 && strcmp(name, "other") != 0) {
      snprintf(name, sizeof name, "other");
      i = 0;
      while (i < st->n_reasons && strcmp(st->reasons[i].name, name) != 0)
        i++;
    }
    if (i == st->n_reasons) {
      fz_farm_failure *r = &st->reasons[st->n_reasons++];
      snprintf(r->name, sizeof r->name, "%s", name);
      snprintf(r->first, sizeof r->first, "segment %d fragment %ld: %.120s", f->frag.segment,
               f->frag.index, f->reason);
    }
  }
  st->reasons[i].count++;
}

fz_status fz_farm_run(const fz_sampler *s, const fz_zone_opts *zo, fz_zone *zone,
                      const fz_farm_opts *o, fz_farm_record_fn record, fz_farm_progress_fn progress,
                      void *user, fz_farm_stats *stats, fz_error *err) {
  memset(stats, 0, sizeof *stats);
  if (o->samples < 1)
    return fz_error_set(err, FZ_EINPUT, "farm: samples = %ld: must be >= 1", o->samples);
  if (o->block < 1 || o->block > 10000000)
    return fz_error_set(err, FZ_EINPUT, "simulation.block = %ld: must be within [1, 1e7]",
                        o->block);
  if (o->threads < 0 || o->threads > 4096)
    return fz_error_set(err, FZ_EINPUT, "simulation.threads = %d: must be within [0, 4096]",
                        o->threads);
  fz_status st = fz_zone_opts_check(zo, err);
  if (st != FZ_OK)
    return st;
  if ((st = fz_atmosphere_check(&o->atm, err)) != FZ_OK ||
      (st = fz_aero_model_check(&o->aero, err)) != FZ_OK)
    return st;
  fz_flight_opts fo = o->flight;
  fo.dt_out = 0;
  fz_zone_flight_rings(zo, &fo);
  fo.ring_origin_set = 1; /* rings about the burst point, not each fragment's start */
  fo.ring_origin[0] = zo->centre[0];
  fo.ring_origin[1] = zo->centre[1];
  if ((st = fz_flight_opts_check(&fo, err)) != FZ_OK)
    return st;

  const int nseg = fz_sampler_segments(s);
  int *seg = malloc((size_t)(nseg > 0 ? nseg : 1) * sizeof *seg);
  if (!seg)
    return fz_error_set(err, FZ_ENOMEM, "out of memory (farm)");
  int n_flown = 0;
  for (int k = 0; k < nseg; k++)
    if (!fz_sampler_segment_info(s, k)->inert)
      seg[n_flown++] = k;
  const long per = o->samples, total = (long)n_flown * per;
  if (n_flown == 0) {
    free(seg);
    return fz_error_set(err, FZ_EINPUT, "segments: every segment is inert: nothing to fly");
  }
  /* the sample count must be the sampler's: the last index draws, the next does not */
  {
    fz_fragment f;
    fz_error e2;
    if (fz_sampler_draw(s, seg[0], per - 1, &f, err) != FZ_OK ||
        fz_sampler_draw(s, seg[0], per, &f, &e2) == FZ_OK) {
      free(seg);
      return fz_error_set(err, FZ_EINPUT,
                          "farm: samples = %ld is not the sampler's fragments.samples", per);
    }
  }
  /* a launch point below the ground plane is a scenario error: find it before any flight
   * (drawing is cheap next to flying) */
  for (long p = 0; p < total; p++) {
    int k;
    long index;
    fz_fragment f;
    locate(seg, per, p, &k, &index);
    if ((st = fz_sampler_draw(s, k, index, &f, err)) != FZ_OK) {
      free(seg);
      return st;
    }
    if (f.s0.r[2] < fo.z_ground) {
      free(seg);
      return fz_error_set(err, FZ_EINPUT,
                          "segment[%d] fragment %ld: launch point z = %g m is below the ground "
                          "plane z_ground = %g m: the munition's burst height must clear its "
                          "casing (munition.burst)",
                          k, index, f.s0.r[2], fo.z_ground);
    }
  }

  const int nt = o->threads > 0 ? o->threads : omp_get_max_threads();
  const long block = o->block < total ? o->block : total;
  slot *slots = malloc((size_t)block * sizeof *slots);
  fz_solver **solvers = calloc((size_t)nt, sizeof *solvers);
  fz_flight_result *results = malloc((size_t)nt * sizeof *results);
  if (!slots || !solvers || !results) {
    st = fz_error_set(err, FZ_ENOMEM, "out of memory (farm blocks)");
    goto done;
  }
  for (int t = 0; t < nt; t++)
    if (!(solvers[t] = fz_solver_create(err))) {
      st = FZ_EINTERNAL;
      goto done;
    }
  stats->threads = nt;
  const double t0 = omp_get_wtime();
  for (long start = 0; start < total; start += block) {
    const long n = total - start < block ? total - start : block;
#pragma omp parallel num_threads(nt)
    {
      const int t = omp_get_thread_num();
#pragma omp for schedule(dynamic, 1)
      for (long i = 0; i < n; i++) {
        int k;
        long index;
        locate(seg, per, start + i, &k, &index);
        fly_one(s, zo, o, &fo, solvers[t], &results[t], k, index, &slots[i]);
      }
    } /* the barrier: every slot of the block is written */
    for (long i = 0; i < n; i++) {
      const slot *sl = &slots[i];
      if (sl->st != FZ_OK) {
        *err = sl->err;
        st = sl->st;
        goto done;
      }
      if ((st = fz_zone_add(zone, &sl->rec, err)) != FZ_OK)
        goto done;
      stats->flights++;
      stats->steps += sl->row.steps;
      if (sl->row.end == FZ_END_FAILED) {
        stats->failed++;
        tally(stats, &sl->row);
      } else if (sl->row.end == FZ_END_TMAX) {
        stats->tmax++;
      }
      if (record && record(user, &sl->row)) {
        st = fz_error_set(err, FZ_EIO, "farm: stopped by the record callback");
        goto done;
      }
    }
    stats->wall_s = omp_get_wtime() - t0;
    if (progress && progress(user, start + n, total, stats->wall_s)) {
      st = fz_error_set(err, FZ_EIO, "farm: stopped by the progress callback");
      goto done;
    }
  }
  stats->wall_s = omp_get_wtime() - t0;
  stats->flights_per_s = stats->wall_s > 0 ? (double)stats->flights / stats->wall_s : 0.0;
  st = FZ_OK;
done:
  if (solvers)
    for (int t = 0; t < nt; t++)
      fz_solver_free(solvers[t]);
  free(solvers);
  free(results);
  free(slots);
  free(seg);
  return st;
}

/*
 * mpi_farm.c -- the farm across MPI ranks (mpi_farm.h). Compiled to nothing without
 * FZ_MPI, so the serial build needs no MPI.
 *
 * Why static round-robin with rank 0 flying too. The zone must see the blocks in order;
 * with block j of a round on rank j mod size, rank 0 receives from each rank in turn and
 * MPI's non-overtaking rule (same sender, same tag) delivers each rank's blocks in the
 * order it flew them, so rank 0 needs no reorder buffer and its memory stays two blocks.
 * Blocks cost about the same (each is a slice of every stratum of a segment), so the
 * static deal balances well on equal nodes; workers keep two packed blocks in flight
 * (MPI_Isend) so they start the next block while rank 0 is still busy.
 */
#ifdef FZ_MPI
#include "mpi_farm.h"

#include <limits.h>
#include <math.h>
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TAG_BLOCK 17

void fz_mpi_init(int *rank, int *size) {
  int inited = 0, provided = 0;
  MPI_Initialized(&inited);
  if (!inited)
    MPI_Init_thread(NULL, NULL, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, rank);
  MPI_Comm_size(MPI_COMM_WORLD, size);
}

int fz_mpi_agree(int ok) {
  int mine = ok != 0, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return all;
}

void fz_mpi_abort(int code) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size > 1) {
    fflush(NULL);
    MPI_Abort(MPI_COMM_WORLD, code ? code : 1);
  }
}

int fz_mpi_exit(int code) {
  int inited = 0, finalized = 0;
  MPI_Initialized(&inited);
  MPI_Finalized(&finalized);
  if (inited && !finalized)
    MPI_Finalize();
  return code;
}

/* Grow *buf to at least n bytes. */
static int reserve(unsigned char **buf, size_t *cap, size_t n) {
  if (n <= *cap)
    return 1;
  unsigned char *p = realloc(*buf, n);
  if (!p)
    return 0;
  *buf = p;
  *cap = n;
  return 1;
}

/* Rank 0: one round's blocks from pos->next on, in order. */
static fz_status root_round(fz_farm *f, fz_zone *zone, fz_farm_position *pos, int size,
                            const fz_farm_hooks *h, fz_farm_stats *stats, double wall0, double t0,
                            unsigned char **buf, size_t *cap, fz_error *err) {
  const long per = fz_farm_round_fragments(f), B = fz_farm_block_size(f);
  const long planned = per * fz_farm_max_rounds(f);
  const long first = pos->next;
  for (long j = 0; first + j * B < per; j++) {
    const long start = first + j * B, n = per - start < B ? per - start : B;
    const int owner = (int)(j % size);
    if (owner == 0) {
      fz_farm_fly(f, start, n);
    } else {
      MPI_Status ms;
      int count = 0;
      MPI_Probe(owner, TAG_BLOCK, MPI_COMM_WORLD, &ms);
      MPI_Get_count(&ms, MPI_BYTE, &count);
      if (count < 0 || !reserve(buf, cap, (size_t)count))
        return fz_error_set(err, FZ_ENOMEM, "out of memory receiving a block of %d bytes", count);
      MPI_Recv(*buf, count, MPI_BYTE, owner, TAG_BLOCK, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      fz_status st = fz_farm_unpack(f, *buf, (size_t)count, err);
      if (st != FZ_OK)
        return st;
    }
    fz_status st = fz_farm_commit(f, zone, h->record, h->user, stats, err);
    if (st != FZ_OK)
      return st;
    pos->next = start + n;
    stats->wall_s = wall0 + (MPI_Wtime() - t0);
    if (h->progress && h->progress(h->user, pos->round * per + pos->next, planned, stats->wall_s))
      return fz_error_set(err, FZ_EIO, "farm: stopped by the progress callback");
    if (h->block && h->block(h->user, pos, stats))
      return fz_error_set(err, FZ_EIO, "farm: stopped by the block callback");
  }
  pos->next = per;
  return FZ_OK;
}

/* Another rank: its blocks of the round, packed and sent to rank 0, two in flight. */
static fz_status worker_round(fz_farm *f, const fz_farm_position *pos, int rank, int size,
                              unsigned char *sbuf[2], size_t scap[2], MPI_Request req[2],
                              long *sent, fz_error *err) {
  const long per = fz_farm_round_fragments(f), B = fz_farm_block_size(f);
  const long first = pos->next;
  for (long j = rank; first + j * B < per; j += size) {
    const long start = first + j * B, n = per - start < B ? per - start : B;
    fz_farm_fly(f, start, n);
    const int k = (int)(*sent % 2);
    MPI_Wait(&req[k], MPI_STATUS_IGNORE);
    const size_t need = fz_farm_pack(f, NULL, 0);
    if (need > (size_t)INT_MAX)
      return fz_error_set(err, FZ_EINPUT,
                          "a packed block is %zu bytes, more than MPI's int count: lower "
                          "simulation.block",
                          need);
    if (!reserve(&sbuf[k], &scap[k], need))
      return fz_error_set(err, FZ_ENOMEM, "out of memory packing a block of %zu bytes", need);
    fz_farm_pack(f, sbuf[k], scap[k]);
    MPI_Isend(sbuf[k], (int)need, MPI_BYTE, 0, TAG_BLOCK, MPI_COMM_WORLD, &req[k]);
    (*sent)++;
  }
  return FZ_OK;
}

fz_status fz_mpi_drive(fz_farm *f, fz_zone *zone, const fz_farm_position *from,
                       const fz_farm_hooks *h, fz_farm_stats *stats, fz_error *err) {
  static const fz_farm_hooks none = {0};
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (!h)
    h = &none;
  fz_farm_position pos = {0, 0};
  if (rank == 0) {
    if (from) {
      pos = *from;
    } else {
      const int ranks = stats->ranks;
      memset(stats, 0, sizeof *stats);
      stats->rel_stderr = NAN;
      stats->ranks = ranks;
    }
    stats->threads = fz_farm_threads(f);
    stats->ranks = size;
  }
  const double wall0 = rank == 0 ? stats->wall_s : 0.0, t0 = MPI_Wtime();
  unsigned char *rbuf = NULL, *sbuf[2] = {NULL, NULL};
  size_t rcap = 0, scap[2] = {0, 0};
  MPI_Request req[2] = {MPI_REQUEST_NULL, MPI_REQUEST_NULL};
  long sent = 0;
  fz_status st = FZ_OK;
  for (;;) {
    /* rank 0 decides where the next round starts, or that the run is over */
    long long go[3] = {1, pos.round, pos.next};
    if (rank == 0) {
      if (pos.next >= fz_farm_round_fragments(f)) {
        const int stop = fz_farm_round_end(f, zone, pos.round + 1, stats);
        if (h->round && h->round(h->user, pos.round + 1, zone, stats)) {
          /* the others stop with rank 0, which returns the error */
          st = fz_error_set(err, FZ_EIO, "farm: stopped by the round callback");
          go[0] = 0;
        } else if (stop) {
          go[0] = 0;
        } else {
          pos.round++;
          pos.next = 0;
        }
      }
      go[1] = pos.round;
      go[2] = pos.next;
    }
    MPI_Bcast(go, 3, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
    if (!go[0])
      break;
    pos.round = (long)go[1];
    pos.next = (long)go[2];
    /* every rank draws the round's sampler and checks its launches: the same verdict */
    if ((st = fz_farm_round(f, pos.round, err)) != FZ_OK)
      break;
    st = rank == 0 ? root_round(f, zone, &pos, size, h, stats, wall0, t0, &rbuf, &rcap, err)
                   : worker_round(f, &pos, rank, size, sbuf, scap, req, &sent, err);
    if (st != FZ_OK)
      break;
    pos.next = fz_farm_round_fragments(f);
  }
  MPI_Waitall(2, req, MPI_STATUSES_IGNORE);
  free(rbuf);
  free(sbuf[0]);
  free(sbuf[1]);
  if (rank == 0) {
    stats->wall_s = wall0 + (MPI_Wtime() - t0);
    stats->flights_per_s = stats->wall_s > 0 ? (double)stats->flights / stats->wall_s : 0.0;
  }
  return st;
}
#else
/* ISO C wants a translation unit to hold something */
typedef int fz_mpi_farm_unused;
#endif

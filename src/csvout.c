/* csvout.c -- atomic CSV files. */
#include "csvout.h"

#include <errno.h>
#include <string.h>
#include <unistd.h>

fz_status fz_csv_open(fz_csv_file *c, const char *path, fz_error *err) {
  c->f = NULL;
  c->tmp[0] = '\0';
  if (snprintf(c->path, sizeof c->path, "%s", path) >= (int)sizeof c->path)
    return fz_error_set(err, FZ_EIO, "%s: path too long", path);
  snprintf(c->tmp, sizeof c->tmp, "%s.tmp.%ld", path, (long)getpid());
  c->f = fopen(c->tmp, "w");
  if (!c->f) {
    int e = errno;
    c->tmp[0] = '\0';
    return fz_error_set(err, FZ_EIO, "%s: cannot create the CSV file: %s", path, strerror(e));
  }
  return FZ_OK;
}

fz_status fz_csv_commit(fz_csv_file *c, fz_error *err) {
  /* ferror catches a failed write anywhere earlier; fclose a failed final flush */
  int bad = ferror(c->f);
  if (fclose(c->f) != 0)
    bad = 1;
  c->f = NULL;
  if (bad) {
    fz_csv_abort(c);
    return fz_error_set(err, FZ_EIO, "%s: error writing the CSV file", c->path);
  }
  if (rename(c->tmp, c->path) != 0) {
    int e = errno;
    fz_csv_abort(c);
    return fz_error_set(err, FZ_EIO, "%s: cannot rename the temporary file: %s", c->path,
                        strerror(e));
  }
  c->tmp[0] = '\0';
  return FZ_OK;
}

void fz_csv_abort(fz_csv_file *c) {
  if (c->f)
    fclose(c->f);
  c->f = NULL;
  if (c->tmp[0])
    remove(c->tmp);
  c->tmp[0] = '\0';
}

void fz_csv_num(fz_csv_file *c, double x, int last) {
  fprintf(c->f, "%.10g%c", x, last ? '\n' : ',');
}

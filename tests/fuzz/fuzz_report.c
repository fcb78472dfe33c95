/*
 * fuzz_report.c -- `fragzone report` on arbitrary bytes as a zone file: the bytes are
 * written to a temporary file (in /dev/shm when there is one), which fz_report_print reads
 * (fz_zonefile_read: HDF5 open, root attributes, every /metrics dataset, the failures) and prints
 * as text and as JSON. The seed corpus tests/fuzz/corpus/fuzz_report/ holds real zone files, so
 * libFuzzer mutates HDF5 structures fragzone wrote rather than searching for the HDF5 signature.
 *
 * Properties checked beyond "no crash, no leak, no hang": a refused file is refused as bad
 * input (the command's exit 2) with a message; the reader never reports a runtime failure
 * for what is only a damaged file.
 *
 * The seed is the output of the program on tests/io/test_zonefile.c's scenario (a 10 x 10
 * grid, 8 point-mass flights): `fragzone hazard tiny.cfg -o zone-tiny`; any zone file the
 * current program writes will do (keep them small: libFuzzer mutates the whole file).
 */
#include "fuzz_common.h"

#include "cli.h"

static void fz_fuzz_report_check(fz_status st, const fz_error *err) {
  if (st == FZ_OK)
    return;
  if (st != FZ_EINPUT || err->msg[0] == '\0' || memchr(err->msg, '\0', sizeof err->msg) == NULL)
    __builtin_trap();
}

int fz_fuzz_report(const uint8_t *data, size_t size) {
  static FILE *null_out;
  if (!null_out && !(null_out = fopen("/dev/null", "w")))
    return 0;
  fz_fuzz_file f;
  if (fz_fuzz_file_make(&f, data, size, 1) != 0) /* HDF5 resolves the path: no memfd */
    return 0;
  for (int json = 0; json < 2; json++) {
    fz_error err;
    err.msg[0] = '\0';
    fz_fuzz_report_check(fz_report_print(f.path, json, null_out, &err), &err);
  }
  fz_fuzz_file_close(&f);
  return 0;
}

#ifdef FZ_LIBFUZZER
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  return fz_fuzz_report(data, size);
}
#endif

/* error.c -- the library's error messages: a status plus a sentence naming what was wrong. */
#include "fragzone.h"

#include <stdarg.h>
#include <stdio.h>

fz_status fz_error_set(fz_error *err, fz_status code, const char *fmt, ...) {
  if (err) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    /* messages quote what the user or a file gave (keys, values, names) */
    fz_printable(err->msg);
  }
  return code;
}

char *fz_printable(char *s) {
  for (char *c = s; c && *c; c++)
    if (((unsigned char)*c < 0x20 && *c != '\n' && *c != '\t') || *c == 0x7f)
      *c = '?';
  return s;
}

/*
 * main_export.c -- fragzone-export, the program `fragzone export` starts (cmd_export.c says
 * why it is a program of its own).
 */
#include "cli.h"

#include <gdal.h>

int main(int argc, char **argv) {
  const int rc = fz_cmd_export(argc, argv);
  /* GDAL's drivers and CRS caches, freed so that valgrind's memcheck sees no block left */
  GDALDestroy();
  return rc;
}

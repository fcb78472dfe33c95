/*
 * main_export.c -- fragzone-export, the program `fragzone export` starts (cmd_export.c says
 * why it is a program of its own), and the DEM reader fragzone starts for site.dem (dem.h).
 */
#include "cli.h"
#include "dem.h"

#include <gdal.h>

#include <string.h>

int main(int argc, char **argv) {
  /* --dem-window: the DEM reader fragzone starts for site.dem (dem.h) */
  const int rc = argc > 1 && strcmp(argv[1], "--dem-window") == 0 ? fz_dem_reader_main(argc, argv)
                                                                  : fz_cmd_export(argc, argv);
  /* GDAL's drivers and CRS caches, freed so that valgrind's memcheck sees no block left */
  GDALDestroy();
  return rc;
}

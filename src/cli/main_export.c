/*
 * main_export.c -- fragzone-export, the program `fragzone export` starts (cmd_export.c says
 * why it is a program of its own).
 */
#include "cli.h"

int main(int argc, char **argv) {
  return fz_cmd_export(argc, argv);
}

/*
 * h5out.c -- HDF5 writing: datasets with units and description, atomic files.
 * Uses the high-level H5LT interface (hdf5_hl) for the plain datasets.
 */
#include "h5out.h"

#include <errno.h>
#include <hdf5_hl.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

fz_status fz_h5_create(fz_h5_file *f, const char *path, fz_error *err) {
  /* our messages name the file and object; HDF5's stack dump would only add noise */
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
  f->file = H5I_INVALID_HID;
  if (snprintf(f->path, sizeof f->path, "%s", path) >= (int)sizeof f->path)
    return fz_error_set(err, FZ_EIO, "%s: path too long", path);
  snprintf(f->tmp, sizeof f->tmp, "%s.tmp.%ld", path, (long)getpid());
  f->file = H5Fcreate(f->tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f->file < 0) {
    f->tmp[0] = '\0';
    return fz_error_set(err, FZ_EIO, "%s: cannot create the HDF5 file (is the directory writable?)",
                        path);
  }
  return FZ_OK;
}

fz_status fz_h5_commit(fz_h5_file *f, fz_error *err) {
  herr_t rc = H5Fclose(f->file);
  f->file = H5I_INVALID_HID;
  if (rc < 0) {
    fz_h5_abort(f);
    return fz_error_set(err, FZ_EIO, "%s: error closing the HDF5 file", f->path);
  }
  if (rename(f->tmp, f->path) != 0) {
    int e = errno;
    fz_h5_abort(f);
    return fz_error_set(err, FZ_EIO, "%s: cannot rename the temporary file: %s", f->path,
                        strerror(e));
  }
  f->tmp[0] = '\0';
  return FZ_OK;
}

void fz_h5_abort(fz_h5_file *f) {
  if (f->file >= 0)
    H5Fclose(f->file);
  f->file = H5I_INVALID_HID;
  if (f->tmp[0])
    remove(f->tmp);
  f->tmp[0] = '\0';
}

fz_status fz_h5_group(hid_t loc, const char *name, hid_t *out, fz_error *err) {
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  if (lcpl < 0 || H5Pset_create_intermediate_group(lcpl, 1) < 0) {
    if (lcpl >= 0)
      H5Pclose(lcpl);
    return fz_error_set(err, FZ_EIO, "HDF5: cannot create group %s", name);
  }
  *out = H5Gcreate2(loc, name, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  H5Pclose(lcpl);
  if (*out < 0)
    return fz_error_set(err, FZ_EIO, "HDF5: cannot create group %s", name);
  return FZ_OK;
}

static fz_status describe(hid_t loc, const char *name, const char *units, const char *description,
                          fz_error *err) {
  if (H5LTset_attribute_string(loc, name, "units", units ? units : "1") < 0 ||
      H5LTset_attribute_string(loc, name, "description", description) < 0)
    return fz_error_set(err, FZ_EIO, "HDF5: cannot write the attributes of %s", name);
  return FZ_OK;
}

fz_status fz_h5_vec(hid_t loc, const char *name, const double *data, size_t n, const char *units,
                    const char *description, fz_error *err) {
  hsize_t dims[1] = {n};
  if (H5LTmake_dataset_double(loc, name, 1, dims, data) < 0)
    return fz_error_set(err, FZ_EIO, "HDF5: cannot write dataset %s", name);
  return describe(loc, name, units, description, err);
}

fz_status fz_h5_matrix(hid_t loc, const char *name, const double *data, size_t rows, size_t cols,
                       const char *units, const char *description, fz_error *err) {
  hsize_t dims[2] = {rows, cols};
  if (H5LTmake_dataset_double(loc, name, 2, dims, data) < 0)
    return fz_error_set(err, FZ_EIO, "HDF5: cannot write dataset %s", name);
  return describe(loc, name, units, description, err);
}

fz_status fz_h5_ivec(hid_t loc, const char *name, const int *data, size_t n, const char *units,
                     const char *description, fz_error *err) {
  hsize_t dims[1] = {n};
  if (H5LTmake_dataset_int(loc, name, 1, dims, data) < 0)
    return fz_error_set(err, FZ_EIO, "HDF5: cannot write dataset %s", name);
  return describe(loc, name, units, description, err);
}

fz_status fz_h5_imatrix(hid_t loc, const char *name, const int *data, size_t rows, size_t cols,
                        const char *units, const char *description, fz_error *err) {
  hsize_t dims[2] = {rows, cols};
  if (H5LTmake_dataset_int(loc, name, 2, dims, data) < 0)
    return fz_error_set(err, FZ_EIO, "HDF5: cannot write dataset %s", name);
  return describe(loc, name, units, description, err);
}

fz_status fz_h5_scalar(hid_t loc, const char *name, double value, const char *units,
                       const char *description, fz_error *err) {
  if (H5LTmake_dataset_double(loc, name, 0, NULL, &value) < 0)
    return fz_error_set(err, FZ_EIO, "HDF5: cannot write dataset %s", name);
  return describe(loc, name, units, description, err);
}

fz_status fz_h5_string(hid_t loc, const char *name, const char *value, const char *description,
                       fz_error *err) {
  if (H5LTmake_dataset_string(loc, name, value) < 0)
    return fz_error_set(err, FZ_EIO, "HDF5: cannot write dataset %s", name);
  return describe(loc, name, "1", description, err);
}

fz_status fz_h5_strings(hid_t loc, const char *name, const char *const *values, size_t n,
                        const char *units, const char *description, fz_error *err) {
  hsize_t dims[1] = {n};
  hid_t type = H5Tcopy(H5T_C_S1), space = H5I_INVALID_HID, ds = H5I_INVALID_HID;
  fz_status st = FZ_OK;
  if (type < 0 || H5Tset_size(type, H5T_VARIABLE) < 0 ||
      (space = H5Screate_simple(1, dims, NULL)) < 0 ||
      (ds = H5Dcreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)) < 0 ||
      (n > 0 && H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values) < 0))
    st = fz_error_set(err, FZ_EIO, "HDF5: cannot write dataset %s", name);
  if (ds >= 0)
    H5Dclose(ds);
  if (space >= 0)
    H5Sclose(space);
  if (type >= 0)
    H5Tclose(type);
  if (st != FZ_OK)
    return st;
  return describe(loc, name, units, description, err);
}

fz_status fz_h5_attr_string(hid_t loc, const char *obj, const char *name, const char *value,
                            fz_error *err) {
  if (H5LTset_attribute_string(loc, obj, name, value) < 0)
    return fz_error_set(err, FZ_EIO, "HDF5: cannot write attribute %s of %s", name, obj);
  return FZ_OK;
}

fz_status fz_h5_attr_double(hid_t loc, const char *obj, const char *name, double value,
                            fz_error *err) {
  if (H5LTset_attribute_double(loc, obj, name, &value, 1) < 0)
    return fz_error_set(err, FZ_EIO, "HDF5: cannot write attribute %s of %s", name, obj);
  return FZ_OK;
}

fz_status fz_h5_attr_long(hid_t loc, const char *obj, const char *name, long long value,
                          fz_error *err) {
  if (H5LTset_attribute_long_long(loc, obj, name, &value, 1) < 0)
    return fz_error_set(err, FZ_EIO, "HDF5: cannot write attribute %s of %s", name, obj);
  return FZ_OK;
}

fz_status fz_h5_root_attrs(fz_h5_file *f, const char *config_text, const char *command,
                           fz_error *err) {
  char created[64];
  time_t now = time(NULL);
  struct tm tm;
  if (now == (time_t)-1 || !gmtime_r(&now, &tm) ||
      strftime(created, sizeof created, "%Y-%m-%dT%H:%M:%SZ", &tm) == 0)
    snprintf(created, sizeof created, "unknown");
  fz_status st;
  if ((st = fz_h5_attr_string(f->file, "/", "fragzone_version", FZ_VERSION, err)) != FZ_OK ||
      (st = fz_h5_attr_string(f->file, "/", "config", config_text, err)) != FZ_OK ||
      (st = fz_h5_attr_string(f->file, "/", "created", created, err)) != FZ_OK ||
      (st = fz_h5_attr_string(f->file, "/", "command", command, err)) != FZ_OK)
    return st;
  return FZ_OK;
}

/*
 * config.c -- scenario files: libconfig parsing, command-line overrides and the
 * accessors; the schema check is config_check.c, the key tables schema_*.c, the
 * physics structs build_*.c.
 *
 * Order of work in fz_config_load_schema:
 *   1. read the file (libconfig, @include relative to the file's directory);
 *   2. apply the overrides, each replacing one key (creating its group);
 *   3. serialise the tree (the `config` attribute of every output file);
 *   4. check every setting against the schema (unknown groups and keys,
 *      types, element counts, ranges, required and mutually exclusive keys).
 * Only a config that passed 4 is handed out, so the builders read values
 * without re-checking them.
 */
#include "config_internal.h"
#include "infile.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ------------------------------------------------------------------ */
/* Small helpers                                                       */
/* ------------------------------------------------------------------ */

static char *dup_str(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d)
    memcpy(d, s, n);
  return d;
}

/* "segments.[2].x0" -> "segments.x0": the elements of a list of groups share the
 * keys of their list, so the schema names them once. */
static void schema_path(const char *path, char *buf, size_t size) {
  size_t j = 0;
  for (const char *p = path; *p && j + 1 < size;) {
    if (p[0] == '.' && p[1] == '[') {
      const char *q = strchr(p, ']');
      if (q) {
        p = q + 1;
        continue;
      }
    }
    buf[j++] = *p++;
  }
  buf[j] = '\0';
}

const fz_cfg_key *fz_cfg_find_key(const fz_config *c, const char *path) {
  char norm[PATH_MAX_LEN * 2];
  schema_path(path, norm, sizeof norm);
  for (int i = 0; i < c->n_schemas; i++)
    for (const fz_cfg_key *k = c->schemas[i]; k->path; k++)
      if (strcmp(k->path, norm) == 0)
        return k;
  return NULL;
}

size_t fz_cfg_group_len(const char *path) {
  const char *dot = strchr(path, '.');
  return dot ? (size_t)(dot - path) : strlen(path);
}

int fz_cfg_group_known(const fz_config *c, const char *name) {
  size_t n = strlen(name);
  for (int i = 0; i < c->n_schemas; i++)
    for (const fz_cfg_key *k = c->schemas[i]; k->path; k++)
      if (fz_cfg_group_len(k->path) == n && strncmp(k->path, name, n) == 0)
        return 1;
  return 0;
}

/* Whether name is already one of the comma-separated words of list. */
static int listed(const char *list, const char *name) {
  size_t n = strlen(name);
  for (const char *p = list; (p = strstr(p, name)) != NULL; p++)
    if ((p == list || p[-1] == ' ') && (p[n] == ',' || p[n] == '\0'))
      return 1;
  return 0;
}

void fz_cfg_list_names(const fz_config *c, const char *group, char *buf, size_t size) {
  size_t used = 0;
  buf[0] = '\0';
  for (int i = 0; i < c->n_schemas; i++)
    for (const fz_cfg_key *k = c->schemas[i]; k->path; k++) {
      size_t gl = fz_cfg_group_len(k->path);
      char name[PATH_MAX_LEN];
      if (group) {
        if (gl != strlen(group) || strncmp(k->path, group, gl) != 0 || k->path[gl] != '.')
          continue;
        snprintf(name, sizeof name, "%s", k->path + gl + 1);
      } else {
        snprintf(name, sizeof name, "%.*s", (int)gl, k->path);
        if (listed(buf, name)) /* one entry per group, not per key */
          continue;
      }
      int w = snprintf(buf + used, size - used, "%s%s", used ? ", " : "", name);
      if (w < 0 || (size_t)w >= size - used)
        return;
      used += (size_t)w;
    }
}

const char *fz_cfg_origin_of(const fz_config *c, const char *path) {
  /* the last override of a path is the one in effect */
  for (int i = c->n_origins - 1; i >= 0; i--)
    if (strcmp(c->origins[i].path, path) == 0)
      return c->origins[i].origin;
  return NULL;
}

void fz_cfg_where_setting(const fz_config *c, const char *path, const config_setting_t *s,
                          char *buf, size_t size) {
  const char *o = path ? fz_cfg_origin_of(c, path) : NULL;
  if (o) {
    snprintf(buf, size, "%s", o);
    return;
  }
  const char *file = c->path;
  int line = s ? (int)config_setting_source_line(s) : 0;
  if (line > 0 && line <= c->n_lines) { /* a line of the expanded text: its file and line */
    file = c->files[c->lines[line - 1].file];
    line = c->lines[line - 1].line;
  }
  if (line > 0)
    snprintf(buf, size, "%s:%d", file, line);
  else
    snprintf(buf, size, "%s", file);
}

void fz_config_where(const fz_config *c, const char *path, char *buf, size_t size) {
  fz_cfg_where_setting(c, path, config_lookup(&c->lc, path), buf, size);
}
const fz_cfg_key *fz_cfg_group_list_key(const fz_config *c, const char *name) {
  const fz_cfg_key *k = fz_cfg_find_key(c, name);
  return k && k->type == FZ_CFG_GROUP_LIST ? k : NULL;
}

/* ------------------------------------------------------------------ */
/* Overrides                                                           */
/* ------------------------------------------------------------------ */

fz_status fz_override_parse(const char *arg, char *buf, size_t bufsize, fz_override *out,
                            fz_error *err) {
  const char *eq = strchr(arg, '=');
  if (!eq || eq == arg)
    return fz_error_set(err, FZ_EINPUT,
                        "--set %s: expected group.key=value (e.g. --set launch.speed=800)", arg);
  size_t n = (size_t)(eq - arg);
  if (n >= bufsize)
    return fz_error_set(err, FZ_EINPUT, "--set %s: key too long", arg);
  /* One line only: a value with a line break could smuggle a libconfig @include directive,
   * which libconfig 1.5 follows (and which exits the process when it names a directory). */
  if (strpbrk(eq + 1, "\n\r"))
    return fz_error_set(err, FZ_EINPUT, "--set %.*s: the value must be on one line", (int)n, arg);
  memcpy(buf, arg, n);
  buf[n] = '\0';
  out->path = buf;
  out->value = eq + 1;
  out->origin = NULL;
  return FZ_OK;
}

/* Deep copy of src as member `name` of parent (name NULL inside arrays and lists). */
static int copy_setting(config_setting_t *parent, const char *name, const config_setting_t *src) {
  int t = config_setting_type(src);
  config_setting_t *d = config_setting_add(parent, name, t);
  if (!d)
    return 0;
  switch (t) {
  case CONFIG_TYPE_INT:
    return config_setting_set_int(d, config_setting_get_int(src)) == CONFIG_TRUE;
  case CONFIG_TYPE_INT64:
    return config_setting_set_int64(d, config_setting_get_int64(src)) == CONFIG_TRUE;
  case CONFIG_TYPE_FLOAT:
    return config_setting_set_float(d, config_setting_get_float(src)) == CONFIG_TRUE;
  case CONFIG_TYPE_STRING:
    return config_setting_set_string(d, config_setting_get_string(src)) == CONFIG_TRUE;
  case CONFIG_TYPE_BOOL:
    return config_setting_set_bool(d, config_setting_get_bool(src)) == CONFIG_TRUE;
  case CONFIG_TYPE_ARRAY:
  case CONFIG_TYPE_LIST:
  case CONFIG_TYPE_GROUP: {
    int n = config_setting_length(src);
    for (int i = 0; i < n; i++) {
      const config_setting_t *e = config_setting_get_elem(src, (unsigned)i);
      if (!copy_setting(d, t == CONFIG_TYPE_GROUP ? config_setting_name(e) : NULL, e))
        return 0;
    }
    return 1;
  }
  default:
    return 0;
  }
}

/* ------------------------------------------------------------------ */
/* Reading the file and its @includes                                  */
/* ------------------------------------------------------------------ */

/* libconfig 1.5 follows `@include "name"` itself, always below the include directory (an
 * absolute name became "dir//name" and failed), reads the file with fopen (a FIFO blocks, a
 * device never ends) and calls exit() from its scanner when the name is a directory. So the
 * includes are expanded here: every line libconfig would take for one (`@include "name"` at
 * the start of a line) is replaced by the file's own expanded text, read like the config
 * (infile.h); a relative name is taken from the including file's directory (docs/config.md),
 * an absolute one as it is. libconfig then parses the one text, with no include left in it, and
 * each of its lines is mapped back to its file and line for messages. */

#define INCLUDE_DEPTH 10

static fz_status add_file(fz_config *c, const char *name, int *index) {
  char **grown = realloc(c->files, (size_t)(c->n_files + 1) * sizeof *grown);
  if (!grown)
    return FZ_ENOMEM;
  c->files = grown;
  if (!(c->files[c->n_files] = dup_str(name)))
    return FZ_ENOMEM;
  *index = c->n_files++;
  return FZ_OK;
}

/* Append len bytes of one line (its '\n' added) from line `line` of file `file` to out. */
static fz_status add_line(fz_config *c, FILE *out, const char *text, size_t len, int file,
                          int line) {
  if (c->n_lines == c->cap_lines) {
    const int cap = c->cap_lines ? 2 * c->cap_lines : 256;
    line_origin *grown = realloc(c->lines, (size_t)cap * sizeof *grown);
    if (!grown)
      return FZ_ENOMEM;
    c->lines = grown;
    c->cap_lines = cap;
  }
  c->lines[c->n_lines++] = (line_origin){file, line};
  if (fwrite(text, 1, len, out) != len || fputc('\n', out) == EOF)
    return FZ_ENOMEM;
  return FZ_OK;
}

/* The include's name when line (len bytes, no '\n') is an @include libconfig would follow:
 * 1, name into buf; 0 for any other line; -1 for an @include without a quoted name. *rest
 * points after the closing quote (libconfig reads on there after the included text). */
static int include_name(const char *line, size_t len, char *buf, size_t size, const char **rest) {
  const char *p = line, *end = line + len;
  while (p < end && (*p == ' ' || *p == '\t'))
    p++;
  if ((size_t)(end - p) < 8 || strncmp(p, "@include", 8) != 0)
    return 0;
  p += 8;
  if (p == end || (*p != ' ' && *p != '\t'))
    return 0; /* not libconfig's @include: its parser reports the line */
  while (p < end && (*p == ' ' || *p == '\t'))
    p++;
  const char *q = p < end && *p == '"' ? memchr(p + 1, '"', (size_t)(end - p - 1)) : NULL;
  if (!q)
    return p < end && *p == '"' ? -1 : 0;
  snprintf(buf, size, "%.*s", (int)(q - p - 1), p + 1);
  *rest = q + 1;
  return 1;
}

/* The included file files[index] in the inputs a resume compares, keyed by its place in the
 * config ("@include 1" is the first read), not by a path that depends on the working
 * directory. */
static fz_status note_include(fz_config *c, int index, const char *text, size_t n) {
  char key[32];
  snprintf(key, sizeof key, "@include %d", index);
  return fz_infile_note(&c->inputs, key, "included file", c->files[index], text, n);
}

/* Expand text (the contents of files[file]) into out, following its includes. */
static fz_status expand(fz_config *c, FILE *out, const char *text, int file, int depth,
                        fz_error *err) {
  int lineno = 0;
  for (const char *p = text; *p;) {
    const char *nl = strchr(p, '\n');
    const size_t len = nl ? (size_t)(nl - p) : strlen(p);
    lineno++;
    char name[2048];
    const char *rest = NULL;
    const int inc = include_name(p, len, name, sizeof name, &rest);
    const char *where = c->files[file];
    fz_status st = FZ_OK;
    if (inc < 0) {
      st = fz_error_set(err, FZ_EINPUT,
                        "%s:%d: @include needs the file's name in double "
                        "quotes on its line, like @include \"common.cfg\"",
                        where, lineno);
    } else if (inc == 0) {
      st = add_line(c, out, p, len, file, lineno);
      if (st == FZ_ENOMEM)
        st = fz_error_set(err, FZ_ENOMEM, "out of memory reading %s", where);
    } else if (depth >= INCLUDE_DEPTH) {
      st = fz_error_set(err, FZ_EINPUT, "%s:%d: @include nested more than %d deep", where, lineno,
                        INCLUDE_DEPTH);
    } else {
      /* relative to the including file's directory (the config's own for index 0: "." for
       * standard input) */
      char full[8192], from[4096];
      snprintf(from, sizeof from, "%s", file == 0 ? c->dir : c->files[file]);
      char *slash = file == 0 ? NULL : strrchr(from, '/');
      if (slash)
        slash[slash == from ? 1 : 0] = '\0';
      else if (file != 0)
        snprintf(from, sizeof from, ".");
      if (name[0] == '/')
        snprintf(full, sizeof full, "%s", name);
      else
        snprintf(full, sizeof full, "%s/%s", from, name);
      char *inner = NULL;
      size_t n = 0;
      fz_error ierr;
      int index = 0;
      if ((st = fz_infile_read(full, "config file", FZ_INFILE_MAX, &inner, &n, &ierr)) != FZ_OK)
        fz_error_set(err, st, "%s:%d: @include \"%s\": %s", where, lineno, name, ierr.msg);
      else if (add_file(c, full, &index) != FZ_OK || note_include(c, index, inner, n) != FZ_OK)
        st = fz_error_set(err, FZ_ENOMEM, "out of memory reading %s", full);
      else if ((st = expand(c, out, inner, index, depth + 1, err)) == FZ_OK) {
        /* libconfig reads on after the closing quote: keep the rest of the line */
        const size_t left = len - (size_t)(rest - p);
        if (left && (st = add_line(c, out, rest, left, file, lineno)) != FZ_OK)
          st = fz_error_set(err, FZ_ENOMEM, "out of memory reading %s", where);
      }
      free(inner);
    }
    if (st != FZ_OK)
      return st;
    p += len + (nl ? 1 : 0);
  }
  return FZ_OK;
}

/* ------------------------------------------------------------------ */
/* Integers at 64 bits                                                 */
/* ------------------------------------------------------------------ */

/* libconfig 1.5 reads an integer literal without the L suffix into 32 bits, wrapping it
 * silently (samples = 4294967696 became 400, 18446744073709551616 became -1). So before it
 * parses a text, every integer literal outside strings and comments that does not fit in 32
 * bits gets the suffix L (read at 64 bits), and one that does not fit in 64 bits becomes a
 * real (".0" appended), which the range checks then refuse with the number as written. Only
 * characters are added, never lines, so line numbers stay. A hexadecimal literal beyond 32
 * bits is written out in decimal. */
static char *widen_integers(const char *in) {
  const size_t n = strlen(in);
  char *out = malloc(3 * n + 64); /* a hex literal of k digits is at most 1.3 k decimals + 2 */
  if (!out)
    return NULL;
  size_t o = 0;
  for (const char *p = in; *p;) {
    if (*p == '"') { /* a string, with its escapes */
      out[o++] = *p++;
      while (*p && *p != '"') {
        if (*p == '\\' && p[1])
          out[o++] = *p++;
        out[o++] = *p++;
      }
      if (*p)
        out[o++] = *p++;
    } else if (*p == '#' || (p[0] == '/' && p[1] == '/')) { /* a comment to the end of line */
      while (*p && *p != '\n')
        out[o++] = *p++;
    } else if (p[0] == '/' && p[1] == '*') {
      const char *e = strstr(p + 2, "*/");
      const size_t len = e ? (size_t)(e + 2 - p) : strlen(p);
      memcpy(out + o, p, len);
      o += len;
      p += len;
    } else if (isalpha((unsigned char)*p) || *p == '_' || *p == '*') { /* a name or a word */
      while (isalnum((unsigned char)*p) || *p == '_' || *p == '*' || *p == '-')
        out[o++] = *p++;
    } else if (isdigit((unsigned char)*p) ||
               ((*p == '-' || *p == '+') && isdigit((unsigned char)p[1]))) {
      const char *start = p;
      if (*p == '-' || *p == '+')
        p++;
      int hex = p[0] == '0' && (p[1] == 'x' || p[1] == 'X'), real = 0;
      if (hex) {
        p += 2;
        while (isxdigit((unsigned char)*p))
          p++;
      } else {
        while (isdigit((unsigned char)*p))
          p++;
        if (*p == '.') {
          real = 1;
          p++;
          while (isdigit((unsigned char)*p))
            p++;
        }
        if ((*p == 'e' || *p == 'E') &&
            (isdigit((unsigned char)p[1]) ||
             ((p[1] == '-' || p[1] == '+') && isdigit((unsigned char)p[2])))) {
          real = 1;
          p += 2;
          while (isdigit((unsigned char)*p))
            p++;
        }
      }
      const size_t len = (size_t)(p - start);
      if (real || *p == 'L' || isalpha((unsigned char)*p) || *p == '_') {
        memcpy(out + o, start, len); /* a real, a 64-bit literal, or not a number at all */
        o += len;
        continue;
      }
      char lit[512];
      snprintf(lit, sizeof lit, "%.*s", (int)(len < sizeof lit ? len : sizeof lit - 1), start);
      errno = 0;
      char *end;
      const long long v = hex ? (long long)strtoull(lit, &end, 16) : strtoll(lit, &end, 10);
      const int overflow = errno == ERANGE || (hex && strtoull(lit, NULL, 16) > LLONG_MAX);
      if (!overflow && v >= INT_MIN && v <= INT_MAX) {
        memcpy(out + o, start, len);
        o += len;
      } else if (!overflow && hex) {
        o += (size_t)sprintf(out + o, "%lldL", v);
      } else if (!overflow) {
        memcpy(out + o, start, len);
        o += len;
        out[o++] = 'L';
      } else if (!hex) {
        memcpy(out + o, start, len);
        o += len;
        o += (size_t)sprintf(out + o, ".0");
      } else {
        o += (size_t)sprintf(out + o, "%.17g", (double)strtoull(lit, NULL, 16));
      }
    } else {
      out[o++] = *p++;
    }
  }
  out[o] = '\0';
  return out;
}

/* Read path ("-": standard input) and its includes into one text (malloc'd). */
static fz_status read_config_text(fz_config *c, const char *path, char **out, fz_error *err) {
  char *text = NULL;
  size_t n = 0, size = 0;
  int index = 0;
  fz_status st = fz_infile_read(path, "config file", FZ_INFILE_MAX, &text, &n, err);
  if (st != FZ_OK)
    return st;
  FILE *f = open_memstream(out, &size);
  if (!f || add_file(c, c->path, &index) != FZ_OK)
    st = fz_error_set(err, FZ_ENOMEM, "out of memory reading %s", c->path);
  else
    st = expand(c, f, text, index, 0, err);
  free(text);
  if (f && fclose(f) != 0 && st == FZ_OK)
    st = fz_error_set(err, FZ_ENOMEM, "out of memory reading %s", c->path);
  if (st == FZ_OK && size > FZ_INFILE_MAX)
    st = fz_error_set(err, FZ_EINPUT, "%s: more than %zu MiB with its @includes", c->path,
                      FZ_INFILE_MAX >> 20);
  if (st != FZ_OK) {
    free(*out);
    *out = NULL;
  }
  return st;
}

/* Parse override text as one libconfig value into tmp ("v"). A value that is
 * not libconfig syntax is taken as a bare string, so --set aero.model=newtonian
 * works without shell-quoted double quotes. */
static const config_setting_t *parse_value(config_t *tmp, const char *text) {
  size_t n = strlen(text);
  char *doc = malloc(2 * n + 16);
  if (!doc)
    return NULL;
  const config_setting_t *v = NULL;
  /* 1: as written; 2: [..] as a list (..), since libconfig arrays refuse mixed
   * integers and reals like [10, 6, 4.5]; 3: a bare comma list; 4: a string. */
  for (int attempt = 0; attempt < 4 && !v; attempt++) {
    if (attempt == 0)
      snprintf(doc, 2 * n + 16, "v = %s;", text);
    else if (attempt == 1) {
      if (n < 2 || text[0] != '[' || text[n - 1] != ']')
        continue;
      snprintf(doc, 2 * n + 16, "v = (%.*s);", (int)(n - 2), text + 1);
    } else if (attempt == 2) {
      if (!strchr(text, ',') || strchr(text, '[') || strchr(text, '('))
        continue;
      snprintf(doc, 2 * n + 16, "v = (%s);", text);
    } else {
      char *p = doc + sprintf(doc, "v = \"");
      for (const char *q = text; *q; q++) {
        if (*q == '"' || *q == '\\')
          *p++ = '\\';
        *p++ = *q;
      }
      strcpy(p, "\";");
    }
    config_destroy(tmp);
    config_init(tmp);
    config_set_options(tmp, CONFIG_OPTION_AUTOCONVERT);
    char *wide = widen_integers(doc); /* 64-bit integers, as in a file */
    if (wide && config_read_string(tmp, wide) == CONFIG_TRUE &&
        config_setting_length(config_root_setting(tmp)) == 1)
      v = config_lookup(tmp, "v");
    free(wide);
  }
  free(doc);
  return v;
}

static fz_status add_origin(fz_config *c, const char *path, const char *origin, const char *value) {
  origin_entry *o = realloc(c->origins, (size_t)(c->n_origins + 1) * sizeof *o);
  if (!o)
    return FZ_ENOMEM;
  c->origins = o;
  snprintf(o[c->n_origins].path, sizeof o[c->n_origins].path, "%s", path);
  o[c->n_origins].origin = dup_str(origin);
  o[c->n_origins].value = dup_str(value);
  c->n_origins++; /* freed with the config, whole or not */
  if (!o[c->n_origins - 1].origin || !o[c->n_origins - 1].value)
    return FZ_ENOMEM;
  return FZ_OK;
}

static fz_status apply_override(fz_config *c, const fz_override *ov, fz_error *err) {
  char origin[512], allowed[1024];
  if (ov->origin)
    snprintf(origin, sizeof origin, "%s", ov->origin);
  else
    snprintf(origin, sizeof origin, "--set %s=%s", ov->path, ov->value);
  const fz_cfg_key *k = fz_cfg_find_key(c, ov->path);
  size_t gl = fz_cfg_group_len(ov->path);
  char group[PATH_MAX_LEN];
  snprintf(group, sizeof group, "%.*s", (int)gl, ov->path);
  if (!k) {
    if (!fz_cfg_group_known(c, group)) {
      fz_cfg_list_names(c, NULL, allowed, sizeof allowed);
      return fz_error_set(err, FZ_EINPUT, "%s: unknown key '%s' (allowed groups: %s)", origin,
                          ov->path, allowed);
    }
    fz_cfg_list_names(c, group, allowed, sizeof allowed);
    return fz_error_set(err, FZ_EINPUT, "%s: unknown key '%s' (allowed in %s: %s)", origin,
                        ov->path, group, allowed);
  }
  if (k->type == FZ_CFG_GROUP_LIST)
    return fz_error_set(err, FZ_EINPUT,
                        "%s: %s is a list of groups: set one key of one element, e.g. "
                        "--set %s.[0].KEY=VALUE",
                        origin, ov->path, ov->path);
  const int in_list = fz_cfg_group_list_key(c, group) != NULL;
  if (in_list && strncmp(ov->path + gl, ".[", 2) != 0)
    return fz_error_set(err, FZ_EINPUT, "%s: %s: name the element of the list %s, e.g. %s.[0].%s",
                        origin, ov->path, group, group, ov->path + gl + 1);
  config_t tmp;
  config_init(&tmp);
  const config_setting_t *v = parse_value(&tmp, ov->value);
  if (!v) {
    config_destroy(&tmp);
    return fz_error_set(err, FZ_EINPUT, "%s: cannot read the value '%s'", origin, ov->value);
  }
  config_setting_t *root = config_root_setting(&c->lc);
  config_setting_t *g;
  const char *key;
  if (in_list) {
    /* "segments.[1].t_wall": the element must exist (a list is not grown by --set) */
    const char *last = strrchr(ov->path, '.');
    char parent[PATH_MAX_LEN];
    snprintf(parent, sizeof parent, "%.*s", (int)(last - ov->path), ov->path);
    g = config_lookup(&c->lc, parent);
    key = last + 1;
    if (!g || config_setting_type(g) != CONFIG_TYPE_GROUP) {
      config_destroy(&tmp);
      return fz_error_set(err, FZ_EINPUT, "%s: the config has no element %s (%s has %d)", origin,
                          parent, group, fz_config_list_length(c, group));
    }
  } else {
    g = config_setting_get_member(root, group);
    if (!g)
      g = config_setting_add(root, group, CONFIG_TYPE_GROUP);
    if (!g || config_setting_type(g) != CONFIG_TYPE_GROUP) {
      config_destroy(&tmp);
      return fz_error_set(err, FZ_EINPUT, "%s: %s in the config file is not a group", origin,
                          group);
    }
    key = ov->path + gl + 1;
  }
  if (config_setting_get_member(g, key))
    config_setting_remove(g, key);
  /* setting one of an exclusive pair replaces the other, so that
   * --set launch.omega_rev_s=[0,0,50] works on a file that gives omega */
  if (k->exclusive && strncmp(k->exclusive, ov->path, gl + 1) == 0 &&
      config_setting_get_member(g, k->exclusive + gl + 1))
    config_setting_remove(g, k->exclusive + gl + 1);
  int ok = copy_setting(g, key, v);
  config_destroy(&tmp);
  if (!ok)
    return fz_error_set(err, FZ_EINPUT, "%s: cannot store the value '%s'", origin, ov->value);
  if (add_origin(c, ov->path, origin, ov->value) != FZ_OK)
    return fz_error_set(err, FZ_ENOMEM, "out of memory");
  return FZ_OK;
}

/* ------------------------------------------------------------------ */
/* Loading                                                             */
/* ------------------------------------------------------------------ */

static fz_status serialise(fz_config *c, fz_error *err) {
  size_t size = 0;
  FILE *f = open_memstream(&c->text, &size);
  if (!f)
    return fz_error_set(err, FZ_ENOMEM, "cannot serialise the config: %s", strerror(errno));
  config_write(&c->lc, f);
  if (fclose(f) != 0 || !c->text)
    return fz_error_set(err, FZ_ENOMEM, "cannot serialise the config");
  return FZ_OK;
}

fz_status fz_config_load_schema(const char *path, const fz_cfg_key *const *schemas,
                                const fz_override *ov, int n, fz_config **out, fz_error *err) {
  *out = NULL;
  fz_config *c = calloc(1, sizeof *c);
  if (!c)
    return fz_error_set(err, FZ_ENOMEM, "out of memory");
  config_init(&c->lc);
  config_set_options(&c->lc, config_get_options(&c->lc) | CONFIG_OPTION_AUTOCONVERT);
  for (; schemas[c->n_schemas] && c->n_schemas < MAX_SCHEMAS; c->n_schemas++)
    c->schemas[c->n_schemas] = schemas[c->n_schemas];
  const int is_stdin = strcmp(path, "-") == 0;
  c->path = dup_str(fz_infile_label(path));
  c->dir = dup_str(is_stdin ? "." : path);
  fz_status st = FZ_OK;
  char *text = NULL;
  if (!c->path || !c->dir) {
    st = fz_error_set(err, FZ_ENOMEM, "out of memory");
    goto fail;
  }
  char *slash = is_stdin ? NULL : strrchr(c->dir, '/');
  if (slash)
    slash[slash == c->dir ? 1 : 0] = '\0';
  else
    strcpy(c->dir, ".");
  if ((st = read_config_text(c, path, &text, err)) != FZ_OK)
    goto fail;
  c->source = text;
  char *wide = widen_integers(text);
  if (!wide) {
    st = fz_error_set(err, FZ_ENOMEM, "out of memory");
    goto fail;
  }
  const int parsed = config_read_string(&c->lc, wide) == CONFIG_TRUE;
  free(wide);
  if (!parsed) {
    const char *etext = config_error_text(&c->lc);
    int line = config_error_line(&c->lc);
    const char *file = c->path;
    if (line > 0 && line <= c->n_lines) {
      file = c->files[c->lines[line - 1].file];
      line = c->lines[line - 1].line;
    }
    /* libconfig's own words; the array rule surprises people, so say how to satisfy it */
    st = fz_error_set(err, FZ_EINPUT, "%s:%d: %s%s", file, line, etext ? etext : "syntax error",
                      etext && strstr(etext, "mismatched element type")
                          ? " (an array [...] must be all integers or all reals: write 10.0 "
                            "for 10, or use a list (...))"
                          : "");
    goto fail;
  }
  for (int i = 0; i < n; i++)
    if ((st = apply_override(c, &ov[i], err)) != FZ_OK)
      goto fail;
  if ((st = serialise(c, err)) != FZ_OK || (st = fz_cfg_check_tree(c, err)) != FZ_OK)
    goto fail;
  *out = c;
  return FZ_OK;
fail:
  fz_config_free(c);
  return st;
}

fz_status fz_config_load(const char *path, const fz_override *ov, int n, fz_config **out,
                         fz_error *err) {
  const fz_cfg_key *const schemas[] = {fz_cfg_schema_flight, NULL};
  return fz_config_load_schema(path, schemas, ov, n, out, err);
}

void fz_config_free(fz_config *c) {
  if (!c)
    return;
  config_destroy(&c->lc);
  for (int i = 0; i < c->n_origins; i++) {
    free(c->origins[i].origin);
    free(c->origins[i].value);
  }
  free(c->origins);
  free(c->path);
  free(c->dir);
  free(c->text);
  free(c->source);
  free(c->inputs);
  for (int i = 0; i < c->n_files; i++)
    free(c->files[i]);
  free(c->files);
  free(c->lines);
  free(c);
}

const char *fz_config_path(const fz_config *c) {
  return c->path;
}
const char *fz_config_text(const fz_config *c) {
  return c->text;
}
const char *fz_config_inputs(const fz_config *c) {
  return c->inputs ? c->inputs : "";
}
int fz_config_has(const fz_config *c, const char *path) {
  return config_lookup(&c->lc, path) != NULL;
}

/* ------------------------------------------------------------------ */
/* Accessors                                                           */
/* ------------------------------------------------------------------ */

int fz_config_get_real(const fz_config *c, const char *path, double *out) {
  const config_setting_t *s = config_lookup(&c->lc, path);
  if (s) {
    *out = config_setting_get_float(s);
    return 1;
  }
  const fz_cfg_key *k = fz_cfg_find_key(c, path);
  if (k && k->n_def >= 1) {
    *out = k->def[0];
    return 1;
  }
  return 0;
}

int fz_config_get_int(const fz_config *c, const char *path, long *out) {
  const config_setting_t *s = config_lookup(&c->lc, path);
  if (s &&
      (config_setting_type(s) == CONFIG_TYPE_INT || config_setting_type(s) == CONFIG_TYPE_INT64)) {
    *out = (long)config_setting_get_int64(s); /* every bit (long is 64 bits here) */
    return 1;
  }
  double x; /* a real that passed the integer and range checks, or a default */
  if (!fz_config_get_real(c, path, &x))
    return 0;
  *out = (long)x;
  return 1;
}

int fz_config_get_bool(const fz_config *c, const char *path, int *out) {
  const config_setting_t *s = config_lookup(&c->lc, path);
  if (s) {
    *out = config_setting_get_bool(s);
    return 1;
  }
  const fz_cfg_key *k = fz_cfg_find_key(c, path);
  if (k && k->n_def >= 1) {
    *out = k->def[0] != 0.0;
    return 1;
  }
  return 0;
}

int fz_config_get_string(const fz_config *c, const char *path, const char **out) {
  const config_setting_t *s = config_lookup(&c->lc, path);
  if (s) {
    *out = config_setting_get_string(s);
    return *out != NULL;
  }
  const fz_cfg_key *k = fz_cfg_find_key(c, path);
  if (k && k->type == FZ_CFG_STRING && k->n_def >= 1 && k->def_str) {
    *out = k->def_str;
    return 1;
  }
  return 0;
}

int fz_config_get_vec(const fz_config *c, const char *path, double *out, int max, int *n) {
  const config_setting_t *s = config_lookup(&c->lc, path);
  *n = 0;
  if (s) {
    int len = config_setting_length(s);
    for (int i = 0; i < len && i < max; i++)
      out[(*n)++] = config_setting_get_float_elem(s, i);
    return 1;
  }
  const fz_cfg_key *k = fz_cfg_find_key(c, path);
  if (k && k->n_def >= 1) {
    for (int i = 0; i < k->n_def && i < max; i++)
      out[(*n)++] = k->def[i];
    return 1;
  }
  return 0;
}

int fz_config_list_length(const fz_config *c, const char *path) {
  const config_setting_t *s = config_lookup(&c->lc, path);
  return s ? config_setting_length(s) : 0;
}

/* libconfig text of one value, re-readable by parse_value. */
static int value_text(const config_setting_t *s, char *buf, size_t size) {
  int w = 0;
  switch (config_setting_type(s)) {
  case CONFIG_TYPE_INT:
    return snprintf(buf, size, "%d", config_setting_get_int(s));
  case CONFIG_TYPE_INT64:
    return snprintf(buf, size, "%lldL", config_setting_get_int64(s));
  case CONFIG_TYPE_FLOAT: {
    /* %.17g round-trips; keep a '.' so the value stays a float in libconfig */
    w = snprintf(buf, size, "%.17g", config_setting_get_float(s));
    if (w > 0 && (size_t)w < size && !strpbrk(buf, ".eEn"))
      w += snprintf(buf + w, size - (size_t)w, ".0");
    return w;
  }
  case CONFIG_TYPE_BOOL:
    return snprintf(buf, size, "%s", config_setting_get_bool(s) ? "true" : "false");
  case CONFIG_TYPE_STRING: {
    const char *v = config_setting_get_string(s);
    size_t used = 0;
    if (size < 3)
      return -1;
    buf[used++] = '"';
    for (; *v && used + 3 < size; v++) {
      if (*v == '"' || *v == '\\')
        buf[used++] = '\\';
      buf[used++] = *v;
    }
    if (*v)
      return -1;
    buf[used++] = '"';
    buf[used] = '\0';
    return (int)used;
  }
  case CONFIG_TYPE_ARRAY:
  case CONFIG_TYPE_LIST: {
    int list = config_setting_type(s) == CONFIG_TYPE_LIST;
    size_t used = 0;
    int n = config_setting_length(s);
    w = snprintf(buf, size, "%c", list ? '(' : '[');
    if (w < 0 || (size_t)w >= size)
      return -1;
    used = (size_t)w;
    for (int i = 0; i < n; i++) {
      if (i) {
        if (used + 2 >= size)
          return -1;
        buf[used++] = ',';
        buf[used++] = ' ';
      }
      w = value_text(config_setting_get_elem(s, (unsigned)i), buf + used, size - used);
      if (w < 0 || (size_t)w >= size - used)
        return -1;
      used += (size_t)w;
    }
    if (used + 2 > size)
      return -1;
    buf[used++] = list ? ')' : ']';
    buf[used] = '\0';
    return (int)used;
  }
  default:
    return -1;
  }
}

fz_status fz_config_list_text(const fz_config *c, const char *path, int i, char *buf, size_t size,
                              fz_error *err) {
  const config_setting_t *s = config_lookup(&c->lc, path);
  const config_setting_t *e = s ? config_setting_get_elem(s, (unsigned)i) : NULL;
  char where[512];
  fz_config_where(c, path, where, sizeof where);
  if (!e)
    return fz_error_set(err, FZ_EINTERNAL, "%s: %s has no element %d", where, path, i);
  int w = value_text(e, buf, size);
  if (w < 0 || (size_t)w >= size)
    return fz_error_set(err, FZ_EINPUT, "%s: %s[%d]: value too long (limit %zu characters)", where,
                        path, i, size - 1);
  return FZ_OK;
}

/* ------------------------------------------------------------------ */
/* Numbers as written                                                  */
/* ------------------------------------------------------------------ */

void fz_cfg_number_text(double x, char *buf, size_t size) {
  for (int prec = 6; prec <= 17; prec++) {
    snprintf(buf, size, "%.*g", prec, x);
    if (strtod(buf, NULL) == x)
      return;
  }
}

/* The literal after "name =" (or ':') on line `line` (1-based) of text, into buf. */
static int literal_on_line(const char *text, int line, const char *name, char *buf, size_t size) {
  const char *p = text;
  for (int i = 1; i < line && p; i++) {
    p = strchr(p, '\n');
    if (p)
      p++;
  }
  if (!p)
    return 0;
  const char *end = strchr(p, '\n');
  const size_t len = end ? (size_t)(end - p) : strlen(p), nl = strlen(name);
  for (const char *q = p; q + nl <= p + len; q++) {
    if (strncmp(q, name, nl) != 0 || (q > p && (isalnum((unsigned char)q[-1]) || q[-1] == '_')))
      continue;
    const char *v = q + nl;
    while (v < p + len && (*v == ' ' || *v == '\t'))
      v++;
    if (v == p + len || (*v != '=' && *v != ':'))
      continue;
    v++;
    while (v < p + len && (*v == ' ' || *v == '\t'))
      v++;
    size_t k = 0;
    while (v + k < p + len && (isalnum((unsigned char)v[k]) || strchr(".+-", v[k])))
      k++;
    if (k == 0)
      return 0;
    snprintf(buf, size, "%.*s", (int)k, v);
    return 1;
  }
  return 0;
}

void fz_cfg_as_written(const fz_config *c, const char *path, const config_setting_t *s, char *buf,
                       size_t size) {
  const char *name = config_setting_name(s);
  for (int i = c->n_origins - 1; name && i >= 0; i--)
    if (strcmp(c->origins[i].path, path) == 0) {
      snprintf(buf, size, "%s", c->origins[i].value);
      return;
    }
  const int line = (int)config_setting_source_line(s);
  if (name && c->source && line > 0 && literal_on_line(c->source, line, name, buf, size))
    return;
  if (config_setting_type(s) == CONFIG_TYPE_INT || config_setting_type(s) == CONFIG_TYPE_INT64)
    snprintf(buf, size, "%lld", config_setting_get_int64(s));
  else
    fz_cfg_number_text(config_setting_get_float(s), buf, size);
}

/* ------------------------------------------------------------------ */
/* The settings in effect                                              */
/* ------------------------------------------------------------------ */

/* One given value in a single spelling: integers and reals by value (155, 155.0 and 155L
 * print alike: %.17g prints every integer below 1e17 in full), arrays and lists alike. */
static void resolved_value(FILE *f, const config_setting_t *s) {
  switch (config_setting_type(s)) {
  case CONFIG_TYPE_INT:
  case CONFIG_TYPE_INT64:
    fprintf(f, "%lld", config_setting_get_int64(s));
    break;
  case CONFIG_TYPE_FLOAT:
    fprintf(f, "%.17g", config_setting_get_float(s));
    break;
  case CONFIG_TYPE_BOOL:
    fputs(config_setting_get_bool(s) ? "true" : "false", f);
    break;
  case CONFIG_TYPE_STRING:
    fputc('"', f);
    for (const char *v = config_setting_get_string(s); *v; v++)
      fprintf(f, *v == '"' || *v == '\\' ? "\\%c" : "%c", *v);
    fputc('"', f);
    break;
  case CONFIG_TYPE_ARRAY:
  case CONFIG_TYPE_LIST: {
    const int n = config_setting_length(s);
    fputc('[', f);
    for (int i = 0; i < n; i++) {
      fputs(i ? ", " : "", f);
      resolved_value(f, config_setting_get_elem(s, (unsigned)i));
    }
    fputc(']', f);
    break;
  }
  default:
    fputs("(a group)", f);
  }
}

/* The schema default of k in the same spelling, or "(not set)" when it has none. */
static void resolved_default(FILE *f, const fz_cfg_key *k) {
  if (k->type == FZ_CFG_STRING && k->n_def >= 1 && k->def_str)
    fprintf(f, "\"%s\"", k->def_str);
  else if (k->n_def < 1)
    fputs("(not set)", f);
  else if (k->type == FZ_CFG_BOOL)
    fputs(k->def[0] != 0 ? "true" : "false", f);
  else if (k->type == FZ_CFG_VEC || k->type == FZ_CFG_IVEC) {
    fputc('[', f);
    for (int i = 0; i < k->n_def; i++)
      fprintf(f, "%s%.17g", i ? ", " : "", k->def[i]);
    fputc(']', f);
  } else
    fprintf(f, "%.17g", k->def[0]);
}

static int skipped(const char *path, const char *const *skip) {
  for (; skip && *skip; skip++)
    if (strcmp(*skip, path) == 0)
      return 1;
  return 0;
}

static void resolved_key(FILE *f, const fz_config *c, const fz_cfg_key *k, const char *path) {
  const config_setting_t *s = config_lookup(&c->lc, path);
  fprintf(f, "%s = ", path);
  if (s)
    resolved_value(f, s);
  else
    resolved_default(f, k);
  fputc('\n', f);
}

fz_status fz_config_resolved(const fz_config *c, const char *const *skip, char **out,
                             fz_error *err) {
  size_t size = 0;
  *out = NULL;
  FILE *f = open_memstream(out, &size);
  if (!f)
    return fz_error_set(err, FZ_ENOMEM, "out of memory");
  for (int t = 0; t < c->n_schemas; t++)
    for (const fz_cfg_key *k = c->schemas[t]; k->path; k++) {
      char group[PATH_MAX_LEN];
      snprintf(group, sizeof group, "%.*s", (int)fz_cfg_group_len(k->path), k->path);
      if (skipped(k->path, skip) ||
          (k->type != FZ_CFG_GROUP_LIST && fz_cfg_group_list_key(c, group)))
        continue; /* keys of list elements: with their element below */
      if (k->type != FZ_CFG_GROUP_LIST) {
        resolved_key(f, c, k, k->path);
        continue;
      }
      const int n = fz_config_list_length(c, k->path);
      fprintf(f, "%s = %d elements\n", k->path, n);
      const size_t gl = strlen(k->path);
      for (int i = 0; i < n; i++)
        for (int u = 0; u < c->n_schemas; u++)
          for (const fz_cfg_key *e = c->schemas[u]; e->path; e++) {
            if (strncmp(e->path, k->path, gl) != 0 || e->path[gl] != '.')
              continue;
            char path[PATH_MAX_LEN * 2];
            snprintf(path, sizeof path, "%s.[%d].%s", k->path, i, e->path + gl + 1);
            if (!skipped(path, skip))
              resolved_key(f, c, e, path);
          }
    }
  if (fclose(f) != 0 || !*out) {
    free(*out);
    *out = NULL;
    return fz_error_set(err, FZ_ENOMEM, "out of memory");
  }
  return FZ_OK;
}

void fz_config_resolve_file(const fz_config *c, const char *path, const char *name, char *buf,
                            size_t size) {
  /* a file's relative path is relative to the file; a --set one to the shell */
  if (name[0] == '/' || fz_cfg_origin_of(c, path))
    snprintf(buf, size, "%s", name);
  else
    snprintf(buf, size, "%s/%s", c->dir, name);
}

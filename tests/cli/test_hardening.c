/*
 * test_hardening.c -- the program is built with the usual hardening (Makefile, "hardening"):
 * a position-independent executable, full RELRO, the stack protector and glibc's fortified
 * calls. Each property is read from $FZ_PROG's ELF file (the program under test, as built by
 * make), with <elf.h>: the file type, the program headers, the dynamic section and the names
 * of the dynamic symbols it imports. A build without the flags fails each test.
 */
#include <criterion/criterion.h>

#include "fz_test.h"

#include <elf.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  unsigned char *b;
  size_t n;
  const Elf64_Ehdr *eh;
} elf_image;

static elf_image load_prog(void) {
  const char *prog = getenv("FZ_PROG");
  cr_assert_not_null(prog, "FZ_PROG is not set (run the tests with make test)");
  FILE *f = fopen(prog, "rb");
  cr_assert_not_null(f, "cannot open %s", prog);
  cr_assert_eq(fseek(f, 0, SEEK_END), 0);
  const long n = ftell(f);
  cr_assert_gt(n, (long)sizeof(Elf64_Ehdr));
  rewind(f);
  elf_image e = {.b = malloc((size_t)n), .n = (size_t)n};
  cr_assert_not_null(e.b);
  cr_assert_eq(fread(e.b, 1, e.n, f), e.n);
  fclose(f);
  e.eh = (const Elf64_Ehdr *)e.b;
  cr_assert(memcmp(e.eh->e_ident, ELFMAG, SELFMAG) == 0 && e.eh->e_ident[EI_CLASS] == ELFCLASS64,
            "%s is not a 64-bit ELF file", prog);
  cr_assert(e.eh->e_phoff + (size_t)e.eh->e_phnum * sizeof(Elf64_Phdr) <= e.n &&
            e.eh->e_shoff + (size_t)e.eh->e_shnum * sizeof(Elf64_Shdr) <= e.n);
  return e;
}

static const Elf64_Phdr *segment(const elf_image *e, Elf64_Word type) {
  const Elf64_Phdr *ph = (const Elf64_Phdr *)(e->b + e->eh->e_phoff);
  for (int i = 0; i < e->eh->e_phnum; i++)
    if (ph[i].p_type == type)
      return &ph[i];
  return NULL;
}

/* The value of tag in the dynamic section (0 when absent). */
static Elf64_Xword dynamic_value(const elf_image *e, Elf64_Sxword tag) {
  const Elf64_Phdr *d = segment(e, PT_DYNAMIC);
  cr_assert_not_null(d, "no dynamic section");
  cr_assert(d->p_offset + d->p_filesz <= e->n);
  const Elf64_Dyn *dyn = (const Elf64_Dyn *)(e->b + d->p_offset);
  for (size_t i = 0; i < d->p_filesz / sizeof *dyn && dyn[i].d_tag != DT_NULL; i++)
    if (dyn[i].d_tag == tag)
      return dyn[i].d_un.d_val;
  return 0;
}

/* Whether a dynamic symbol's name satisfies match (an imported libc function, say). */
static int has_dynamic_symbol(const elf_image *e, int (*match)(const char *)) {
  const Elf64_Shdr *sh = (const Elf64_Shdr *)(e->b + e->eh->e_shoff);
  for (int i = 0; i < e->eh->e_shnum; i++) {
    if (sh[i].sh_type != SHT_DYNSYM || sh[i].sh_link >= e->eh->e_shnum)
      continue;
    const Elf64_Shdr *strs = &sh[sh[i].sh_link];
    cr_assert(sh[i].sh_offset + sh[i].sh_size <= e->n && strs->sh_offset + strs->sh_size <= e->n);
    const Elf64_Sym *sym = (const Elf64_Sym *)(e->b + sh[i].sh_offset);
    for (size_t k = 0; k < sh[i].sh_size / sizeof *sym; k++)
      if (sym[k].st_name < strs->sh_size &&
          match((const char *)e->b + strs->sh_offset + sym[k].st_name))
        return 1;
  }
  return 0;
}

static int is_stack_chk_fail(const char *name) {
  return strcmp(name, "__stack_chk_fail") == 0;
}

/* glibc's checked variants: __snprintf_chk, __memcpy_chk, __fprintf_chk, ... */
static int is_fortified(const char *name) {
  const size_t n = strlen(name);
  return n > 6 && strncmp(name, "__", 2) == 0 && strcmp(name + n - 4, "_chk") == 0 &&
         !is_stack_chk_fail(name);
}

Test(hardening, program_is_a_position_independent_executable) {
  elf_image e = load_prog();
  /* a PIE is an ET_DYN object with an interpreter (a shared library has none) */
  cr_expect_eq(e.eh->e_type, ET_DYN, "e_type %d: not position-independent", e.eh->e_type);
  cr_expect_not_null(segment(&e, PT_INTERP), "no PT_INTERP: a shared object, not a program");
  free(e.b);
}

Test(hardening, program_has_full_relro) {
  elf_image e = load_prog();
  cr_expect_not_null(segment(&e, PT_GNU_RELRO), "no PT_GNU_RELRO segment (-z relro)");
  /* full RELRO: every relocation resolved at start-up (-z now), so the GOT can be read-only */
  const int now = (dynamic_value(&e, DT_FLAGS) & DF_BIND_NOW) != 0 ||
                  (dynamic_value(&e, DT_FLAGS_1) & DF_1_NOW) != 0 ||
                  dynamic_value(&e, DT_BIND_NOW) != 0;
  cr_expect(now, "no BIND_NOW flag: partial RELRO only (-z now missing)");
  free(e.b);
}

Test(hardening, program_is_built_with_the_stack_protector) {
  elf_image e = load_prog();
  cr_expect(has_dynamic_symbol(&e, is_stack_chk_fail),
            "the program does not call __stack_chk_fail: no -fstack-protector-strong");
  free(e.b);
}

Test(hardening, program_uses_glibc_fortified_calls) {
#if defined(__SANITIZE_ADDRESS__)
  cr_skip_test("_FORTIFY_SOURCE is left out under SAN=1 (AddressSanitizer checks the calls)");
#endif
  elf_image e = load_prog();
  cr_expect(has_dynamic_symbol(&e, is_fortified),
            "no __*_chk call imported: not built with _FORTIFY_SOURCE=2");
  free(e.b);
}

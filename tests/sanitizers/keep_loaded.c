/* Preloaded into the sanitizer tier's GL run (gv.sh, docs/testing.md "Leaks and Mesa"): a
 * dlclose() that leaves every library mapped until the process exits.
 *
 * Mesa unloads its driver (swrast_dri.so on Debian 12) from eglTerminate, and the driver keeps
 * live heap blocks in its own globals: gallium's rtasm_exec_malloc() creates a u_mmInit() arena
 * (two 56-byte blocks) in the static `exec_heap` on the first draw call, and never frees it.
 * Once the driver's .bss is unmapped, LeakSanitizer's exit check finds no pointer to them and
 * reports 112 bytes "leaked", with a stack cut at the unmapped driver (its frames then point at
 * whatever file reuses the addresses), so no suppression by library name can match it. With the
 * driver kept mapped its globals stay roots, as for any library still loaded: the blocks are
 * reachable, nothing is reported, and a leak in frames of a dlopen'ed library keeps a module
 * name that tests/sanitizers/lsan.supp could name. Built without sanitizers (cmake/Sanitizers.cmake).
 */
int dlclose(void* handle);

int dlclose(void* handle) {
    (void)handle;
    return 0;
}

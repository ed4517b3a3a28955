// LeakSanitizer (the sanitizer build, scripts/test --sanitize) reads these suppressions at start.
// Mesa's OSMesa keeps a few hundred bytes per framebuffer size in internal lists that it never
// frees (OSMesaMakeCurrent; Mesa 22.3); that is Mesa's, bounded, and not ours to fix. Without a
// sanitizer the function is never called.
extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }

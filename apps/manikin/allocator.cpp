// The program's memory allocator: jemalloc (Debian's libjemalloc2) when the build found it
// (CMakeLists.txt links it into the manikin programs, not into the library or the sanitizer
// builds), configured here through its compile-time option string. Why: an evaluation or a
// study touches tens of megabytes of fresh memory (MuJoCo's data, the evaluation's JSON of
// 3.5 MB), and on a virtual machine every first touch of a 4 KB page is a page fault of several
// microseconds; jemalloc asks the kernel for transparent huge pages (2 MB, madvise mode, the
// Debian default), which cuts the office sequence's faults from about 9000 to about 3000 and its
// evaluation from 0.25 to 0.20 s here (docs/performance.md). glibc's malloc does the same
// only through the GLIBC_TUNABLES environment variable, read before main.
#ifdef MANIKIN_HAVE_JEMALLOC
extern "C" {
// jemalloc reads this at its first allocation (jemalloc(3), "malloc_conf").
extern const char* malloc_conf;
const char* malloc_conf = "thp:always,metadata_thp:always";
}
#endif

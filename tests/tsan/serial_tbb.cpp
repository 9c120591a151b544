// Linked into `lode` and every test only in ThreadSanitizer builds (the tsan preset,
// scripts/tsan.sh). Debian's libtbb and libembree3 are not instrumented, so TSan cannot see the
// synchronisation of their joins: every value a worker writes and the caller reads after a
// parallel_for (or frees after rtcCollide) would be reported. Holding TBB to one thread makes
// each library call run on its caller, so what TSan checks is what those tests are about: two
// models or two C API handles used at once from separate threads (and a batch run end to end), with no
// state shared between them. The parallel kernels' own determinism (same bytes at 1, 2 and 8
// threads) is tested in the normal suite.
#include <tbb/global_control.h>

namespace {
const tbb::global_control serial_tbb(tbb::global_control::max_allowed_parallelism, 1);
}  // namespace

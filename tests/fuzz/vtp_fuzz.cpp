// libFuzzer harness "vtp": lode::fuzz::run_vtp (see fuzz_targets.hpp for what it exercises and
// what counts as a bug). Seeds: tests/fuzz/corpus/vtp/. Run: scripts/fuzz.sh vtp SECONDS.
#define LODE_FUZZ_TARGET run_vtp
#include "fuzz_main.hpp"

// libFuzzer harness "omf1": lode::fuzz::run_omf1 (see fuzz_targets.hpp for what it exercises and
// what counts as a bug). Seeds: tests/fuzz/corpus/omf1/. Run: scripts/fuzz.sh omf1 SECONDS.
#define LODE_FUZZ_TARGET run_omf1
#include "fuzz_main.hpp"

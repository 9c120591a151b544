// libFuzzer harness "omf": lode::fuzz::run_omf (see fuzz_targets.hpp for what it exercises and
// what counts as a bug). Seeds: tests/fuzz/corpus/omf/. Run: scripts/fuzz.sh omf SECONDS.
#define LODE_FUZZ_TARGET run_omf
#include "fuzz_main.hpp"

// libFuzzer harness "parquet": lode::fuzz::run_parquet (see fuzz_targets.hpp for what it exercises and
// what counts as a bug). Seeds: tests/fuzz/corpus/parquet/. Run: scripts/fuzz.sh parquet SECONDS.
#define LODE_FUZZ_TARGET run_parquet
#include "fuzz_main.hpp"

// The one main() of brickkit_bench; the other files in bench/ only register benchmarks.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();

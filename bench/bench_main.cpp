// The one main() of brickkit_bench; the other files in bench/ only register benchmarks.
// OpenCV runs on the calling thread, as in the brickkit binary (src/main.cpp): the detection
// benchmarks measure one core.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

# Speed of the orientation filters and of the navigation filter (Google Benchmark,
# Debian's libbenchmark-dev); not tests. Run by `make bench` (scripts/bench.sh) in a
# Release build. Included from imu_fusion/CMakeLists.txt.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_orientation bench/bench_orientation.cpp)
  target_link_libraries(bench_orientation imu_fusion_orientation benchmark::benchmark)
  if(TARGET imu_fusion_navigation)
    add_executable(bench_navigation bench/bench_navigation.cpp)
    target_link_libraries(bench_navigation imu_fusion_navigation benchmark::benchmark)
  endif()
endif()
# Instructions per update under callgrind (load-independent): scripts/count_orientation.sh.
add_executable(count_orientation bench/count_orientation.cpp)
target_link_libraries(count_orientation imu_fusion_orientation)

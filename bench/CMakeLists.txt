# Google Benchmark timings of whole frames and the view-sort kernels.
add_executable(bench_frames bench_frames.cpp)
target_link_libraries(bench_frames PRIVATE gridlight_host benchmark::benchmark)
get_filename_component(GRIDLIGHT_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)
target_compile_definitions(bench_frames PRIVATE GRIDLIGHT_SHARED_DIR="${GRIDLIGHT_SHARED_DIR}")

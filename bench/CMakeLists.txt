# Google Benchmark timings of whole frames and the view-sort kernels.
add_executable(bench_frames bench_frames.cpp)
target_link_libraries(bench_frames PRIVATE gridlight_internal benchmark::benchmark)
get_filename_component(GRIDLIGHT_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)
target_compile_definitions(bench_frames PRIVATE GRIDLIGHT_SHARED_DIR="${GRIDLIGHT_SHARED_DIR}")

# Accuracy against speed (not Google Benchmark: it measures errors as well).
add_executable(bench_accuracy accuracy_bench.cpp)
target_link_libraries(bench_accuracy PRIVATE gridlight_internal)
target_compile_definitions(bench_accuracy PRIVATE GRIDLIGHT_SHARED_DIR="${GRIDLIGHT_SHARED_DIR}")

# Unstructured meshes beside the curvilinear anchor, and face extraction on
# the device against the host's brute force (the tests' reference).
add_executable(bench_unstructured bench_unstructured.cpp ${CMAKE_SOURCE_DIR}/tests/reference/unstructured_reference.cpp)
target_include_directories(bench_unstructured PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(bench_unstructured PRIVATE gridlight_internal)
target_compile_definitions(bench_unstructured PRIVATE GRIDLIGHT_SHARED_DIR="${GRIDLIGHT_SHARED_DIR}")

# PNG encoding of a frame, as the server sends it (bench/run_serve.sh).
add_executable(bench_png bench_png.cpp)
target_include_directories(bench_png PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(bench_png PRIVATE libgridlight)

# The synthetic shell grids of bench/run_scaling.sh.
add_executable(bench_make_shell make_shell.cpp)

# Plot3D read throughput from the page cache (bench/run_scaling.sh).
add_executable(bench_read bench_read.cpp)
target_include_directories(bench_read PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(bench_read PRIVATE gridlight_internal)

# What touching fresh memory costs on this machine (bench/README.md, "Scale, third round").
add_executable(bench_first_touch first_touch.cpp)

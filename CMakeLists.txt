cmake_minimum_required(VERSION 3.20)
project(gridlight VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GRIDLIGHT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRIDLIGHT_TESTS "Build the test suite" ON)
option(GRIDLIGHT_BENCH "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra)
if(GRIDLIGHT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenCL REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# Kernels: every kernels/*.cl (with the kernels/shared/*.h it includes) is
# embedded into the binary; #line directives keep build-log lines right.
file(GLOB GRIDLIGHT_KERNELS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/*.cl)
file(GLOB GRIDLIGHT_KERNEL_HEADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/*.h ${CMAKE_SOURCE_DIR}/kernels/shared/*.h)
set(GRIDLIGHT_EMBED_CPP ${CMAKE_BINARY_DIR}/generated/embedded_kernels.cpp)
add_executable(embed_kernels tools/embed_kernels.cpp)
add_custom_command(
  OUTPUT ${GRIDLIGHT_EMBED_CPP}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/generated
  COMMAND embed_kernels ${GRIDLIGHT_EMBED_CPP} ${CMAKE_SOURCE_DIR} ${GRIDLIGHT_KERNELS}
  DEPENDS embed_kernels ${GRIDLIGHT_KERNELS} ${GRIDLIGHT_KERNEL_HEADERS}
  COMMENT "Embedding OpenCL kernels")

file(GLOB GRIDLIGHT_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/io/*.cpp)
add_library(gridlight_io STATIC ${GRIDLIGHT_IO_SOURCES})
target_include_directories(gridlight_io PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(gridlight_io PUBLIC nlohmann_json::nlohmann_json OpenEXR::OpenEXR PNG::PNG)

file(GLOB GRIDLIGHT_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/*.cpp)
list(REMOVE_ITEM GRIDLIGHT_HOST_SOURCES ${CMAKE_SOURCE_DIR}/host/main.cpp)
add_library(gridlight_host STATIC ${GRIDLIGHT_HOST_SOURCES} ${GRIDLIGHT_EMBED_CPP})
target_include_directories(gridlight_host PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(gridlight_host PUBLIC CL_HPP_TARGET_OPENCL_VERSION=120
                           CL_HPP_MINIMUM_OPENCL_VERSION=120)
target_link_libraries(gridlight_host PUBLIC gridlight_io OpenCL::OpenCL Threads::Threads)

add_executable(gridlight host/main.cpp)
target_link_libraries(gridlight PRIVATE gridlight_host)

if(GRIDLIGHT_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRIDLIGHT_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()

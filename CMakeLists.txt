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
option(GRIDLIGHT_FUZZ "Build the libFuzzer targets (clang; tools/fuzz.sh)" OFF)

add_compile_options(-Wall -Wextra)
if(GRIDLIGHT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GRIDLIGHT_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++ (tools/fuzz.sh does this)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
elseif(GRIDLIGHT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenCL REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(pugixml REQUIRED)
find_package(ZLIB REQUIRED)
find_package(assimp REQUIRED)
# Debian's libcgns-dev ships neither a CMake config nor a pkg-config file.
find_path(CGNS_INCLUDE_DIR cgnslib.h REQUIRED)
find_library(CGNS_LIBRARY cgns REQUIRED)
add_library(gridlight_cgns INTERFACE)
target_include_directories(gridlight_cgns INTERFACE ${CGNS_INCLUDE_DIR})
target_link_libraries(gridlight_cgns INTERFACE ${CGNS_LIBRARY})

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

# The library, libgridlight, in two layers: io/ (readers, scene files,
# images; no OpenCL) below host/ (the OpenCL pipeline). Its public headers are
# include/gridlight/*.h and expose no OpenCL or JSON types; everything else is
# internal. The CLI (cli/) sees only the public headers.
file(GLOB GRIDLIGHT_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/io/*.cpp)
add_library(gridlight_io OBJECT ${GRIDLIGHT_IO_SOURCES})
target_include_directories(gridlight_io PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(gridlight_io PUBLIC nlohmann_json::nlohmann_json OpenEXR::OpenEXR PNG::PNG pugixml::pugixml
                      ZLIB::ZLIB assimp::assimp gridlight_cgns)

file(GLOB GRIDLIGHT_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/*.cpp)
add_library(gridlight_host OBJECT ${GRIDLIGHT_HOST_SOURCES} ${GRIDLIGHT_EMBED_CPP})
target_include_directories(gridlight_host PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(gridlight_host PUBLIC CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120)
target_link_libraries(gridlight_host PUBLIC nlohmann_json::nlohmann_json OpenCL::OpenCL Threads::Threads)

add_library(libgridlight STATIC $<TARGET_OBJECTS:gridlight_io> $<TARGET_OBJECTS:gridlight_host>)
set_target_properties(libgridlight PROPERTIES OUTPUT_NAME gridlight)
target_include_directories(libgridlight PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(libgridlight PUBLIC OpenCL::OpenCL OpenEXR::OpenEXR PNG::PNG Threads::Threads pugixml::pugixml
                      ZLIB::ZLIB assimp::assimp gridlight_cgns)

# For the tests and benchmarks, which also reach into the internals.
add_library(gridlight_internal INTERFACE)
target_include_directories(gridlight_internal INTERFACE ${CMAKE_SOURCE_DIR})
target_compile_definitions(gridlight_internal INTERFACE CL_HPP_TARGET_OPENCL_VERSION=120
                           CL_HPP_MINIMUM_OPENCL_VERSION=120)
target_link_libraries(gridlight_internal INTERFACE libgridlight nlohmann_json::nlohmann_json)

# The server (gridlight serve) on top of the library: Boost.Beast (header-only,
# Debian's libboost-dev) for HTTP and WebSocket, and the page's files from
# server/web embedded at build time.
find_package(Boost 1.74 REQUIRED)
file(GLOB GRIDLIGHT_WEB_ASSETS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/server/web/*)
string(REPLACE ";" "|" GRIDLIGHT_WEB_ASSET_LIST "${GRIDLIGHT_WEB_ASSETS}")
set(GRIDLIGHT_ASSETS_CPP ${CMAKE_BINARY_DIR}/generated/web_assets.cpp)
add_custom_command(
  OUTPUT ${GRIDLIGHT_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/generated
  COMMAND ${CMAKE_COMMAND} -DOUT=${GRIDLIGHT_ASSETS_CPP} -DROOT=${CMAKE_SOURCE_DIR}/server/web
          -DFILES=${GRIDLIGHT_WEB_ASSET_LIST} -P ${CMAKE_SOURCE_DIR}/tools/embed_assets.cmake
  DEPENDS ${GRIDLIGHT_WEB_ASSETS} ${CMAKE_SOURCE_DIR}/tools/embed_assets.cmake
  COMMENT "Embedding the page (server/web)"
  VERBATIM)
file(GLOB GRIDLIGHT_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/server/*.cpp)
add_library(gridlight_server STATIC ${GRIDLIGHT_SERVER_SOURCES} ${GRIDLIGHT_ASSETS_CPP})
target_include_directories(gridlight_server PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(gridlight_server PUBLIC libgridlight nlohmann_json::nlohmann_json Boost::headers Threads::Threads)

# The command-line tool: one file per command, on the public API (and the
# server's own header, server/server.h, for gridlight serve).
file(GLOB GRIDLIGHT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cli/*.cpp)
list(REMOVE_ITEM GRIDLIGHT_CLI_SOURCES ${CMAKE_SOURCE_DIR}/cli/main.cpp)
add_library(gridlight_cli STATIC ${GRIDLIGHT_CLI_SOURCES})
target_link_libraries(gridlight_cli PUBLIC libgridlight gridlight_server)
add_executable(gridlight cli/main.cpp)
target_link_libraries(gridlight PRIVATE gridlight_cli)

if(GRIDLIGHT_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(GRIDLIGHT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(GRIDLIGHT_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()

find_package(GTest REQUIRED)
include(GoogleTest)

# Tests read ../shared/data beside the project checkout.
get_filename_component(GRIDLIGHT_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)

foreach(area io host kernels server)
  file(GLOB area_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(area STREQUAL "kernels")
    file(GLOB ref_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/reference/*.cpp)
    list(APPEND area_sources ${ref_sources})
  endif()
  if(area_sources)
    add_executable(test_${area} ${area_sources} ${CMAKE_CURRENT_SOURCE_DIR}/test_util.cpp)
    target_include_directories(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(test_${area} PRIVATE gridlight_internal gridlight_cli GTest::gtest GTest::gtest_main)
    target_compile_definitions(test_${area} PRIVATE
      GRIDLIGHT_SHARED_DIR="${GRIDLIGHT_SHARED_DIR}"
      GRIDLIGHT_BINARY="$<TARGET_FILE:gridlight>"
      GRIDLIGHT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    add_dependencies(test_${area} gridlight)
    gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()

add_subdirectory(fuzz)

# The public headers stand alone on include/ only: no internal, OpenCL or
# JSON header is reachable from them (a violation fails the build).
file(GLOB GRIDLIGHT_PUBLIC_HEADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/include/gridlight/*.h)
set(header_checks "")
foreach(header ${GRIDLIGHT_PUBLIC_HEADERS})
  get_filename_component(stem ${header} NAME_WE)
  set(check ${CMAKE_CURRENT_BINARY_DIR}/public_headers/${stem}.cpp)
  file(WRITE ${check}.in "#include \"gridlight/${stem}.h\"\n")
  configure_file(${check}.in ${check} COPYONLY)
  list(APPEND header_checks ${check})
endforeach()
add_library(public_header_checks OBJECT ${header_checks})
target_include_directories(public_header_checks PRIVATE ${CMAKE_SOURCE_DIR}/include)

# The real-browser test of gridlight serve: Debian's chromium driven by
# playwright-core (tests/browser; tools/install_deps.sh installs both). In CI
# (CI set) a missing piece is an error, not a skipped test.
find_program(GRIDLIGHT_NODE node)
find_program(GRIDLIGHT_CHROMIUM chromium)
set(browser_missing "")
if(NOT GRIDLIGHT_NODE)
  list(APPEND browser_missing "node")
endif()
if(NOT GRIDLIGHT_CHROMIUM)
  list(APPEND browser_missing "chromium")
endif()
if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/browser/node_modules/playwright-core/package.json)
  list(APPEND browser_missing "tests/browser/node_modules/playwright-core (npm ci in tests/browser)")
endif()
if(browser_missing)
  if(DEFINED ENV{CI})
    message(FATAL_ERROR "the browser test needs: ${browser_missing} (run tools/install_deps.sh)")
  endif()
  message(STATUS "browser test not built; missing: ${browser_missing}")
else()
  add_test(NAME Browser.ServeDragEditSave
           COMMAND ${GRIDLIGHT_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/serve_test.mjs
                   --gridlight $<TARGET_FILE:gridlight> --out ${CMAKE_BINARY_DIR}/browser-test)
  set_tests_properties(Browser.ServeDragEditSave PROPERTIES TIMEOUT 300 ENVIRONMENT "CHROMIUM=${GRIDLIGHT_CHROMIUM}")
endif()

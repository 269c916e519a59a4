# Fuzz targets, one per input surface (tests/fuzz/README.md). In every build
# each target's committed corpus (tests/fuzz/corpus/<target>/, every input
# that ever crashed included) replays as a ctest test through replay_main.cpp;
# with GRIDLIGHT_FUZZ (clang) the libFuzzer binaries are built too:
# tools/fuzz.sh builds and runs them.
set(GRIDLIGHT_FUZZ_TARGETS plot3d_grid plot3d_q plot3d_function scene vtk_legacy vtu cgns geometry images)
set(GRIDLIGHT_FUZZ_TARGETS ${GRIDLIGHT_FUZZ_TARGETS} PARENT_SCOPE)
foreach(t ${GRIDLIGHT_FUZZ_TARGETS})
  if(GRIDLIGHT_TESTS)
    add_executable(replay_${t} fuzz_${t}.cpp replay_main.cpp)
    target_include_directories(replay_${t} PRIVATE ${CMAKE_SOURCE_DIR})
    target_link_libraries(replay_${t} PRIVATE gridlight_internal)
    add_test(NAME Fuzz.Corpus.${t} COMMAND replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
    set_tests_properties(Fuzz.Corpus.${t} PROPERTIES TIMEOUT 300)
  endif()
  if(GRIDLIGHT_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_include_directories(fuzz_${t} PRIVATE ${CMAKE_SOURCE_DIR})
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${t} PRIVATE gridlight_internal)
    list(APPEND fuzz_binaries fuzz_${t})
  endif()
endforeach()
if(GRIDLIGHT_FUZZ)
  add_custom_target(fuzz_targets DEPENDS ${fuzz_binaries})
endif()

# The fuzz harnesses (docs/reliability.md, "Fuzzing"): tests/fuzz/fuzz_<name>.cpp defines LLVMFuzzerTestOneInput.
#  - Always (with the tests): fuzz_replay_<name>, the harness with replay_main.cpp, built by the project's
#    compiler; the CTest test fuzz_replay.<name> runs it on corpus/<name> and crashers/<name>.
#  - With PDAMP_BUILD_FUZZERS (clang): fuzz_<name>, the libFuzzer program (make fuzz).
file(GLOB harnesses CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
set(fuzzers)
foreach(source ${harnesses})
  get_filename_component(target ${source} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" name ${target})
  if(PDAMP_BUILD_TESTS)
    add_executable(fuzz_replay_${name} ${source} replay_main.cpp)
    target_link_libraries(fuzz_replay_${name} PRIVATE pdamp_io)
    add_test(NAME fuzz_replay.${name}
             COMMAND fuzz_replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/crashers/${name})
    set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS fuzz TIMEOUT 900)
  endif()
  if(PDAMP_BUILD_FUZZERS)
    add_executable(${target} ${source})
    target_link_libraries(${target} PRIVATE pdamp_io)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    list(APPEND fuzzers ${target})
  endif()
endforeach()
if(PDAMP_BUILD_FUZZERS)
  add_custom_target(fuzzers DEPENDS ${fuzzers})
endif()

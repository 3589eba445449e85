find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module folder under tests/, built from every .cpp in it.
function(pdamp_test_suite module)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${module} PRIVATE PDAMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                    PDAMP_BINARY="$<TARGET_FILE:pdamp>")
  add_dependencies(test_${module} pdamp)
  # Tests run side by side (ctest -j) on few cores: OpenMP threads that spin at barriers would then steal each
  # other's cores (a 16x slowdown measured on small coupled cases), so they sleep instead.
  # Under the sanitizers the suite runs several times slower (docs/reliability.md, "Sanitizers").
  if(PDAMP_SANITIZE)
    set(timeout 3600)
  else()
    set(timeout 900)
  endif()
  gtest_discover_tests(test_${module} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT ${timeout} ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
endfunction()

pdamp_test_suite(core pdamp_core)
pdamp_test_suite(dem pdamp_dem)
pdamp_test_suite(fem pdamp_fem)
pdamp_test_suite(analysis pdamp_analysis)
pdamp_test_suite(coupling pdamp_coupling)
pdamp_test_suite(scenario pdamp_scenario)
pdamp_test_suite(io pdamp_io)
pdamp_test_suite(app pdamp_io)

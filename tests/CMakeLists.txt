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
pdamp_test_suite(runs pdamp_runs)

# The MPI tests (docs/scaling.md): built only with PDAMP_MPI, each run on 1, 2 and 3 ranks. The machines have
# two cores, so 3 ranks oversubscribe; CI runs as root, which OpenMPI refuses unless told.
if(PDAMP_MPI)
  file(GLOB mpi_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/*.cpp)
  add_executable(test_mpi ${mpi_test_sources})
  target_link_libraries(test_mpi PRIVATE pdamp_coupling GTest::gtest)
  foreach(n_ranks 1 2 3)
    add_test(NAME mpi.ranks_${n_ranks}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${n_ranks} --oversubscribe --allow-run-as-root
                     ${MPIEXEC_PREFLAGS} $<TARGET_FILE:test_mpi> ${MPIEXEC_POSTFLAGS})
    set_tests_properties(mpi.ranks_${n_ranks} PROPERTIES LABELS mpi TIMEOUT 600 PROCESSORS ${n_ranks}
                         ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
  endforeach()
  # `mpirun -np N pdamp run` of a powder case against one process, output files included. Debian's python3,
  # which has python3-meshio, rather than another one first on the PATH.
  if(EXISTS /usr/bin/python3)
    set(debian_python /usr/bin/python3)
  else()
    set(debian_python python3)
  endif()
  foreach(n_ranks 2 3)
    add_test(NAME mpi.run_cli_ranks_${n_ranks}
             COMMAND ${debian_python} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/cli_on_ranks.py $<TARGET_FILE:pdamp> ${MPIEXEC_EXECUTABLE}
                     ${n_ranks} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/mpi_cli_${n_ranks})
    set_tests_properties(mpi.run_cli_ranks_${n_ranks} PROPERTIES LABELS mpi TIMEOUT 600 PROCESSORS ${n_ranks})
    add_test(NAME mpi.prepare_cli_ranks_${n_ranks}
             COMMAND ${debian_python} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/prepare_on_ranks.py $<TARGET_FILE:pdamp>
                     ${MPIEXEC_EXECUTABLE} ${n_ranks} ${CMAKE_CURRENT_BINARY_DIR}/mpi_prepare_${n_ranks})
    set_tests_properties(mpi.prepare_cli_ranks_${n_ranks} PROPERTIES LABELS mpi TIMEOUT 900 PROCESSORS ${n_ranks})
  endforeach()
endif()

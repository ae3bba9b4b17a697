find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(granseg_tests
  test_contact_law.cpp
  test_collisions.cpp
  test_energy.cpp
  test_neighbor_list.cpp
  test_single_cell.cpp
  test_config.cpp
  test_particle_csv.cpp
  test_cli.cpp
  test_double_cell.cpp
  test_segregation.cpp
  test_vtk.cpp
  test_flux_model.cpp
  test_ensemble.cpp
  test_checkpoint.cpp
  test_sweep.cpp
  test_engine_invariants.cpp
  test_until_steady.cpp
  test_plan.cpp
  test_design.cpp
)
target_link_libraries(granseg_tests PRIVATE granseg_lib GTest::gtest_main)
target_compile_definitions(granseg_tests PRIVATE GRANSEG_BINARY="$<TARGET_FILE:granseg>"
                                                 GRANSEG_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(granseg_tests granseg)
gtest_discover_tests(granseg_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# granseg sweep under mpirun (Open MPI), where granseg was built with MPI.
if(GRANSEG_WITH_MPI AND MPIEXEC_EXECUTABLE)
  add_test(NAME SweepSerialWorkersAndMpiAgree
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_mpi_test.sh $<TARGET_FILE:granseg> ${MPIEXEC_EXECUTABLE}
                   ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/sweep_mpi_test)
  # Open MPI keeps allocations until exit, which LeakSanitizer would report as leaks.
  set_tests_properties(SweepSerialWorkersAndMpiAgree PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0" TIMEOUT 600)
endif()

# granseg reproduce end to end on two tiny studies (python3-matplotlib draws the report's figures).
add_test(NAME ReproduceQuickTinyStudies
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_test.sh $<TARGET_FILE:granseg> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/reproduce_test)
set_tests_properties(ReproduceQuickTinyStudies PROPERTIES TIMEOUT 600)

# granseg design end to end on a tiny design (scan, model, ranking, confirmation, bad input).
add_test(NAME DesignTinyEndToEnd
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/design_test.sh $<TARGET_FILE:granseg> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/design_test)
set_tests_properties(DesignTinyEndToEnd PROPERTIES TIMEOUT 600)

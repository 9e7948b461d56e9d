# One executable per test file; each returns nonzero on the first failed assertion.
# Internal tests may include csrc/*.h and link the object files through the library's private API
# (they are compiled with the library sources).
function(animrad_test name)
  add_executable(${name} ${name}.c test_util.c)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/csrc ${PROJECT_SOURCE_DIR}/csrc/include)
  target_link_libraries(${name} PRIVATE animrad m)
  add_test(NAME ${name} COMMAND ${name})
endfunction()

# Tests of internal functions compile the library sources they test into the test itself.
function(animrad_internal_test name)
  add_executable(${name} ${name}.c test_util.c ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/csrc ${PROJECT_SOURCE_DIR}/csrc/include)
  target_link_libraries(${name} PRIVATE animrad animrad_embree OpenMP::OpenMP_C m)
  add_test(NAME ${name} COMMAND ${name})
endfunction()
animrad_test(test_scene_file)
animrad_test(test_solver_furnace)
animrad_test(test_solver_masks)
animrad_test(test_solver_equivalence)
animrad_test(test_solver_frames)
animrad_test(test_solver_threads)
animrad_test(test_hierarchy)
animrad_test(test_links)
animrad_test(test_shadowless)
animrad_test(test_distant_set)
animrad_test(test_light_edges)
animrad_test(test_contact)
animrad_test(test_gap_split)
animrad_test(test_incoming)
animrad_test(test_api_validation)
animrad_internal_test(test_formfactor ${PROJECT_SOURCE_DIR}/csrc/formfactor.c)
animrad_internal_test(test_link_runs ${PROJECT_SOURCE_DIR}/csrc/solver/links.c)
animrad_test(test_accuracy_furnace)
animrad_test(test_accuracy_direct)
animrad_test(test_accuracy_near_field)
animrad_test(test_concurrency)
target_link_libraries(test_concurrency PRIVATE pthread)
animrad_test(test_limits)
animrad_test(test_accuracy_walls)
animrad_test(test_accuracy_range)
animrad_test(test_dim_parts)
animrad_test(test_accuracy_scale)
animrad_test(test_accuracy_time)
# Case 11 needs the door fixture exported from Blender: tests/blender/test_accuracy_door.py runs it
# with that scene file, so ctest only builds it.
animrad_test(test_accuracy_door)
set_tests_properties(test_accuracy_door PROPERTIES DISABLED TRUE)
# The public structs' layout as JSON, for tests/blender/test_abi_layout.py (not a ctest test).
add_executable(abi_layout abi_layout.c)
target_include_directories(abi_layout PRIVATE ${PROJECT_SOURCE_DIR}/csrc/include)

# A solve shared by 1, 2 and 3 MPI processes against one process alone, bitwise (test_mpi.sh). The
# MPI build of the CLI is built here for the test whenever MPI is installed; without it the test
# reports itself skipped (tools/setup.sh installs Open MPI).
find_package(MPI QUIET COMPONENTS C)
if(MPI_C_FOUND)
  add_executable(animrad_cli_mpi ${PROJECT_SOURCE_DIR}/csrc/cli/animrad_main.c ${PROJECT_SOURCE_DIR}/csrc/cli/processes_mpi.c)
  target_link_libraries(animrad_cli_mpi PRIVATE animrad MPI::MPI_C m)
  add_test(NAME test_mpi COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi.sh $<TARGET_FILE:bench_solver>
           $<TARGET_FILE:animrad_cli> $<TARGET_FILE:animrad_cli_mpi> ${MPIEXEC_EXECUTABLE})
else()
  add_test(NAME test_mpi COMMAND sh -c "echo 'test_mpi: skipped, MPI is not installed (sh tools/setup.sh installs Open MPI)'; exit 77")
endif()
set_tests_properties(test_mpi PROPERTIES SKIP_RETURN_CODE 77)

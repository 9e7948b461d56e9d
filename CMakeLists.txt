cmake_minimum_required(VERSION 3.20)
project(animrad VERSION 0.1.0 LANGUAGES C)

# The add-on loads build/libanimrad.so (see README "Building the library"), so the library and the
# CLI land at the top of the build tree whatever generator is used.
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(ANIMRAD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ANIMRAD_TESTS "Build the C tests" ON)

find_package(embree 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS C)

add_compile_options(-Wall -Wextra -pedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(ANIMRAD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

add_library(animrad SHARED
  csrc/scene.c
  csrc/formfactor.c
  csrc/visibility.c
  csrc/shoot.c
  csrc/results.c
  csrc/scene_file.c)
target_include_directories(animrad PUBLIC csrc/include PRIVATE csrc)
target_link_libraries(animrad PRIVATE embree OpenMP::OpenMP_C m)
set_target_properties(animrad PROPERTIES C_VISIBILITY_PRESET hidden)

add_executable(animrad_cli csrc/cli/animrad_main.c)
set_target_properties(animrad_cli PROPERTIES OUTPUT_NAME animrad)
target_link_libraries(animrad_cli PRIVATE animrad m)

if(ANIMRAD_TESTS)
  enable_testing()
  add_subdirectory(tests/c)
  # Benchmarks share the tests' scene builders.
  add_executable(bench_solver bench/bench_solver.c tests/c/test_util.c)
  target_include_directories(bench_solver PRIVATE tests/c)
  target_link_libraries(bench_solver PRIVATE animrad m)
  add_test(NAME test_cli COMMAND sh ${PROJECT_SOURCE_DIR}/tests/c/test_cli.sh $<TARGET_FILE:bench_solver>
           $<TARGET_FILE:animrad_cli>)
endif()

cmake_minimum_required(VERSION 3.20)
project(animrad VERSION 0.5.0 LANGUAGES C)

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
option(ANIMRAD_MPI "Build the animrad CLI as an MPI program (mpirun -np N animrad SCENE)" OFF)

include(cmake/animrad_embree.cmake)
find_package(OpenMP REQUIRED COMPONENTS C)

add_compile_options(-Wall -Wextra -pedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(ANIMRAD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/animrad_sources.cmake)
add_library(animrad SHARED ${ANIMRAD_SOURCE_FILES})
target_include_directories(animrad PUBLIC csrc/include PRIVATE csrc)
target_link_libraries(animrad PRIVATE animrad_embree OpenMP::OpenMP_C m)
set_target_properties(animrad PROPERTIES C_VISIBILITY_PRESET hidden)
# Before 1.0 every minor version may break the ABI, so the SONAME carries major and minor.
set_target_properties(animrad PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
# The packaged add-on carries Embree, TBB and the OpenMP runtime beside the library
# (cmake/animrad_bundle.cmake). An old-style DT_RPATH, unlike DT_RUNPATH, is searched for the
# dependencies of dependencies too (Embree's TBB), so $ORIGIN finds them all without patching the
# copies; where nothing sits beside the library (build/), the system's are found as before.
set_target_properties(animrad PROPERTIES BUILD_RPATH "$ORIGIN" INSTALL_RPATH "$ORIGIN")
target_link_options(animrad PRIVATE "LINKER:--disable-new-dtags")

# The library links no MPI (the add-on loads it into Blender): only the CLI does, in the MPI build.
if(ANIMRAD_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  add_executable(animrad_cli csrc/cli/animrad_main.c csrc/cli/processes_mpi.c)
  target_link_libraries(animrad_cli PRIVATE MPI::MPI_C)
else()
  add_executable(animrad_cli csrc/cli/animrad_main.c csrc/cli/processes_alone.c)
endif()
set_target_properties(animrad_cli PROPERTIES OUTPUT_NAME animrad)
target_link_libraries(animrad_cli PRIVATE animrad m)

add_subdirectory(bench)

if(ANIMRAD_TESTS)
  enable_testing()
  add_subdirectory(tests/c)
  add_test(NAME test_cli COMMAND sh ${PROJECT_SOURCE_DIR}/tests/c/test_cli.sh $<TARGET_FILE:bench_solver>
           $<TARGET_FILE:animrad_cli>)
endif()

# The installable Blender add-on: build/animated_radiosity.zip holds animated_radiosity/ (the
# addon/ files, headless.py the headless entry among them, and its presets/) with the library and
# the shared libraries it needs in animated_radiosity/lib/. It is built for the platform it is
# built on (Linux x86-64 here, the manifest's platforms); another platform builds its own package
# on a machine of that platform with the same target.
file(GLOB ANIMRAD_ADDON_FILES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/addon/*.py ${CMAKE_CURRENT_SOURCE_DIR}/addon/*.toml
  ${CMAKE_CURRENT_SOURCE_DIR}/addon/*.md)
file(GLOB ANIMRAD_ADDON_PRESETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/addon/presets/*.py)
set(ANIMRAD_ADDON_STAGE ${CMAKE_BINARY_DIR}/addon_zip)
add_custom_command(
  OUTPUT ${CMAKE_BINARY_DIR}/animated_radiosity.zip
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${ANIMRAD_ADDON_STAGE}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ANIMRAD_ADDON_STAGE}/animated_radiosity/lib
  COMMAND ${CMAKE_COMMAND} -E copy ${ANIMRAD_ADDON_FILES} ${ANIMRAD_ADDON_STAGE}/animated_radiosity
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ANIMRAD_ADDON_STAGE}/animated_radiosity/presets
  COMMAND ${CMAKE_COMMAND} -E copy ${ANIMRAD_ADDON_PRESETS} ${ANIMRAD_ADDON_STAGE}/animated_radiosity/presets
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:animrad> ${ANIMRAD_ADDON_STAGE}/animated_radiosity/lib/libanimrad.so
  COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:animrad> -DDESTINATION=${ANIMRAD_ADDON_STAGE}/animated_radiosity/lib
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/animrad_bundle.cmake
  COMMAND ${CMAKE_COMMAND} -E chdir ${ANIMRAD_ADDON_STAGE}
          ${CMAKE_COMMAND} -E tar cf ${CMAKE_BINARY_DIR}/animated_radiosity.zip --format=zip animated_radiosity
  DEPENDS animrad ${ANIMRAD_ADDON_FILES} ${ANIMRAD_ADDON_PRESETS} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/animrad_bundle.cmake
  COMMENT "Packing the Blender add-on into animated_radiosity.zip"
  VERBATIM)
add_custom_target(addon_zip DEPENDS ${CMAKE_BINARY_DIR}/animated_radiosity.zip)

# The same files as a Blender 4.2+ extension package (addon/blender_manifest.toml), for
# Get Extensions > Install from Disk: build/animated_radiosity_extension.zip. Blender's own packer
# builds it, so this target needs a Blender 4.2 or later (ANIMRAD_BLENDER, found on PATH).
find_program(ANIMRAD_BLENDER blender)
add_custom_target(addon_extension
  COMMAND ${ANIMRAD_BLENDER} --factory-startup --command extension build
          --source-dir ${ANIMRAD_ADDON_STAGE}/animated_radiosity
          --output-filepath ${CMAKE_BINARY_DIR}/animated_radiosity_extension.zip
  DEPENDS addon_zip
  COMMENT "Packing the Blender extension into animated_radiosity_extension.zip"
  VERBATIM)

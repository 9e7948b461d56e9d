# Script mode (cmake -DLIBRARY=... -DDESTINATION=... -P animrad_bundle.cmake): copies into
# DESTINATION every shared library LIBRARY needs, directly or through another, except the C and
# C++ runtime that every Linux Blender runs with. libanimrad's DT_RPATH $ORIGIN (CMakeLists.txt)
# finds them there, its own dependencies and theirs alike, so the package works on a machine
# without the Embree, TBB and OpenMP runtime it was built with.
if(NOT LIBRARY OR NOT DESTINATION)
  message(FATAL_ERROR "usage: cmake -DLIBRARY=lib.so -DDESTINATION=dir -P animrad_bundle.cmake")
endif()
# The runtime Blender itself needs (glibc's libraries, the dynamic loader, libstdc++, libgcc_s):
# a second copy of these in one process would break it.
set(runtime "^ld-linux" "^linux-vdso" "^libc\\.so" "^libm\\.so" "^libdl\\.so" "^libpthread\\.so"
            "^librt\\.so" "^libstdc\\+\\+\\.so" "^libgcc_s\\.so")
file(GET_RUNTIME_DEPENDENCIES LIBRARIES ${LIBRARY}
     RESOLVED_DEPENDENCIES_VAR dependencies UNRESOLVED_DEPENDENCIES_VAR unresolved
     PRE_EXCLUDE_REGEXES ${runtime})
if(unresolved)
  message(FATAL_ERROR "${LIBRARY} needs libraries that were not found: ${unresolved}")
endif()
foreach(dependency IN LISTS dependencies)
  # Resolved through the name the library asks for (libembree3.so.3, a symbolic link): the copy
  # takes that name and the content of the file it points to.
  get_filename_component(name ${dependency} NAME)
  file(REAL_PATH ${dependency} content)
  file(COPY_FILE ${content} ${DESTINATION}/${name})
  message(STATUS "bundled ${name} (${content})")
endforeach()

# Finds Debian's LIGGGHTS 3.8 library and headers (package libliggghts-dev), which ship no CMake config.
# Defines the imported target LIGGGHTS::LIGGGHTS and LIGGGHTS_EXECUTABLE (the stock `liggghts`, package
# liggghts), which the tests run side by side with ours.
find_path(LIGGGHTS_INCLUDE_DIR NAMES lammps.h modify.h PATH_SUFFIXES liggghts)
find_library(LIGGGHTS_LIBRARY NAMES liggghts)
find_program(LIGGGHTS_EXECUTABLE NAMES liggghts)

if(NOT LIGGGHTS_INCLUDE_DIR OR NOT LIGGGHTS_LIBRARY)
  message(FATAL_ERROR
    "LIGGGHTS headers or library not found (include: '${LIGGGHTS_INCLUDE_DIR}', library: "
    "'${LIGGGHTS_LIBRARY}'). Install Debian's package libliggghts-dev (run tools/setup), or set "
    "LIGGGHTS_INCLUDE_DIR and LIGGGHTS_LIBRARY.")
endif()
if(NOT LIGGGHTS_EXECUTABLE)
  message(FATAL_ERROR "The stock `liggghts` executable was not found. Install Debian's package liggghts "
                      "(run tools/setup): the identity tests compare against it.")
endif()

if(NOT TARGET LIGGGHTS::LIGGGHTS)
  add_library(LIGGGHTS::LIGGGHTS SHARED IMPORTED)
  # SYSTEM: the host's headers are not ours to make -Wextra clean.
  set_target_properties(LIGGGHTS::LIGGGHTS PROPERTIES
    IMPORTED_LOCATION "${LIGGGHTS_LIBRARY}"
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${LIGGGHTS_INCLUDE_DIR}"
    INTERFACE_INCLUDE_DIRECTORIES "${LIGGGHTS_INCLUDE_DIR}")
endif()
message(STATUS "LIGGGHTS: ${LIGGGHTS_LIBRARY} (headers ${LIGGGHTS_INCLUDE_DIR}), stock executable ${LIGGGHTS_EXECUTABLE}")

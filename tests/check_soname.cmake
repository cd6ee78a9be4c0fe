# cmake -DREADELF=... -DLIBRARY=<built library> -DSONAME=<expected SONAME>
#       -DFILE_NAME=<expected file name> -P check_soname.cmake
# Fails unless the library is FILE_NAME, its dynamic section names SONAME,
# and a link named SONAME beside it leads to it.
get_filename_component(_name "${LIBRARY}" NAME)
if(NOT _name STREQUAL FILE_NAME)
  message(FATAL_ERROR "${LIBRARY}: the file is ${_name}, expected ${FILE_NAME}")
endif()
execute_process(COMMAND "${READELF}" -d "${LIBRARY}" OUTPUT_VARIABLE _out COMMAND_ERROR_IS_FATAL ANY)
if(NOT _out MATCHES "Library soname: \\[([^]]*)\\]")
  message(FATAL_ERROR "${LIBRARY} has no SONAME:\n${_out}")
endif()
if(NOT CMAKE_MATCH_1 STREQUAL SONAME)
  message(FATAL_ERROR "${LIBRARY}: SONAME ${CMAKE_MATCH_1}, expected ${SONAME}")
endif()
get_filename_component(_dir "${LIBRARY}" DIRECTORY)
get_filename_component(_link_target "${_dir}/${SONAME}" REALPATH)
get_filename_component(_library_real "${LIBRARY}" REALPATH)
if(NOT IS_SYMLINK "${_dir}/${SONAME}" OR NOT _link_target STREQUAL _library_real)
  message(FATAL_ERROR "${_dir}/${SONAME} is not a link to ${LIBRARY}")
endif()
message(STATUS "${_name}: SONAME ${SONAME}")

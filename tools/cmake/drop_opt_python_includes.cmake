# Passed to CMake as -DCMAKE_PROJECT_INCLUDE=... by tools/setup.sh (pip set-up only).
#
# The ros-jazzy-* wheels export *__rosidl_generator_py targets whose
# INTERFACE_INCLUDE_DIRECTORIES still name the wheel build machine's
# /opt/python/cp311-cp311/include/python3.11; CMake >= 3.25 refuses imported targets
# with non-existent include paths. The path is never needed for compiling here, so at
# the end of configure we drop every ^/opt/python/ entry from every imported target.
function(_tss_drop_opt_python_includes)
  get_directory_property(_targets DIRECTORY "${CMAKE_SOURCE_DIR}" IMPORTED_TARGETS)
  foreach(_t IN LISTS _targets)
    get_target_property(_inc "${_t}" INTERFACE_INCLUDE_DIRECTORIES)
    if(_inc)
      list(FILTER _inc EXCLUDE REGEX "^/opt/python/")
      set_target_properties("${_t}" PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_inc}")
    endif()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL _tss_drop_opt_python_includes)

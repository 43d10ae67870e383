# Finds OMPL and makes sure the imported target ompl::ompl exists.
# Debian's OMPL 1.5.2 config sets OMPL_INCLUDE_DIRS and OMPL_LIBRARIES but defines no
# target; OMPL 2.0's config defines ompl::ompl itself, and then only that target is used (its
# OMPL_INCLUDE_DIRS and OMPL_LIBRARY_DIRS name /usr/include and /usr/lib, where Debian's 1.5.2
# would be picked up).  Used by the build and by the installed flatlattice-config.cmake, so
# consumers get the same target.
#
# The installed config sets FLATLATTICE_OMPL_REQUIRED_VERSION and FLATLATTICE_OMPL_HINT_DIR to
# the version and the omplConfig.cmake folder flatlattice was built with: that OMPL is found
# (exactly that version; the recorded folder is searched before the system's), whatever else the
# consumer's CMAKE_PREFIX_PATH holds.
#
# Sets FLATLATTICE_OMPL_VERSION (MAJOR.MINOR.PATCH), FLATLATTICE_OMPL_DIR (the folder of its
# omplConfig.cmake), FLATLATTICE_OMPL_PREFIX (its install prefix) and FLATLATTICE_OMPL_LIBRARY
# (the libompl file linked, symlinks resolved).
if(NOT TARGET ompl::ompl)
  if(FLATLATTICE_OMPL_REQUIRED_VERSION)
    find_package(ompl ${FLATLATTICE_OMPL_REQUIRED_VERSION} EXACT REQUIRED HINTS "${FLATLATTICE_OMPL_HINT_DIR}")
  else()
    find_package(ompl REQUIRED)
  endif()
  if(NOT TARGET ompl::ompl)
    add_library(ompl::ompl INTERFACE IMPORTED)
    set_target_properties(ompl::ompl PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
      INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES}")
  endif()
endif()

if(ompl_VERSION)
  set(FLATLATTICE_OMPL_VERSION "${ompl_VERSION}")
else()
  set(FLATLATTICE_OMPL_VERSION "${OMPL_VERSION}")
endif()
get_filename_component(FLATLATTICE_OMPL_DIR "${ompl_DIR}" REALPATH)
# both 1.5.2 and 2.0 install their config in PREFIX/share/ompl/cmake
get_filename_component(FLATLATTICE_OMPL_PREFIX "${FLATLATTICE_OMPL_DIR}/../../.." REALPATH)

# the libompl file: the imported location of OMPL's own target, or 1.5.2's OMPL_LIBRARIES
set(FLATLATTICE_OMPL_LIBRARY "")
get_target_property(_flatlattice_ompl_type ompl::ompl TYPE)
if(NOT _flatlattice_ompl_type STREQUAL "INTERFACE_LIBRARY")
  get_target_property(_flatlattice_ompl_configs ompl::ompl IMPORTED_CONFIGURATIONS)
  foreach(_config IN ITEMS RELEASE ${_flatlattice_ompl_configs} NOCONFIG)
    get_target_property(_flatlattice_ompl_lib ompl::ompl IMPORTED_LOCATION_${_config})
    if(_flatlattice_ompl_lib)
      set(FLATLATTICE_OMPL_LIBRARY "${_flatlattice_ompl_lib}")
      break()
    endif()
  endforeach()
  if(NOT FLATLATTICE_OMPL_LIBRARY)
    get_target_property(_flatlattice_ompl_lib ompl::ompl IMPORTED_LOCATION)
    if(_flatlattice_ompl_lib)
      set(FLATLATTICE_OMPL_LIBRARY "${_flatlattice_ompl_lib}")
    endif()
  endif()
else()
  foreach(_lib IN LISTS OMPL_LIBRARIES)
    if(_lib MATCHES "libompl\\.")
      set(FLATLATTICE_OMPL_LIBRARY "${_lib}")
      break()
    endif()
  endforeach()
endif()
if(FLATLATTICE_OMPL_LIBRARY)
  get_filename_component(FLATLATTICE_OMPL_LIBRARY "${FLATLATTICE_OMPL_LIBRARY}" REALPATH)
endif()
unset(_flatlattice_ompl_type)
unset(_flatlattice_ompl_configs)
unset(_flatlattice_ompl_lib)

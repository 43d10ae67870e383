# Finds OMPL and makes sure the imported target ompl::ompl exists.
# Debian's OMPL 1.5.2 config sets OMPL_INCLUDE_DIRS and OMPL_LIBRARIES but defines no
# target; newer OMPL versions define ompl::ompl themselves.  Used by the build and by the
# installed flatlattice-config.cmake, so consumers get the same target.
if(NOT TARGET ompl::ompl)
  find_package(ompl REQUIRED)
  if(NOT TARGET ompl::ompl)
    add_library(ompl::ompl INTERFACE IMPORTED)
    set_target_properties(ompl::ompl PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
      INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES}")
  endif()
endif()

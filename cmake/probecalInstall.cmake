# Install rules: headers, libraries, the tool, and a probecalConfig.cmake so
# that find_package(probecal) gives probecal::core, probecal::core_c and
# probecal::probecal, and find_package(probecal COMPONENTS core) the first two
# (needing Eigen alone). The core's targets are an export set of their own.
include(CMakePackageConfigHelpers)

set(PROBECAL_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/probecal"
    CACHE STRING "Where probecalConfig.cmake is installed")

install(DIRECTORY include/probecal DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")

set(_probecal_export_sets probecalCoreTargets:probecal_core:probecal_core_c)
if(TARGET probecal)
  list(APPEND _probecal_export_sets probecalTargets:probecal)
endif()
foreach(_set IN LISTS _probecal_export_sets)
  string(REPLACE ":" ";" _targets "${_set}")
  list(POP_FRONT _targets _export)
  install(TARGETS ${_targets}
          EXPORT ${_export}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT ${_export} NAMESPACE probecal::
          DESTINATION ${PROBECAL_INSTALL_CMAKEDIR})
endforeach()

if(TARGET probecal_cli)
  install(TARGETS probecal_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

configure_package_config_file(cmake/probecalConfig.cmake.in
  "${PROJECT_BINARY_DIR}/probecalConfig.cmake"
  INSTALL_DESTINATION ${PROBECAL_INSTALL_CMAKEDIR})
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/probecalConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/probecalConfig.cmake"
              "${PROJECT_BINARY_DIR}/probecalConfigVersion.cmake"
        DESTINATION ${PROBECAL_INSTALL_CMAKEDIR})

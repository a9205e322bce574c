# Install rules: headers, libraries, the tool, and a probecalConfig.cmake so
# that find_package(probecal) gives probecal::core, probecal::core_c and
# probecal::probecal.
include(CMakePackageConfigHelpers)

set(PROBECAL_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/probecal"
    CACHE STRING "Where probecalConfig.cmake is installed")

install(DIRECTORY include/probecal DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")

install(TARGETS probecal_core probecal_core_c probecal
        EXPORT probecalTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

if(TARGET probecal_cli)
  install(TARGETS probecal_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

install(EXPORT probecalTargets NAMESPACE probecal::
        DESTINATION ${PROBECAL_INSTALL_CMAKEDIR})

configure_package_config_file(cmake/probecalConfig.cmake.in
  "${PROJECT_BINARY_DIR}/probecalConfig.cmake"
  INSTALL_DESTINATION ${PROBECAL_INSTALL_CMAKEDIR})
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/probecalConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/probecalConfig.cmake"
              "${PROJECT_BINARY_DIR}/probecalConfigVersion.cmake"
        DESTINATION ${PROBECAL_INSTALL_CMAKEDIR})

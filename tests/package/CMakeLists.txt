# Package tests: install the build tree into a scratch prefix, then configure,
# build and run a small consumer project against it with find_package.
set(_prefix "${CMAKE_CURRENT_BINARY_DIR}/install")

add_test(NAME package.install
  COMMAND ${CMAKE_COMMAND} --install "${PROJECT_BINARY_DIR}" --prefix "${_prefix}")
set_tests_properties(package.install PROPERTIES
  LABELS package FIXTURES_SETUP probecal_installed)

add_test(NAME package.consumer
  COMMAND ${CMAKE_CTEST_COMMAND}
    --build-and-test "${CMAKE_CURRENT_SOURCE_DIR}/consumer"
                     "${CMAKE_CURRENT_BINARY_DIR}/consumer"
    --build-generator "${CMAKE_GENERATOR}"
    --build-options "-DCMAKE_PREFIX_PATH=${_prefix}" "-DCMAKE_BUILD_TYPE=Release"
    --test-command ctest --output-on-failure)
set_tests_properties(package.consumer PROPERTIES
  LABELS package FIXTURES_REQUIRED probecal_installed)

# find_package(probecal COMPONENTS core) with Ceres and nlohmann_json not to
# be found: on the full install, and on a core-only build's install.
set(_core_prefix "${CMAKE_CURRENT_BINARY_DIR}/core-only-install")
add_test(NAME package.core_only_install
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DBUILD=${CMAKE_CURRENT_BINARY_DIR}/core-only-build
          -DPREFIX=${_core_prefix}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/core_only_install.cmake)
set_tests_properties(package.core_only_install PROPERTIES
  LABELS package FIXTURES_SETUP probecal_core_installed)
foreach(_install full core_only)
  if(_install STREQUAL "full")
    set(_install_prefix ${_prefix})
    set(_fixture probecal_installed)
  else()
    set(_install_prefix ${_core_prefix})
    set(_fixture probecal_core_installed)
  endif()
  add_test(NAME package.core_component_of_${_install}_install
    COMMAND ${CMAKE_CTEST_COMMAND}
      --build-and-test "${CMAKE_CURRENT_SOURCE_DIR}/consumer_core"
                       "${CMAKE_CURRENT_BINARY_DIR}/consumer_core_${_install}"
      --build-generator "${CMAKE_GENERATOR}"
      --build-options "-DCMAKE_PREFIX_PATH=${_install_prefix}"
                      "-DCMAKE_BUILD_TYPE=Release"
                      "-DEXPECT_CORE_ONLY_INSTALL=$<STREQUAL:${_install},core_only>"
                      -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON
                      -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON
      --test-command ctest --output-on-failure)
  set_tests_properties(package.core_component_of_${_install}_install PROPERTIES
    LABELS package FIXTURES_REQUIRED ${_fixture})
endforeach()

if(TARGET probecal_cli)
  add_test(NAME package.installed_tool COMMAND "${_prefix}/bin/probecal" --version)
  set_tests_properties(package.installed_tool PROPERTIES
    LABELS package FIXTURES_REQUIRED probecal_installed
    PASS_REGULAR_EXPRESSION "probecal [0-9]+\\.[0-9]+\\.[0-9]+")
endif()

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

if(TARGET probecal_cli)
  add_test(NAME package.installed_tool COMMAND "${_prefix}/bin/probecal" --version)
  set_tests_properties(package.installed_tool PROPERTIES
    LABELS package FIXTURES_REQUIRED probecal_installed
    PASS_REGULAR_EXPRESSION "probecal [0-9]+\\.[0-9]+\\.[0-9]+")
endif()

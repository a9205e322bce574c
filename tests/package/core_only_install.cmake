# Builds the project core-only (PROBECAL_CORE_ONLY, Ceres and nlohmann_json
# not searched for) in BUILD and installs it into PREFIX.
#   cmake -DSOURCE_DIR= -DBUILD= -DPREFIX= -P core_only_install.cmake
include(${SOURCE_DIR}/tests/firmware/sub_build.cmake)
sub_build(SOURCE ${SOURCE_DIR} BUILD ${BUILD}
  ARGS -DPROBECAL_CORE_ONLY=ON -DPROBECAL_BUILD_TESTS=OFF
       -DCMAKE_BUILD_TYPE=Release
       -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON
       -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON
       -DCMAKE_DISABLE_FIND_PACKAGE_CLI11=ON)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${PREFIX}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "installing ${BUILD} failed:\n${out}")
endif()

# A downstream firmware-side project that asks for the core component only:
# it must configure without Ceres or nlohmann_json (the package tests disable
# finding them) and must not get probecal::probecal. With
# EXPECT_CORE_ONLY_INSTALL the install is a core-only build's, where the full
# component is absent.
cmake_minimum_required(VERSION 3.22)
project(probecal_consumer_core LANGUAGES C CXX)

find_package(probecal 0.1 REQUIRED COMPONENTS core)
if(TARGET probecal::probecal)
  message(FATAL_ERROR "COMPONENTS core loaded probecal::probecal")
endif()
if(EXPECT_CORE_ONLY_INSTALL)
  find_package(probecal 0.1 QUIET COMPONENTS full)
  if(probecal_FOUND)
    message(FATAL_ERROR "a core-only install claims the full component")
  endif()
endif()

set(_consumer ${CMAKE_CURRENT_SOURCE_DIR}/../consumer)
add_executable(consumer_core_only ${_consumer}/consumer_core_only.cc)
target_link_libraries(consumer_core_only PRIVATE probecal::core)
target_compile_options(consumer_core_only PRIVATE -fno-exceptions -fno-rtti)
target_compile_features(consumer_core_only PRIVATE cxx_std_17)

add_executable(consumer_c ${_consumer}/consumer.c)
target_link_libraries(consumer_c PRIVATE probecal::core_c)
set_target_properties(consumer_c PROPERTIES LINKER_LANGUAGE CXX)

enable_testing()
add_test(NAME consumer_core_only COMMAND consumer_core_only)
add_test(NAME consumer_c COMMAND consumer_c)

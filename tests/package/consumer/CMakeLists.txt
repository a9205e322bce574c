# A downstream project that uses an installed probecal through find_package:
# a C++ program on probecal::probecal and probecal::core, and a C program on
# probecal::core_c (as C firmware would).
cmake_minimum_required(VERSION 3.22)
project(probecal_consumer LANGUAGES C CXX)

find_package(probecal 0.1 REQUIRED)

add_executable(consumer_cpp consumer.cc)
target_link_libraries(consumer_cpp PRIVATE probecal::probecal)
target_compile_features(consumer_cpp PRIVATE cxx_std_17)

add_executable(consumer_core_only consumer_core_only.cc)
target_link_libraries(consumer_core_only PRIVATE probecal::core)
target_compile_options(consumer_core_only PRIVATE -fno-exceptions -fno-rtti)
target_compile_features(consumer_core_only PRIVATE cxx_std_17)

add_executable(consumer_c consumer.c)
target_link_libraries(consumer_c PRIVATE probecal::core_c)
set_target_properties(consumer_c PROPERTIES LINKER_LANGUAGE CXX)

enable_testing()
add_test(NAME consumer_cpp COMMAND consumer_cpp)
add_test(NAME consumer_core_only COMMAND consumer_core_only)
add_test(NAME consumer_c COMMAND consumer_c)

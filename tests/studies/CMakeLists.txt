# The studies of the richer probe models (label `sim`): data from an
# independent generator (generate_studies.py, Python 3 standard library only),
# written at test time by the `studies.generate` fixture, then calibrated
# through the library and checked against the Cramer-Rao bound.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(probecal_studies_data ${CMAKE_CURRENT_BINARY_DIR}/data)

add_test(NAME studies.generate
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/generate_studies.py
          ${probecal_studies_data})
set_tests_properties(studies.generate PROPERTIES
  LABELS sim FIXTURES_SETUP probecal_studies_data)

# probecal_add_gtest's registration, with the generator as a fixture.
add_executable(studies_test studies_test.cc)
target_link_libraries(studies_test PRIVATE GTest::gtest_main
  probecal::probecal nlohmann_json::nlohmann_json)
target_compile_definitions(studies_test PRIVATE
  PROBECAL_STUDIES_DATA_DIR="${probecal_studies_data}")
gtest_discover_tests(studies_test
  TEST_PREFIX studies.
  PROPERTIES LABELS sim FIXTURES_REQUIRED probecal_studies_data
  DISCOVERY_TIMEOUT 60)

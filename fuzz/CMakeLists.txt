# libFuzzer targets for the file readers (option PROBECAL_BUILD_FUZZERS;
# scripts/fuzz builds and runs them). Clang only.
#
# The readers are compiled again, with the fuzzers' coverage and sanitizer
# instrumentation, from the probecal library's own source list: the CSV
# fuzzer needs nothing else (no Ceres).
set(probecal_fuzz_flags -fsanitize=address,undefined -fno-sanitize-recover=all
  -fno-omit-frame-pointer -g)

get_target_property(probecal_sources probecal SOURCES)
set(reader_sources ${probecal_sources})
list(FILTER reader_sources INCLUDE REGEX
  "^src/(status|dataset|calibration/names|io/(atomic_file|csv[a-z_]*|points_csv|applied_csv|calibration_json[a-z_]*|strict_json|json_schema_reader|core_calibration|c_header_export))\\.cc$")
list(TRANSFORM reader_sources PREPEND ${PROJECT_SOURCE_DIR}/)
add_library(probecal_fuzz_readers STATIC ${reader_sources})
target_include_directories(probecal_fuzz_readers
  PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(probecal_fuzz_readers
  PUBLIC probecal_core PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(probecal_fuzz_readers PUBLIC
  ${probecal_fuzz_flags} -fsanitize=fuzzer-no-link)
target_link_options(probecal_fuzz_readers PUBLIC ${probecal_fuzz_flags})

function(probecal_fuzzer name)
  add_executable(${name} ${name}.cc)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE probecal_fuzz_readers ${ARGN})
endfunction()

probecal_fuzzer(csv_reader_fuzzer)
# The calibration reader's enum names are in src/calibration/names.cc,
# free of Ceres: neither fuzzer links the solver.
probecal_fuzzer(calibration_json_fuzzer)

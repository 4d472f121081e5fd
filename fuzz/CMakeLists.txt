# Fuzz targets (clang's libFuzzer). Configure with clang and FLEXPLAN_BUILD_FUZZERS=ON; the whole
# build should then carry -fsanitize=fuzzer-no-link (coverage of the libraries) and a sanitizer,
# see scripts/fuzz.sh.
add_executable(problem_loader_fuzzer problem_loader_fuzzer.cpp)
target_link_libraries(problem_loader_fuzzer PRIVATE flexplan::planning flexplan_warnings)
target_compile_options(problem_loader_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(problem_loader_fuzzer PRIVATE -fsanitize=fuzzer)

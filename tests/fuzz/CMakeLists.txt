# libFuzzer targets (CRYPTOMATTE_FUZZ=ON, clang only): scripts/fuzz builds them into
# build-sanitized/ and runs each on a copy of corpus/<target>/. See docs/robustness.md.
# The libraries they drive have coverage instrumentation (cryptomatte_fuzz_coverage); the
# targets add the libFuzzer driver.
set(_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                -fno-omit-frame-pointer -g)
add_custom_target(cryptomatte_fuzzers)
function(cryptomatte_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${_fuzz_flags})
  target_link_options(${name} PRIVATE ${_fuzz_flags})
  target_link_libraries(${name} PRIVATE ${ARGN})
  add_dependencies(cryptomatte_fuzzers ${name})
endfunction()

cryptomatte_fuzz_target(fuzz_manifest cryptomatte::core)
cryptomatte_fuzz_target(fuzz_matte_list cryptomatte::core)
cryptomatte_fuzz_target(fuzz_exr cryptomatte::core)
if(TARGET cryptomatte_renderer)
  cryptomatte_fuzz_target(fuzz_scene cryptomatte_renderer)
endif()

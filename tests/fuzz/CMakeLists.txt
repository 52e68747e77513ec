# tests/fuzz/<name>_fuzz.cpp defines LLVMFuzzerTestOneInput; tests/fuzz/corpus/<name>/ is its small seed corpus.
# With HILGATE_FUZZ (clang) each builds as a libFuzzer binary; otherwise as a replayer that runs the corpus
# through the target under CTest, so every build checks the corpus still passes.
file(GLOB HILGATE_FUZZERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(source ${HILGATE_FUZZERS})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" corpus ${name})
  if(HILGATE_FUZZ)
    add_executable(${name} ${source})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    add_executable(${name} ${source} replay_main.cpp)
    add_test(NAME fuzz.${corpus} COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
  endif()
  target_link_libraries(${name} PRIVATE hilgate_protocol hilgate_warnings)
endforeach()

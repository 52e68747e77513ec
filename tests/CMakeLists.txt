# One doctest binary per layer (tests/<layer>/*_test.cpp), integration tests with real peers
# (tests/integration/*_test.{sh,py}), fuzz targets (tests/fuzz/*_fuzz.cpp) and the VM harness (tests/vm/).
find_package(doctest REQUIRED)

add_library(hilgate_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(hilgate_doctest_main PUBLIC doctest::doctest)

function(hilgate_layer_test layer)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${layer} ${sources})
  target_link_libraries(test_${layer} PRIVATE hilgate_doctest_main ${ARGN} hilgate_warnings)
  target_compile_definitions(test_${layer} PRIVATE HILGATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME ${layer} COMMAND test_${layer})
endfunction()

if(NOT HILGATE_FUZZ)
  hilgate_layer_test(protocol hilgate_protocol)
  hilgate_layer_test(models hilgate_models)
  if(HILGATE_HARDWARE)
    hilgate_layer_test(drivers hilgate_drivers)
    hilgate_layer_test(bridge hilgate_bridge)
    add_subdirectory(integration)
    add_subdirectory(vm)
  endif()
endif()
add_subdirectory(fuzz)

# Every tests/integration/*_test.sh and *_test.py is one CTest test; it finds the binary in $HILGATE.
file(GLOB HILGATE_INTEGRATION_TESTS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*_test.sh ${CMAKE_CURRENT_SOURCE_DIR}/*_test.py)
# Python tests run under Debian's interpreter, where the python3-* peers are installed (not a pyenv's).
find_program(HILGATE_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT HILGATE_PYTHON)
  find_program(HILGATE_PYTHON python3 REQUIRED)
endif()
foreach(script ${HILGATE_INTEGRATION_TESTS})
  get_filename_component(name ${script} NAME_WE)
  if(script MATCHES "\\.py$")
    add_test(NAME integration.${name} COMMAND ${HILGATE_PYTHON} ${script})
  else()
    add_test(NAME integration.${name} COMMAND bash ${script})
  endif()
  set_tests_properties(integration.${name} PROPERTIES
    ENVIRONMENT "HILGATE=$<TARGET_FILE:hilgate>;HILGATE_SOURCE_DIR=${PROJECT_SOURCE_DIR};HILGATE_BUILD_DIR=${CMAKE_BINARY_DIR}"
    TIMEOUT 300)
endforeach()
# `hilgate demo` uses fixed paths (/tmp/hilgate-demo) and ports (15020, 15021): one demo at a time.
foreach(name demo_test rss_test demo_closed_loop_test)
  if(TEST integration.${name})
    set_tests_properties(integration.${name} PROPERTIES RESOURCE_LOCK hilgate-demo)
  endif()
endforeach()

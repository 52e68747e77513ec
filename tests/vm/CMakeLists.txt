# The qemu VM harness for kernel buses (real SocketCAN, 16550 UARTs, FTDI USB serial): see tests/vm/README.md.
# Every tests/vm/*_vmtest.sh is one CTest test `vm.<name>`, run inside the VM by run-in-vm.sh; a line
# `# vm-options: --uart-pair --ftdi SERIAL ...` in the script passes options to the harness. The tests are
# never skipped: a machine without qemu fails them (CI installs tools/deps/test.txt).
file(GLOB HILGATE_VM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_vmtest.sh)
set(HILGATE_VM_ENV
  "HILGATE=$<TARGET_FILE:hilgate>"
  "HILGATE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "HILGATE_BUILD_DIR=${CMAKE_BINARY_DIR}")
if(TARGET test_drivers)
  list(APPEND HILGATE_VM_ENV "HILGATE_TEST_DRIVERS=$<TARGET_FILE:test_drivers>")
endif()
if(TARGET bench_can_forward)
  list(APPEND HILGATE_VM_ENV "HILGATE_CAN_FORWARD=$<TARGET_FILE:bench_can_forward>")
endif()
foreach(script ${HILGATE_VM_TESTS})
  get_filename_component(name ${script} NAME_WE)
  string(REGEX REPLACE "_vmtest$" "" name ${name})
  file(STRINGS ${script} options_line REGEX "^# vm-options:" LIMIT_COUNT 1)
  string(REGEX REPLACE "^# vm-options:[ ]*" "" options "${options_line}")
  separate_arguments(options UNIX_COMMAND "${options}")
  add_test(NAME vm.${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-in-vm.sh ${options} -- bash ${script})
  # One VM at a time: the machine has 2 cores, and the performance test measures latency.
  set_tests_properties(vm.${name} PROPERTIES ENVIRONMENT "${HILGATE_VM_ENV}" TIMEOUT 900
    RESOURCE_LOCK hilgate_vm LABELS vm)
endforeach()

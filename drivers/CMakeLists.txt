# Two targets, split by what they may link: pure protocol codecs (arinc429/, can/, modbus/) use only the
# standard library (and toml++ for their own data files); transports are each named after the one system
# library they wrap (serial/ -> libserialport + termios, net/ -> TCP sockets, socketcan/, libmodbus/, gpiod/). sched/ holds the
# thread placement: its CPU-list parser is pure, the placement itself is sched(7) and pthreads.
file(GLOB_RECURSE HILGATE_PROTOCOL_SOURCES CONFIGURE_DEPENDS arinc429/*.cpp can/*.cpp modbus/*.cpp sched/cpu_list.cpp)

# The default ARINC-429 label database is a data file; it is compiled in so hilgate runs with no files.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/arinc429/labels.toml HILGATE_DEFAULT_LABELS)
configure_file(arinc429/default_labels.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_labels.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS arinc429/labels.toml)

add_library(hilgate_protocol STATIC ${HILGATE_PROTOCOL_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/default_labels.cpp)
target_include_directories(hilgate_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hilgate_protocol PUBLIC tl::expected PRIVATE PkgConfig::TOMLPP hilgate_warnings)

if(HILGATE_HARDWARE)
  pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
  pkg_check_modules(LIBMODBUS REQUIRED IMPORTED_TARGET libmodbus)
  pkg_check_modules(LIBGPIOD REQUIRED IMPORTED_TARGET libgpiod)
  file(GLOB_RECURSE HILGATE_DRIVER_SOURCES CONFIGURE_DEPENDS serial/*.cpp net/*.cpp socketcan/*.cpp libmodbus/*.cpp gpiod/*.cpp
       sched/placement.cpp)
  add_library(hilgate_drivers STATIC ${HILGATE_DRIVER_SOURCES})
  target_link_libraries(hilgate_drivers
    PUBLIC hilgate_protocol
    PRIVATE PkgConfig::LIBSERIALPORT PkgConfig::LIBMODBUS PkgConfig::LIBGPIOD hilgate_warnings util)
endif()

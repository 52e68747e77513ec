# The engine, configuration, recorder, report, control and the CLI commands; main.cpp is the thin shell.
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
# The web console's server: Debian builds cpp-httplib as a shared library, so only its declarations compile here.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# The console's plot library is Debian's libjs-dygraphs, served from where the package installs it.
find_path(HILGATE_DYGRAPHS_DIR dygraph.min.js PATHS /usr/share/javascript/dygraphs NO_DEFAULT_PATH REQUIRED)
file(GLOB_RECURSE HILGATE_BRIDGE_SOURCES CONFIGURE_DEPENDS *.cpp)
list(REMOVE_ITEM HILGATE_BRIDGE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
# The demo bench is a data file (examples/demo.toml) compiled in, so `hilgate demo` needs no files.
file(READ ${PROJECT_SOURCE_DIR}/examples/demo.toml HILGATE_DEMO_TOML)
file(READ ${PROJECT_SOURCE_DIR}/examples/closed-loop.toml HILGATE_CLOSED_LOOP_TOML)
configure_file(demo_config.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/demo_config.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/demo.toml
             ${PROJECT_SOURCE_DIR}/examples/closed-loop.toml)
# The shipped stimulus profiles (stimulus/profiles/*.toml) are data compiled in, selected by name.
file(GLOB HILGATE_PROFILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stimulus/profiles/*.toml)
list(SORT HILGATE_PROFILES)
set(HILGATE_PROFILE_ENTRIES "")
foreach(profile ${HILGATE_PROFILES})
  get_filename_component(name ${profile} NAME_WE)
  file(READ ${profile} text)
  string(APPEND HILGATE_PROFILE_ENTRIES "    {\"${name}\", R\"hilgate_profile(${text})hilgate_profile\"},\n")
endforeach()
list(LENGTH HILGATE_PROFILES HILGATE_PROFILE_COUNT)
configure_file(stimulus/profiles.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/stimulus_profiles.cpp @ONLY)
# The web console's page (web/page/*) is compiled in, index.html at "/".
file(GLOB HILGATE_PAGE_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/page/*)
list(SORT HILGATE_PAGE_FILES)
set(HILGATE_PAGE_ENTRIES "")
foreach(page ${HILGATE_PAGE_FILES})
  get_filename_component(name ${page} NAME)
  get_filename_component(ext ${page} EXT)
  set(type "text/plain")
  if(ext STREQUAL ".html")
    set(type "text/html; charset=utf-8")
  elseif(ext STREQUAL ".js")
    set(type "text/javascript; charset=utf-8")
  elseif(ext STREQUAL ".css")
    set(type "text/css; charset=utf-8")
  endif()
  if(name STREQUAL "index.html")
    set(name "")
  endif()
  file(READ ${page} text)
  string(APPEND HILGATE_PAGE_ENTRIES "    {\"/${name}\", \"${type}\", R\"hilgate_page(${text})hilgate_page\"},\n")
endforeach()
list(LENGTH HILGATE_PAGE_FILES HILGATE_PAGE_COUNT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${HILGATE_PAGE_FILES})
configure_file(web/page_files.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/web_page_files.cpp @ONLY)
add_library(hilgate_bridge STATIC ${HILGATE_BRIDGE_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/demo_config.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/stimulus_profiles.cpp ${CMAKE_CURRENT_BINARY_DIR}/web_page_files.cpp)
target_link_libraries(hilgate_bridge
  PUBLIC hilgate_drivers hilgate_models hilgate_protocol fmt::fmt nlohmann_json::nlohmann_json CLI11::CLI11
         PkgConfig::TOMLPP PkgConfig::SQLITE3 PkgConfig::MOSQUITTO
  PRIVATE hilgate_warnings PkgConfig::HTTPLIB)
target_compile_definitions(hilgate_bridge PUBLIC HILGATE_VERSION_STRING="${PROJECT_VERSION}")

add_executable(hilgate main.cpp)
target_link_libraries(hilgate PRIVATE hilgate_bridge hilgate_warnings)
set_target_properties(hilgate PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Truth, error processes, the seed's sensor models, integrated processing and the fault set: Eigen only.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
file(GLOB_RECURSE HILGATE_MODEL_SOURCES CONFIGURE_DEPENDS *.cpp)
add_library(hilgate_models STATIC ${HILGATE_MODEL_SOURCES})
target_include_directories(hilgate_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hilgate_models PUBLIC Eigen3::Eigen PRIVATE hilgate_warnings)

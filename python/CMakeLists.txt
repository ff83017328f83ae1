# The private extension module liftoff._core, installed into the liftoff package.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
file(GLOB LIFTOFF_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_core MODULE ${LIFTOFF_BINDING_SOURCES})
target_link_libraries(_core PRIVATE liftoff::core)
target_compile_definitions(_core PRIVATE LIFTOFF_VERSION="${PROJECT_VERSION}")
install(TARGETS _core DESTINATION liftoff)

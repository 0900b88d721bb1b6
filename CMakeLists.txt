# boomplan's compiled Newton kernel (boomplan._newton_kernel), built by scikit-build-core.
# Pinocchio (headers and libpinocchio_default) and its Eigen and Boost headers come from
# the cmeel prefix of the `libpinocchio`, `cmeel-eigen` and `cmeel-boost` wheels; DAQP's
# C sources are vendored in third_party/daqp (MIT licence).
cmake_minimum_required(VERSION 3.18)
project(boomplan_kernel LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)

# The cmeel prefix (site-packages/cmeel.prefix) on the build interpreter's path that holds
# Pinocchio's headers (pip's isolated build environment, or the venv without isolation).
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c "import os, sys; print(next(os.path.join(p, 'cmeel.prefix') for p in sys.path if os.path.isfile(os.path.join(p, 'cmeel.prefix', 'include', 'pinocchio', 'config.hpp'))))"
  OUTPUT_VARIABLE CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
message(STATUS "cmeel prefix: ${CMEEL_PREFIX}")
# Pinocchio's full CMake config wants urdfdom, coal, assimp... configs the wheels do not
# all ship; the kernel needs only its headers (Eigen's and Boost's beside them, with the
# definitions of pinocchio::pinocchio_headers) and libpinocchio_default, found here.
find_path(PINOCCHIO_INCLUDE_DIR pinocchio/config.hpp PATHS "${CMEEL_PREFIX}/include" NO_DEFAULT_PATH REQUIRED)
find_path(EIGEN3_INCLUDE_DIR Eigen/Core PATHS "${CMEEL_PREFIX}/include/eigen3" NO_DEFAULT_PATH REQUIRED)
find_path(BOOST_INCLUDE_DIR boost/variant.hpp PATHS "${CMEEL_PREFIX}/include" NO_DEFAULT_PATH REQUIRED)
file(STRINGS "${PINOCCHIO_INCLUDE_DIR}/pinocchio/config.hpp" PINOCCHIO_VERSION_LINE
  REGEX "define PINOCCHIO_VERSION \"")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" PINOCCHIO_FOUND_VERSION "${PINOCCHIO_VERSION_LINE}")
message(STATUS "Pinocchio ${PINOCCHIO_FOUND_VERSION} headers: ${PINOCCHIO_INCLUDE_DIR}")
if(NOT PINOCCHIO_FOUND_VERSION MATCHES "^4\\.1\\.")
  message(FATAL_ERROR "boomplan's kernel is built against Pinocchio 4.1, found ${PINOCCHIO_FOUND_VERSION}")
endif()

execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
find_package(nanobind CONFIG REQUIRED)

# DAQP with the flags its own Python wheel is built with (setup.py of daqp 0.11.0), so
# that the kernel's steps equal those of the daqp-native backend.
file(GLOB DAQP_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/third_party/daqp/src/*.c")
add_library(daqp_vendored STATIC ${DAQP_SOURCES})
target_include_directories(daqp_vendored PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/third_party/daqp/include")
target_compile_options(daqp_vendored PRIVATE -O3 -fassociative-math -fno-signed-zeros -fno-trapping-math)
target_compile_definitions(daqp_vendored PRIVATE PROFILING)
set_target_properties(daqp_vendored PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(daqp_vendored PRIVATE m)

# NOMINSIZE: nanobind builds modules for size (-Os) unless told. At -Os the inlined Eigen and
# Pinocchio code ran slower: the kernel's CRBA 17 us against 3.6 us at -O3 on the paper's boom,
# a 10 m path of WNI's closed form ~3.2 against ~1.8 ms, AWNI-QP ~3.2 against ~2.5 ms (cases
# 4-6; the same source built both ways, alternated, 2026-12-17). The plans are the same to the bit.
nanobind_add_module(_newton_kernel NB_STATIC NOMINSIZE kernel/newton_kernel.cpp)
# Pinocchio's headers, with its explicit template instantiations: the algorithms for the
# default model (double) are taken from libpinocchio_default.so of the libpinocchio wheel
# instead of being compiled here (half the compile time). It ties the kernel to that
# library's ABI: pyproject.toml pins `pin` (hence libpinocchio) to the minor version built
# against. At run time the library is the one `import pinocchio` has loaded (same
# soname), or found beside the package (site-packages/cmeel.prefix/lib).
target_include_directories(_newton_kernel SYSTEM PRIVATE
  "${PINOCCHIO_INCLUDE_DIR}" "${EIGEN3_INCLUDE_DIR}" "${BOOST_INCLUDE_DIR}")
target_compile_definitions(_newton_kernel PRIVATE
  BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30
  BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS BOOST_FUSION_INVOKE_MAX_ARITY=12)
find_library(PINOCCHIO_DEFAULT_LIBRARY pinocchio_default PATHS "${CMEEL_PREFIX}/lib" NO_DEFAULT_PATH REQUIRED)
target_compile_definitions(_newton_kernel PRIVATE PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION)
target_link_libraries(_newton_kernel PRIVATE daqp_vendored "${PINOCCHIO_DEFAULT_LIBRARY}")
target_link_options(_newton_kernel PRIVATE "LINKER:-rpath-link,${CMEEL_PREFIX}/lib")
set_target_properties(_newton_kernel PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
install(TARGETS _newton_kernel LIBRARY DESTINATION boomplan)
# The compiled control step (boomplan._control_kernel, kernel/control_kernel.cpp): its own
# module on the same headers, libpinocchio_default and vendored DAQP as the Newton kernel,
# a second translation unit that builds in parallel with the first.
nanobind_add_module(_control_kernel NB_STATIC NOMINSIZE kernel/control_kernel.cpp)
target_include_directories(_control_kernel SYSTEM PRIVATE
  "${PINOCCHIO_INCLUDE_DIR}" "${EIGEN3_INCLUDE_DIR}" "${BOOST_INCLUDE_DIR}")
get_target_property(_kernel_definitions _newton_kernel COMPILE_DEFINITIONS)
target_compile_definitions(_control_kernel PRIVATE ${_kernel_definitions})
# coal (libcoal of the libcoal wheel, which the `coal` Python bindings run on) measures the
# section-obstacle distances when the damper rows cannot be reused.
find_library(COAL_LIBRARY coal PATHS "${CMEEL_PREFIX}/lib" NO_DEFAULT_PATH REQUIRED)
target_link_libraries(_control_kernel PRIVATE daqp_vendored "${PINOCCHIO_DEFAULT_LIBRARY}" "${COAL_LIBRARY}")
target_link_options(_control_kernel PRIVATE "LINKER:-rpath-link,${CMEEL_PREFIX}/lib")
set_target_properties(_control_kernel PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
install(TARGETS _control_kernel LIBRARY DESTINATION boomplan)
# The bundled booms: the top-level urdf/ folder ships inside the package.
install(DIRECTORY urdf/ DESTINATION boomplan/urdf)

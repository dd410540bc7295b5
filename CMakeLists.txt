# The compiled IK-and-statics core (mc_gym._ik_core), built by scikit-build-core when
# the package installs. pinocchio's and coal's headers and libraries come from the
# `pin` wheel's cmeel prefix; Eigen's headers from `cmeel-eigen` or Debian's
# libeigen3-dev.
cmake_minimum_required(VERSION 3.18)
project(mc_gym_ik_core LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE nanobind_missing)
if(nanobind_missing)
  message(FATAL_ERROR "nanobind not found for ${Python_EXECUTABLE}: pip install nanobind")
endif()
find_package(nanobind CONFIG REQUIRED)

# pinocchio's Python module lives in <prefix>/lib/pythonX.Y/site-packages/pinocchio.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
          "import pathlib, pinocchio; print(pathlib.Path(pinocchio.__file__).parents[4])"
  OUTPUT_VARIABLE CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE pin_missing)
if(pin_missing OR NOT EXISTS "${CMEEL_PREFIX}/include/pinocchio/config.hpp")
  message(FATAL_ERROR "pinocchio's C++ headers not found: pip install pin (the cmeel wheel)")
endif()
find_path(EIGEN3_INCLUDE_DIR Eigen/Core
          PATHS "${CMEEL_PREFIX}/include/eigen3" /usr/include/eigen3 NO_DEFAULT_PATH)
if(NOT EIGEN3_INCLUDE_DIR)
  message(FATAL_ERROR
          "Eigen 3 headers not found: pip install cmeel-eigen, or apt-get install libeigen3-dev")
endif()
find_library(PINOCCHIO_LIBRARY pinocchio_default PATHS "${CMEEL_PREFIX}/lib" NO_DEFAULT_PATH)
find_library(COAL_LIBRARY coal PATHS "${CMEEL_PREFIX}/lib" NO_DEFAULT_PATH)
find_library(BOOST_PYTHON_LIBRARY
             boost_python${Python_VERSION_MAJOR}${Python_VERSION_MINOR}
             PATHS "${CMEEL_PREFIX}/lib" NO_DEFAULT_PATH)
if(NOT PINOCCHIO_LIBRARY OR NOT COAL_LIBRARY OR NOT BOOST_PYTHON_LIBRARY)
  message(FATAL_ERROR "libpinocchio_default, libcoal or libboost_python not in ${CMEEL_PREFIX}/lib: "
                      "pip install pin")
endif()

# DAQP's C sources (the QP steps of the SQP), from its source distribution on PyPI at the
# version of the `daqp` Python package; -DDAQP_SOURCE_DIR=<unpacked sdist> builds offline.
set(DAQP_VERSION 0.11.0)
set(DAQP_URL "https://files.pythonhosted.org/packages/c2/5d/6ae925a74c02e68a1356a49261dc42af98fa1cda75c16428e49cb7b1f0f9/daqp-${DAQP_VERSION}.tar.gz")
set(DAQP_SHA256 2f27baf18d2acca14186498e651b34e0bed455627e777d3fd8ba655e7e40f920)
if(NOT DAQP_SOURCE_DIR)
  set(DAQP_SOURCE_DIR "${CMAKE_BINARY_DIR}/daqp-${DAQP_VERSION}")
  set(archive "${CMAKE_BINARY_DIR}/daqp-${DAQP_VERSION}.tar.gz")
  if(NOT EXISTS "${DAQP_SOURCE_DIR}/csrc/include/api.h")
    file(DOWNLOAD "${DAQP_URL}" "${archive}" EXPECTED_HASH SHA256=${DAQP_SHA256} STATUS fetched)
    list(GET fetched 0 fetch_failed)
    if(fetch_failed)
      message(FATAL_ERROR "DAQP's sources could not be downloaded from ${DAQP_URL} (${fetched}): "
                          "download and unpack them, then build with -C cmake.define.DAQP_SOURCE_DIR=<daqp-${DAQP_VERSION}>")
    endif()
    file(ARCHIVE_EXTRACT INPUT "${archive}" DESTINATION "${CMAKE_BINARY_DIR}")
  endif()
endif()
file(GLOB daqp_sources "${DAQP_SOURCE_DIR}/csrc/src/*.c")
add_library(daqp_c STATIC ${daqp_sources})
target_include_directories(daqp_c PUBLIC "${DAQP_SOURCE_DIR}/csrc/include")
# As the daqp Python package builds them (daqp's setup.py), so both give the same steps.
target_compile_options(daqp_c PRIVATE -O3 -fassociative-math -fno-signed-zeros -fno-trapping-math)
set_target_properties(daqp_c PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)

nanobind_add_module(_ik_core NB_STATIC NOMINSIZE src/ik_core/module.cpp src/ik_core/statics_problem.cpp
                    src/ik_core/collision_pairs.cpp src/ik_core/sqp.cpp src/ik_core/daqp_step.cpp)
target_include_directories(_ik_core SYSTEM PRIVATE "${CMEEL_PREFIX}/include" "${EIGEN3_INCLUDE_DIR}")
# As pinocchio's CMake targets define them (the precompiled templates of libpinocchio_default).
target_compile_definitions(
  _ik_core PRIVATE PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION BOOST_MPL_LIMIT_LIST_SIZE=30
                   BOOST_MPL_LIMIT_VECTOR_SIZE=30 BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
                   BOOST_FUSION_INVOKE_MAX_ARITY=12)
target_link_libraries(_ik_core PRIVATE daqp_c "${PINOCCHIO_LIBRARY}" "${COAL_LIBRARY}" "${BOOST_PYTHON_LIBRARY}")
# site-packages/mc_gym/_ik_core.so beside site-packages/cmeel.prefix/lib
set_target_properties(_ik_core PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
install(TARGETS _ik_core LIBRARY DESTINATION mc_gym)
# The scene, robot and agent configurations, for a wheel (a checkout reads configs/).
install(DIRECTORY configs/ DESTINATION mc_gym/configs PATTERN "README.md" EXCLUDE)

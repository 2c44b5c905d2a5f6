cmake_minimum_required(VERSION 3.22)
project(stepmap LANGUAGES C CXX VERSION 0.1.0)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "In-source builds are not supported: use `cmake -S . -B build`.")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(STEPMAP_WERROR "Treat warnings as errors" OFF)
option(STEPMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STEPMAP_BUILD_TESTS "Build the test suite" ON)
option(STEPMAP_BUILD_VIEWER "Build the windowed sample app (needs GLFW and Dear ImGui)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(StepmapHelpers)

find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
# CLI11 (Debian libcli11-dev, header only; its CMake package gives CLI11::CLI11): the programs' command line.
find_package(CLI11 CONFIG REQUIRED)
# meshoptimizer (Debian libmeshoptimizer-dev): the draw's vertex-cache-friendly triangle order.
find_package(meshoptimizer REQUIRED)
# Debian's OpenImageIO CMake package references tools from other packages; pkg-config is reliable.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(Threads REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

# Python 3 runs a shader generator at build time, and the end-to-end tests of the programs: pytest,
# reading images with Pillow and arrays with NumPy (Debian's python3-pytest, python3-pil and
# python3-numpy, which scripts/setup.sh installs). When the first python3 on PATH (a pyenv or other
# private interpreter, say) lacks them and Debian's /usr/bin/python3 has them, the build uses
# Debian's. -DPython3_EXECUTABLE=... chooses another.
set(STEPMAP_TEST_PYTHON_MODULES pytest PIL numpy)
# The modules of STEPMAP_TEST_PYTHON_MODULES that `python` cannot import, in `missing`.
function(stepmap_missing_test_modules python missing)
  string(REPLACE ";" "', '" names "${STEPMAP_TEST_PYTHON_MODULES}")
  execute_process(COMMAND ${python} -c "import importlib.util; print(' '.join(m for m in ['${names}'] if importlib.util.find_spec(m) is None))"
                  RESULT_VARIABLE failed OUTPUT_VARIABLE absent OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT failed EQUAL 0)
    set(absent "${STEPMAP_TEST_PYTHON_MODULES}")
  endif()
  separate_arguments(absent)
  set(${missing} "${absent}" PARENT_SCOPE)
endfunction()
if(STEPMAP_BUILD_TESTS AND NOT DEFINED CACHE{Python3_EXECUTABLE})
  find_program(STEPMAP_PATH_PYTHON3 python3)
  foreach(candidate ${STEPMAP_PATH_PYTHON3} /usr/bin/python3)
    stepmap_missing_test_modules(${candidate} missing)
    if(NOT missing)
      set(Python3_EXECUTABLE ${candidate} CACHE FILEPATH "Python 3 for the shader generator and the tests (with pytest, Pillow and NumPy)")
      break()
    endif()
  endforeach()
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
if(STEPMAP_BUILD_TESTS)
  stepmap_missing_test_modules(${Python3_EXECUTABLE} missing)
  if(missing)
    string(REPLACE ";" ", " missing "${missing}")
    message(FATAL_ERROR "The tests need pytest, Pillow (PIL) and NumPy; ${Python3_EXECUTABLE} cannot import ${missing}. "
                        "Install python3-pytest, python3-pil and python3-numpy (scripts/setup.sh does), choose another "
                        "interpreter with -DPython3_EXECUTABLE=..., or configure with -DSTEPMAP_BUILD_TESTS=OFF")
  endif()
endif()

add_subdirectory(shaders)
add_subdirectory(engine)
add_subdirectory(tools)
if(STEPMAP_BUILD_VIEWER AND EXISTS ${CMAKE_SOURCE_DIR}/samples/CMakeLists.txt)
  add_subdirectory(samples)
endif()
if(STEPMAP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

cmake_minimum_required(VERSION 3.25)
project(lightshafts VERSION 0.1.0 DESCRIPTION "Underwater shafts of light on Vulkan" LANGUAGES CXX)

if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LIGHTSHAFTS_BUILD_TOOLS "Build lightshafts-render, -compare, -bench" ${PROJECT_IS_TOP_LEVEL})
option(LIGHTSHAFTS_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(LIGHTSHAFTS_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()

if(LIGHTSHAFTS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Vulkan 1.3 REQUIRED COMPONENTS glslangValidator)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
# Wavefront OBJ meshes of scene.objects (Debian: libtinyobjloader-dev); the double-precision build.
find_package(tinyobjloader CONFIG REQUIRED)

# Warnings for our own targets only (never for consumers).
add_library(lightshafts_warnings INTERFACE)
target_compile_options(lightshafts_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)

add_subdirectory(shaders)
add_subdirectory(engine)

if(LIGHTSHAFTS_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

if(LIGHTSHAFTS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

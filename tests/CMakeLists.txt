find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# Test support: independent closed forms and image helpers (never the renderer's own maths).
file(GLOB support_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(lightshafts_test_support STATIC ${support_sources})
target_include_directories(lightshafts_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(lightshafts_test_support PUBLIC lightshafts::engine GTest::gtest PRIVATE lightshafts_warnings)

# VK_LAYER_LIGHTSHAFTS_fault: simulated device loss for the tools (tests/fault_layer).
add_subdirectory(fault_layer)

set(test_env
  "LIGHTSHAFTS_FAULT_LAYER_DIR=${CMAKE_CURRENT_BINARY_DIR}/fault_layer"
  "LIGHTSHAFTS_VALIDATION=1"
  "LIGHTSHAFTS_TEST_DATA=${CMAKE_CURRENT_SOURCE_DIR}/data"
  "LIGHTSHAFTS_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  "LP_NUM_THREADS=2")
# Sanitizer build: leak checking stays on for our code; third_party/sanitizers/lsan.supp lists the
# driver stack's process-lifetime allocations, and lavapipe and the validation layer are preloaded so
# that the Vulkan loader cannot unload them at vkDestroyInstance (which turns their static caches
# into unattributable leak reports, see lsan.supp). verify_asan_link_order=0 allows that preload ahead of libasan.
if(LIGHTSHAFTS_SANITIZE)
  find_library(LIGHTSHAFTS_LVP_LIBRARY vulkan_lvp)
  list(APPEND test_env
    "ASAN_OPTIONS=detect_leaks=1:verify_asan_link_order=0"
    "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/third_party/sanitizers/lsan.supp:print_suppressions=0"
    "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
  # The validation layer is kept loaded by a preloaded helper that dlopens it RTLD_NODELETE
  # (third_party/sanitizers/keep_layer_loaded.c says why; preloading the layer itself lets its vk*
  # entry points interpose the loader's).
  add_library(lightshafts_keep_layer_loaded SHARED ${PROJECT_SOURCE_DIR}/third_party/sanitizers/keep_layer_loaded.cpp)
  target_link_libraries(lightshafts_keep_layer_loaded PRIVATE ${CMAKE_DL_LIBS})
  # Uninstrumented (it is preloaded ahead of the ASan runtime), at a path the environment can name.
  target_compile_options(lightshafts_keep_layer_loaded PRIVATE -fno-sanitize=all)
  target_link_options(lightshafts_keep_layer_loaded PRIVATE -fno-sanitize=all)
  set_target_properties(lightshafts_keep_layer_loaded PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  set(preload "${PROJECT_BINARY_DIR}/lib/liblightshafts_keep_layer_loaded.so")
  if(LIGHTSHAFTS_LVP_LIBRARY)
    string(PREPEND preload "${LIGHTSHAFTS_LVP_LIBRARY}:")
  endif()
  list(APPEND test_env "LD_PRELOAD=${preload}")
endif()
set(test_env_list ${test_env})  # for add_test ENVIRONMENT, which takes the list as it is
# gtest_discover_tests of CMake 3.25 (PRE_TEST) keeps only the first element of a PROPERTIES
# ENVIRONMENT list, whatever the escaping, and shifts the properties after it (TIMEOUT,
# RESOURCE_LOCK were lost). The environment therefore goes into the test command itself:
# `cmake -E env ...` as the target's CROSSCOMPILING_EMULATOR, which discovery and every test use.
function(lightshafts_discover_tests target)
  set_target_properties(${target} PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_COMMAND};-E;env;${test_env}")
  if(TARGET lightshafts_keep_layer_loaded)
    add_dependencies(${target} lightshafts_keep_layer_loaded)
  endif()
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST NO_PRETTY_VALUES ${ARGN})
endfunction()

# Unit tests: no Vulkan device needed.
file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(lightshafts_unit_tests ${unit_sources})
target_link_libraries(lightshafts_unit_tests PRIVATE lightshafts_test_support GTest::gtest_main
  nlohmann_json::nlohmann_json lightshafts_warnings)
# Internal headers for tests of engine internals (e.g. gpu/requirements.h).
target_include_directories(lightshafts_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine/src ${PROJECT_SOURCE_DIR}/shaders/shared)
lightshafts_discover_tests(lightshafts_unit_tests)

# GPU tests: run the renderer on the Vulkan device (lavapipe in CI) with validation on.
file(GLOB gpu_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gpu/*.cpp)
if(gpu_sources)
  add_executable(lightshafts_gpu_tests ${gpu_sources})
  target_link_libraries(lightshafts_gpu_tests PRIVATE lightshafts_test_support GTest::gtest_main
    nlohmann_json::nlohmann_json lightshafts_warnings)
  target_include_directories(lightshafts_gpu_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)  # gpu::resultName
  lightshafts_discover_tests(lightshafts_gpu_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# CLI tests drive the built tools as a user would.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
if(cli_sources AND LIGHTSHAFTS_BUILD_TOOLS)
  add_executable(lightshafts_cli_tests ${cli_sources})
  # OpenImageIO only to read the EXRs the host example writes (compare_test writes its own).
  include(${PROJECT_SOURCE_DIR}/third_party/openimageio/FindOpenImageIOFixed.cmake)
  target_link_libraries(lightshafts_cli_tests PRIVATE lightshafts_test_support GTest::gtest_main nlohmann_json::nlohmann_json
    OpenImageIO::OpenImageIO lightshafts_warnings)
  # tools/plot.py's test runs Debian's python3 (where apt puts python3-matplotlib) before any other on
  # PATH (a pyenv's, say); it is skipped where that python3 has no matplotlib.
  find_program(LIGHTSHAFTS_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(LIGHTSHAFTS_PYTHON3 python3)
  set(cli_python3 "")
  if(LIGHTSHAFTS_PYTHON3)
    set(cli_python3 "${LIGHTSHAFTS_PYTHON3}")
  endif()
  target_compile_definitions(lightshafts_cli_tests PRIVATE LIGHTSHAFTS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    LIGHTSHAFTS_PYTHON3="${cli_python3}")
  add_dependencies(lightshafts_cli_tests lightshafts-render VkLayer_lightshafts_fault)
  foreach(tool lightshafts-compare lightshafts-bench lightshafts-host-example)
    if(TARGET ${tool})
      add_dependencies(lightshafts_cli_tests ${tool})
    endif()
  endforeach()
  lightshafts_discover_tests(lightshafts_cli_tests PROPERTIES TIMEOUT 600)
endif()

# The installed package: cmake --install into a fresh prefix, build tests/install/consumer against
# it with find_package(lightshafts CONFIG REQUIRED) and run it.
# A shot on a real scheduler: a single-node Slurm started by the test (skipped, saying why, where it
# cannot start; docs/farm.md).
if(LIGHTSHAFTS_BUILD_TOOLS)
  add_test(NAME farm.slurm_array_shot_equals_sequential
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/farm/slurm_array_test.sh $<TARGET_FILE_DIR:lightshafts-render> ${PROJECT_SOURCE_DIR})
  set_tests_properties(farm.slurm_array_shot_equals_sequential PROPERTIES ENVIRONMENT "${test_env_list}" TIMEOUT 400
    SKIP_RETURN_CODE 77 RESOURCE_LOCK slurm)
endif()

set(install_test_flags "")
if(LIGHTSHAFTS_SANITIZE)
  set(install_test_flags "-fsanitize=address,undefined")
endif()
add_test(NAME install.consumer
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test
          -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install/consumer "-DGENERATOR=${CMAKE_GENERATOR}"
          -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM} -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DBUILD_TYPE=$<CONFIG>
          "-DCXX_FLAGS=${install_test_flags}" -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.cmake)
set_tests_properties(install.consumer PROPERTIES ENVIRONMENT "${test_env_list}" TIMEOUT 300)

# The viewer, scripted under Xvfb (tests/view): skipped where xvfb-run or a display cannot be had.
# One Xvfb at a time (RESOURCE_LOCK): parallel xvfb-run -a calls can race for a server number.
if(TARGET lightshafts-view)
  add_executable(lightshafts_view_tests ${CMAKE_CURRENT_SOURCE_DIR}/view/view_test.cpp)
  target_link_libraries(lightshafts_view_tests PRIVATE lightshafts_test_support lightshafts_tool_common GTest::gtest_main lightshafts_warnings)
  add_dependencies(lightshafts_view_tests lightshafts-view lightshafts-render VkLayer_lightshafts_fault)
  lightshafts_discover_tests(lightshafts_view_tests PROPERTIES TIMEOUT 300 RESOURCE_LOCK xvfb)
endif()

find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# Test support: independent closed forms and image helpers (never the renderer's own maths).
file(GLOB support_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(lightshafts_test_support STATIC ${support_sources})
target_include_directories(lightshafts_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(lightshafts_test_support PUBLIC lightshafts::engine GTest::gtest PRIVATE lightshafts_warnings)

set(test_env
  "LIGHTSHAFTS_VALIDATION=1"
  "LIGHTSHAFTS_TEST_DATA=${CMAKE_CURRENT_SOURCE_DIR}/data"
  "LIGHTSHAFTS_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  "LP_NUM_THREADS=2")
# Sanitizer build: leak checking stays on for our code; third_party/sanitizers/lsan.supp lists the
# driver stack's process-lifetime allocations, and lavapipe is preloaded so that the Vulkan loader
# cannot unload it at vkDestroyInstance (which turns its static caches into unattributable leak
# reports, see lsan.supp). verify_asan_link_order=0 allows that preload ahead of libasan.
if(LIGHTSHAFTS_SANITIZE)
  find_library(LIGHTSHAFTS_LVP_LIBRARY vulkan_lvp)
  list(APPEND test_env
    "ASAN_OPTIONS=detect_leaks=1:verify_asan_link_order=0"
    "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/third_party/sanitizers/lsan.supp:print_suppressions=0"
    "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
  if(LIGHTSHAFTS_LVP_LIBRARY)
    list(APPEND test_env "LD_PRELOAD=${LIGHTSHAFTS_LVP_LIBRARY}")
  endif()
endif()
# The environment reaches each test (and its discovery) through a launcher, `cmake -E env ...`:
# gtest_discover_tests (PRE_TEST, CMake 3.25) loses the escaping of a list-valued ENVIRONMENT
# property, so only its first entry used to be applied (and the properties after it were misread).
set(test_launcher ${CMAKE_COMMAND} -E env ${test_env})

# Unit tests: no Vulkan device needed.
file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(lightshafts_unit_tests ${unit_sources})
target_link_libraries(lightshafts_unit_tests PRIVATE lightshafts_test_support GTest::gtest_main
  nlohmann_json::nlohmann_json lightshafts_warnings)
# Internal headers for tests of engine internals (e.g. gpu/requirements.h).
target_include_directories(lightshafts_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
set_target_properties(lightshafts_unit_tests PROPERTIES CROSSCOMPILING_EMULATOR "${test_launcher}")
gtest_discover_tests(lightshafts_unit_tests DISCOVERY_MODE PRE_TEST)

# GPU tests: run the renderer on the Vulkan device (lavapipe in CI) with validation on.
file(GLOB gpu_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gpu/*.cpp)
if(gpu_sources)
  add_executable(lightshafts_gpu_tests ${gpu_sources})
  target_link_libraries(lightshafts_gpu_tests PRIVATE lightshafts_test_support GTest::gtest_main
    nlohmann_json::nlohmann_json lightshafts_warnings)
  set_target_properties(lightshafts_gpu_tests PROPERTIES CROSSCOMPILING_EMULATOR "${test_launcher}")
  gtest_discover_tests(lightshafts_gpu_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# CLI tests drive the built tools as a user would.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
if(cli_sources AND LIGHTSHAFTS_BUILD_TOOLS)
  add_executable(lightshafts_cli_tests ${cli_sources})
  target_link_libraries(lightshafts_cli_tests PRIVATE lightshafts_test_support GTest::gtest_main lightshafts_warnings)
  add_dependencies(lightshafts_cli_tests lightshafts-render)
  if(TARGET lightshafts-compare)
    add_dependencies(lightshafts_cli_tests lightshafts-compare)
  endif()
  set_target_properties(lightshafts_cli_tests PROPERTIES CROSSCOMPILING_EMULATOR "${test_launcher}")
  gtest_discover_tests(lightshafts_cli_tests DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 600)
endif()

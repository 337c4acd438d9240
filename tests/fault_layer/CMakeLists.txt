# VK_LAYER_LIGHTSHAFTS_fault (fault_layer.cpp): simulated device loss for the tools' tests. The
# manifest the loader reads (VK_LAYER_PATH) is written next to the library.
add_library(VkLayer_lightshafts_fault MODULE fault_layer.cpp)
target_link_libraries(VkLayer_lightshafts_fault PRIVATE Vulkan::Headers)
set_target_properties(VkLayer_lightshafts_fault PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  CXX_VISIBILITY_PRESET default)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/VkLayer_lightshafts_fault.json CONTENT
"{
  \"file_format_version\": \"1.1.2\",
  \"layer\": {
    \"name\": \"VK_LAYER_LIGHTSHAFTS_fault\",
    \"type\": \"GLOBAL\",
    \"library_path\": \"$<TARGET_FILE:VkLayer_lightshafts_fault>\",
    \"api_version\": \"1.3.0\",
    \"implementation_version\": \"1\",
    \"description\": \"lightshafts tests: simulated device loss (LIGHTSHAFTS_FAULT_LAYER=device_lost_at_submit=N)\",
    \"functions\": {
      \"vkGetInstanceProcAddr\": \"lightshafts_fault_GetInstanceProcAddr\",
      \"vkGetDeviceProcAddr\": \"lightshafts_fault_GetDeviceProcAddr\"
    }
  }
}
")

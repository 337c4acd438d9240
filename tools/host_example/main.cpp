// lightshafts-host-example: a host engine in miniature that embeds the renderer.
//
// It owns everything a real engine owns: its Vulkan instance, device and queue (through the system
// loader), a colour and a depth target, and a pipeline of its own that draws an opaque object (a
// box, or a wall facing the camera) before the shafts. The renderer then records into the host's
// command buffer, reading the host's depth so that the shafts stop at the object.
//
//   lightshafts-host-example --png host.png                    default scene with a box in the shafts
//   lightshafts-host-example --object wall --wall-depth 5 --out wall.exr
//
// Exit codes: 0 ok, 2 bad input, 1 a failure (Vulkan, validation message, writing).
//
// Standalone on purpose: its Vulkan set-up (instance, messenger, device, images, check()) is its
// own and does not use the engine's internal module that the headless context and lightshafts-view
// share (engine/src/gpu/vk_setup.h). It shows what a host engine writes for itself, links the
// system loader with prototypes like most engines, and sees the renderer only through the installed
// headers (DeviceInfo + record()), so it proves that nothing internal is needed to embed it.
#include <CLI/CLI.hpp>
#include <host_spv/object_frag.h>
#include <host_spv/object_lit_frag.h>
#include <host_spv/object_vert.h>
#include <vulkan/vulkan.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/cli.h"
#include "common/image_io.h"
#include "lightshafts/renderer.h"

using namespace lightshafts;

namespace {

void check(VkResult r, const char* what) {
  if (r != VK_SUCCESS) throw std::runtime_error(std::string(what) + " failed (VkResult " + std::to_string(int(r)) + ")");
}

// ---- the host's own Vulkan objects --------------------------------------------------------------

struct HostImage {
  VkImage image = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
};

struct Host {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  uint32_t family = 0;
  VkQueue queue = VK_NULL_HANDLE;
  VkCommandPool pool = VK_NULL_HANDLE;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memoryProps{};
  int validationMessages = 0;
  std::string lastMessage;

  static VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
                                                  const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    if (severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT)) {
      auto* h = static_cast<Host*>(user);
      ++h->validationMessages;
      h->lastMessage = data->pMessage ? data->pMessage : "";
      std::fprintf(stderr, "[vulkan] %s\n", h->lastMessage.c_str());
    }
    return VK_FALSE;
  }

  Host(bool validation, bool syncValidation) {
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "lightshafts-host-example";
    app.apiVersion = VK_API_VERSION_1_3;
    const char* layer = "VK_LAYER_KHRONOS_validation";
    const char* ext = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
    VkDebugUtilsMessengerCreateInfoEXT mci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    mci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT;
    mci.pfnUserCallback = &Host::onMessage;
    mci.pUserData = this;
    VkValidationFeatureEnableEXT sync = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
    VkValidationFeaturesEXT vf{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    vf.enabledValidationFeatureCount = 1;
    vf.pEnabledValidationFeatures = &sync;
    vf.pNext = &mci;  // instance chain: sync validation features, then the messenger (whose own pNext stays null)
    VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ici.pApplicationInfo = &app;
    if (validation) {
      ici.enabledLayerCount = 1;
      ici.ppEnabledLayerNames = &layer;
      ici.enabledExtensionCount = 1;
      ici.ppEnabledExtensionNames = &ext;
      ici.pNext = syncValidation ? static_cast<const void*>(&vf) : static_cast<const void*>(&mci);
    }
    check(vkCreateInstance(&ici, nullptr, &instance), "vkCreateInstance (is the validation layer installed?)");
    if (validation) {
      auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
      check(create(instance, &mci, nullptr, &messenger), "vkCreateDebugUtilsMessengerEXT");
    }
    uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance, &n, nullptr);
    std::vector<VkPhysicalDevice> devices(n);
    vkEnumeratePhysicalDevices(instance, &n, devices.data());
    for (VkPhysicalDevice d : devices) {
      VkPhysicalDeviceProperties p;
      vkGetPhysicalDeviceProperties(d, &p);
      if (p.apiVersion < VK_API_VERSION_1_3) continue;
      uint32_t qn = 0;
      vkGetPhysicalDeviceQueueFamilyProperties(d, &qn, nullptr);
      std::vector<VkQueueFamilyProperties> q(qn);
      vkGetPhysicalDeviceQueueFamilyProperties(d, &qn, q.data());
      for (uint32_t i = 0; i < qn && !physical; ++i)
        if ((q[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) && (q[i].queueFlags & VK_QUEUE_COMPUTE_BIT)) physical = d, family = i;
      if (physical) break;
    }
    if (!physical) throw std::runtime_error("no Vulkan 1.3 device with a graphics+compute queue");
    vkGetPhysicalDeviceMemoryProperties(physical, &memoryProps);
    VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    f13.dynamicRendering = VK_TRUE;  // what lightshafts needs (renderer.h: DeviceInfo::device)
    f13.synchronization2 = VK_TRUE;
    const float prio = 1.0f;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = family;
    qci.queueCount = 1;
    qci.pQueuePriorities = &prio;
    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &f13};
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    check(vkCreateDevice(physical, &dci, nullptr, &device), "vkCreateDevice");
    vkGetDeviceQueue(device, family, 0, &queue);
    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = family;
    check(vkCreateCommandPool(device, &pci, nullptr, &pool), "vkCreateCommandPool");
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    check(vkAllocateCommandBuffers(device, &ai, &cmd), "vkAllocateCommandBuffers");
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    check(vkCreateFence(device, &fci, nullptr, &fence), "vkCreateFence");
  }
  ~Host() {
    if (device) {
      vkDeviceWaitIdle(device);
      vkDestroyFence(device, fence, nullptr);
      vkDestroyCommandPool(device, pool, nullptr);
      vkDestroyDevice(device, nullptr);
    }
    if (messenger) {
      auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
      destroy(instance, messenger, nullptr);
    }
    if (instance) vkDestroyInstance(instance, nullptr);
  }

  uint32_t memoryType(uint32_t bits, VkMemoryPropertyFlags want) const {
    for (uint32_t i = 0; i < memoryProps.memoryTypeCount; ++i)
      if ((bits & (1u << i)) && (memoryProps.memoryTypes[i].propertyFlags & want) == want) return i;
    throw std::runtime_error("no suitable memory type");
  }
  HostImage image(uint32_t w, uint32_t h, VkFormat format, VkImageUsageFlags usage, VkImageAspectFlags aspect) const {
    HostImage img;
    VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    ci.imageType = VK_IMAGE_TYPE_2D;
    ci.format = format;
    ci.extent = {w, h, 1};
    ci.mipLevels = ci.arrayLayers = 1;
    ci.samples = VK_SAMPLE_COUNT_1_BIT;
    ci.usage = usage;
    check(vkCreateImage(device, &ci, nullptr, &img.image), "vkCreateImage");
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(device, img.image, &req);
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    check(vkAllocateMemory(device, &ai, nullptr, &img.memory), "vkAllocateMemory");
    check(vkBindImageMemory(device, img.image, img.memory, 0), "vkBindImageMemory");
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = img.image;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = format;
    vi.subresourceRange = {aspect, 0, 1, 0, 1};
    check(vkCreateImageView(device, &vi, nullptr, &img.view), "vkCreateImageView");
    return img;
  }
  void destroy(HostImage& img) const {
    vkDestroyImageView(device, img.view, nullptr);
    vkDestroyImage(device, img.image, nullptr);
    vkFreeMemory(device, img.memory, nullptr);
    img = {};
  }
};

// ---- the host's object pass ---------------------------------------------------------------------

struct ObjectPush {  // object.vert / object.frag push constants
  float viewProj[16];  // column-major
  float centre[4], axisU[4], axisV[4], colour[4];  // 128 bytes: the guaranteed push-constant size
};

struct CameraBasis {
  std::array<double, 3> eye, f, r, u;
  double tanX, tanY;
};

std::array<double, 3> sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const std::array<double, 3>& a, const std::array<double, 3>& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
std::array<double, 3> normalise(std::array<double, 3> v) {
  const double l = std::sqrt(dot(v, v));
  return {v[0] / l, v[1] / l, v[2] / l};
}
std::array<double, 3> cross(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// The scene camera, as the renderer uses it (docs/conventions.md): forward f, right r = f x up,
// up u = r x f, tan of the half field of view.
CameraBasis basisOf(const Camera& c, uint32_t w, uint32_t h) {
  CameraBasis b;
  b.eye = {c.position[0], c.position[1], c.position[2]};
  b.f = normalise(sub(c.lookAt, c.position));
  b.r = normalise(cross(b.f, {c.up[0], c.up[1], c.up[2]}));
  b.u = cross(b.r, b.f);
  b.tanY = std::tan(0.5 * c.fovYDeg * 3.14159265358979323846 / 180.0);
  b.tanX = b.tanY * double(w) / double(h);
  return b;
}

// Vulkan clip space of that camera, infinite far plane at zNear: x right, y down, depth 1 - n/z.
void viewProjection(const CameraBasis& b, double zNear, float m[16]) {
  const double rows[4][4] = {
      {b.r[0] / b.tanX, b.r[1] / b.tanX, b.r[2] / b.tanX, -dot(b.r, b.eye) / b.tanX},
      {-b.u[0] / b.tanY, -b.u[1] / b.tanY, -b.u[2] / b.tanY, dot(b.u, b.eye) / b.tanY},
      {b.f[0], b.f[1], b.f[2], -dot(b.f, b.eye) - zNear},
      {b.f[0], b.f[1], b.f[2], -dot(b.f, b.eye)}};
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row) m[col * 4 + row] = float(rows[row][col]);
}

class ObjectPass {
 public:
  // colour VK_FORMAT_UNDEFINED: a depth-only pass (vertex stage only), for the light-space occluder
  // depth. With `lit` (the water's extinction rgb and the eye xyz): the host's lighting of the object
  // by the renderer's irradiance output (object_lit.frag), added over the object's own pixels.
  ObjectPass(const Host& host, VkFormat colour, VkFormat depth, const std::array<float, 6>* lit = nullptr) : dev_(host.device) {
    VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(ObjectPush)};
    VkPipelineLayoutCreateInfo lci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    lci.pushConstantRangeCount = 1;
    lci.pPushConstantRanges = &range;
    if (lit) createIrradianceSet();
    lci.setLayoutCount = lit ? 1 : 0;
    lci.pSetLayouts = &setLayout_;
    check(vkCreatePipelineLayout(dev_, &lci, nullptr, &layout_), "vkCreatePipelineLayout");
    VkShaderModule vs = module(kObjectVertSpv, sizeof kObjectVertSpv),
                   fs = lit ? module(kObjectLitFragSpv, sizeof kObjectLitFragSpv) : module(kObjectFragSpv, sizeof kObjectFragSpv);
    VkPipelineShaderStageCreateInfo st[2]{{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}, {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
    st[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    st[0].module = vs;
    st[0].pName = "main";
    st[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    st[1].module = fs;
    st[1].pName = "main";
    VkSpecializationMapEntry entries[6];
    for (uint32_t k = 0; k < 6; ++k) entries[k] = {k, uint32_t(k * sizeof(float)), sizeof(float)};
    VkSpecializationInfo spec{6, entries, sizeof(float) * 6, lit ? lit->data() : nullptr};
    if (lit) st[1].pSpecializationInfo = &spec;
    VkPipelineVertexInputStateCreateInfo vin{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_NONE;
    rs.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = ds.depthWriteEnable = VK_TRUE;
    ds.depthCompareOp = VK_COMPARE_OP_LESS;
    VkPipelineColorBlendAttachmentState ba{};
    ba.colorWriteMask = 0xf;
    if (lit) {  // over the object's own pixels, added to them
      ds.depthWriteEnable = VK_FALSE;
      ds.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
      ba.blendEnable = VK_TRUE;
      ba.srcColorBlendFactor = ba.dstColorBlendFactor = VK_BLEND_FACTOR_ONE;
      ba.srcAlphaBlendFactor = VK_BLEND_FACTOR_ZERO;
      ba.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
      ba.colorBlendOp = ba.alphaBlendOp = VK_BLEND_OP_ADD;
      ba.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT;
    }
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    const bool depthOnly = colour == VK_FORMAT_UNDEFINED;
    cb.attachmentCount = depthOnly ? 0 : 1;
    cb.pAttachments = &ba;
    const VkDynamicState dyn[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dy.dynamicStateCount = 2;
    dy.pDynamicStates = dyn;
    VkPipelineRenderingCreateInfo ri{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    ri.colorAttachmentCount = depthOnly ? 0 : 1;
    ri.pColorAttachmentFormats = &colour;
    ri.depthAttachmentFormat = depth;
    VkGraphicsPipelineCreateInfo gci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &ri};
    gci.stageCount = depthOnly ? 1 : 2;
    gci.pStages = st;
    gci.pVertexInputState = &vin;
    gci.pInputAssemblyState = &ia;
    gci.pViewportState = &vp;
    gci.pRasterizationState = &rs;
    gci.pMultisampleState = &ms;
    gci.pDepthStencilState = &ds;
    gci.pColorBlendState = &cb;
    gci.pDynamicState = &dy;
    gci.layout = layout_;
    const VkResult r = vkCreateGraphicsPipelines(dev_, VK_NULL_HANDLE, 1, &gci, nullptr, &pipeline_);
    vkDestroyShaderModule(dev_, vs, nullptr);
    vkDestroyShaderModule(dev_, fs, nullptr);
    check(r, "vkCreateGraphicsPipelines (host object)");
  }
  ~ObjectPass() {
    vkDestroyPipeline(dev_, pipeline_, nullptr);
    vkDestroyPipelineLayout(dev_, layout_, nullptr);
    if (pool_) vkDestroyDescriptorPool(dev_, pool_, nullptr);
    if (setLayout_) vkDestroyDescriptorSetLayout(dev_, setLayout_, nullptr);
    if (sampler_) vkDestroySampler(dev_, sampler_, nullptr);
  }
  // The lit pass: the irradiance image it samples, in SHADER_READ_ONLY_OPTIMAL when drawn.
  void setIrradiance(VkImageView view) const {
    VkDescriptorImageInfo ii{sampler_, view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = set_;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w.pImageInfo = &ii;
    vkUpdateDescriptorSets(dev_, 1, &w, 0, nullptr);
  }
  void draw(VkCommandBuffer cmd, const ObjectPush& push, uint32_t vertices) const {
    if (set_) vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_, 0, nullptr);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push, &push);
    vkCmdDraw(cmd, vertices, 1, 0, 0);
  }

 private:
  VkShaderModule module(const uint32_t* code, size_t bytes) {
    VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    ci.codeSize = bytes;
    ci.pCode = code;
    VkShaderModule m;
    check(vkCreateShaderModule(dev_, &ci, nullptr, &m), "vkCreateShaderModule");
    return m;
  }
  void createIrradianceSet() {
    VkDescriptorSetLayoutBinding b{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo sl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    sl.bindingCount = 1;
    sl.pBindings = &b;
    check(vkCreateDescriptorSetLayout(dev_, &sl, nullptr, &setLayout_), "vkCreateDescriptorSetLayout");
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};
    VkDescriptorPoolCreateInfo pci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pci.maxSets = 1;
    pci.poolSizeCount = 1;
    pci.pPoolSizes = &size;
    check(vkCreateDescriptorPool(dev_, &pci, nullptr, &pool_), "vkCreateDescriptorPool");
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = pool_;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &setLayout_;
    check(vkAllocateDescriptorSets(dev_, &ai, &set_), "vkAllocateDescriptorSets");
    VkSamplerCreateInfo sci{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sci.magFilter = sci.minFilter = VK_FILTER_NEAREST;
    sci.addressModeU = sci.addressModeV = sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    check(vkCreateSampler(dev_, &sci, nullptr, &sampler_), "vkCreateSampler");
  }
  VkDevice dev_;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  VkSampler sampler_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                  VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
  VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
  b.srcStageMask = srcStage;
  b.srcAccessMask = srcAccess;
  b.dstStageMask = dstStage;
  b.dstAccessMask = dstAccess;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {aspect, 0, 1, 0, 1};
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.imageMemoryBarrierCount = 1;
  dep.pImageMemoryBarriers = &b;
  vkCmdPipelineBarrier2(cmd, &dep);
}

struct ObjectSpec {
  std::string kind = "box";  // box | wall | none
  std::vector<double> box{5.0, -1.2, -3.6, 0.7, 0.7, 0.7};  // centre xyz, half extents xyz [m]
  double wallDepth = 5.0;     // [m] view depth of the wall (left half of the image)
  std::vector<double> colour{0.004, 0.012, 0.016};
  double albedo = 0.5;  // the box's, for its lighting by the refracted sun
};

ObjectPush objectPush(const ObjectSpec& o, const CameraBasis& b, double zNear) {
  ObjectPush p{};
  viewProjection(b, zNear, p.viewProj);
  for (int k = 0; k < 3; ++k) p.colour[k] = float(o.colour[k]);
  if (o.kind == "box") {
    for (int k = 0; k < 3; ++k) p.centre[k] = float(o.box[k]), p.axisU[k] = float(o.box[3 + k]);
    p.centre[3] = 1.0f;
  } else {
    // The quad {eye + z (f + qx r + qy u)}, qx in [-1.5 tanX, 0], qy in [-1.5 tanY, 1.5 tanY]: its
    // right edge projects exactly onto the image's vertical centre line.
    const double z = o.wallDepth;
    for (int k = 0; k < 3; ++k) {
      p.centre[k] = float(b.eye[k] + z * (b.f[k] - 0.75 * b.tanX * b.r[k]));
      p.axisU[k] = float(z * 0.75 * b.tanX * b.r[k]);
      p.axisV[k] = float(z * 1.5 * b.tanY * b.u[k]);
    }
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "lightshafts-host-example: a minimal host engine (own device, depth buffer and object pipeline)\n"
      "embedding the lightshafts renderer; the shafts stop at the host's opaque object.\n"
      "Exit codes: 0 ok, 2 bad input, 1 failure (Vulkan, a validation message, writing).",
      "lightshafts-host-example"};
  tools::RenderOptions opt;
  tools::addSceneOptions(app, opt);
  app.remove_option(app.get_option("--repeat"));
  ObjectSpec object;
  std::string exrPath, pngPath;
  bool syncValidation = false;
  app.add_option("--object", object.kind, "The host's opaque object: box | wall | none (default box)")
      ->check(CLI::IsMember({"box", "wall", "none"}));
  app.add_option("--box", object.box, "Box centre x,y,z and half extents hx,hy,hz [m]")->expected(6)->delimiter(',');
  app.add_option("--wall-depth", object.wallDepth, "View depth [m] of the wall covering the left half of the image")
      ->check(CLI::PositiveNumber);
  app.add_option("--object-colour", object.colour, "The object's own radiance r,g,b")->expected(3)->delimiter(',');
  app.add_option("--box-albedo", object.albedo, "The box's albedo under the refracted sunlight (default 0.5)")->check(CLI::Range(0.0, 1.0));
  bool noShadow = false;
  app.add_flag("--no-occluder-shadow", noShadow,
               "Do not hand the box to the renderer as an occluder (by default it is also drawn into the light-space "
               "depth of Renderer::occluderProjection(), shadows the shafts and the scene's floor, and is lit by the "
               "renderer's irradiance output: its caustics; the wall never is)");
  app.add_option("-o,--out", exrPath, "Write the host's colour target as a float EXR");
  app.add_option("--png", pngPath, "Write a tone-mapped PNG (default host-example.png when no output is given)");
  app.add_flag("--sync-validation", syncValidation, "Validation layer with synchronization validation (also LIGHTSHAFTS_VALIDATION=sync)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return tools::exitForParseError(app, e);
  }
  std::optional<Scene> parsed = tools::resolveScene(opt, "lightshafts-host-example");
  if (!parsed) return 2;
  const Scene scene = *parsed;
  if (scene.render.method == Method::Reference) {
    std::fprintf(stderr, "lightshafts-host-example: --method reference runs on the CPU; the host example embeds the GPU renderer\n");
    return 2;
  }
  if (exrPath.empty() && pngPath.empty()) pngPath = "host-example.png";
  if (!tools::checkOutputPath(exrPath, ".exr", "--out") || !tools::checkOutputPath(pngPath, ".png", "--png")) return 2;
  const char* env = std::getenv("LIGHTSHAFTS_VALIDATION");
  const bool envOn = env && *env && std::strcmp(env, "0") != 0;
  syncValidation = syncValidation || (env && std::strcmp(env, "sync") == 0);
  const bool validation = opt.validation || envOn || syncValidation;

  try {
    Host host(validation, syncValidation);
    const uint32_t w = scene.camera.width, h = scene.camera.height;
    const VkFormat colourFormat = VK_FORMAT_R32G32B32A32_SFLOAT, depthFormat = VK_FORMAT_D32_SFLOAT;
    HostImage colour = host.image(w, h, colourFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                  VK_IMAGE_ASPECT_COLOR_BIT);
    HostImage depth = host.image(w, h, depthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                                 VK_IMAGE_ASPECT_DEPTH_BIT);
    VkBuffer readback;
    VkDeviceMemory readbackMemory;
    {
      VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
      bci.size = VkDeviceSize(w) * h * 16;
      bci.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
      check(vkCreateBuffer(host.device, &bci, nullptr, &readback), "vkCreateBuffer");
      VkMemoryRequirements req;
      vkGetBufferMemoryRequirements(host.device, readback, &req);
      VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
      ai.allocationSize = req.size;
      ai.memoryTypeIndex = host.memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
      check(vkAllocateMemory(host.device, &ai, nullptr, &readbackMemory), "vkAllocateMemory");
      check(vkBindBufferMemory(host.device, readback, readbackMemory, 0), "vkBindBufferMemory");
    }
    const double zNear = 0.05;
    const CameraBasis basis = basisOf(scene.camera, w, h);
    auto objectPass = std::make_unique<ObjectPass>(host, colourFormat, depthFormat);

    lightshafts::OccluderDepth occluders;  // the host's occluders in light space (set up below)
    lightshafts::IrradianceTarget irradianceTarget;  // the sunlight at the host's depth (set up below)
    bool occluding = false;
    // [embed-begin] The integration: create the renderer on the host's device ...
    lightshafts::DeviceInfo info;
    info.instance = host.instance;
    info.physicalDevice = host.physical;
    info.device = host.device;
    info.queueFamilyIndex = host.family;
    info.getInstanceProcAddr = vkGetInstanceProcAddr;
    info.framesInFlight = 1;
    info.colorFormat = colourFormat;  // VK_FORMAT_R32G32B32A32_SFLOAT
    info.depthFormat = depthFormat;   // VK_FORMAT_D32_SFLOAT, sampled by the renderer
    auto created = lightshafts::Renderer::create(info);
    if (!created) throw std::runtime_error(created.error().message);
    std::unique_ptr<lightshafts::Renderer> shafts = std::move(created.value());
    if (auto s = shafts->setScene(scene); !s) throw std::runtime_error(s.error().message);

    // ... and per frame, after the host's opaque pass, record the shafts into its command buffer.
    auto recordShafts = [&](VkCommandBuffer cmd, uint32_t slot) {
      lightshafts::FrameInputs frame;
      frame.slot = slot;  // the host waited for this slot's previous submission
      frame.color.image = colour.image;
      frame.color.view = colour.view;
      frame.color.layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;  // left in this layout
      frame.color.lastStage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
      frame.color.lastAccess = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
      frame.color.width = w;
      frame.color.height = h;
      lightshafts::DepthTarget sceneDepth;
      sceneDepth.image = depth.image;
      sceneDepth.view = depth.view;
      sceneDepth.layout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;  // read-only inside, restored after
      // Its last use, and (the renderer gives it back for the same) its next: the box's lit pass tests it early.
      sceneDepth.lastStage = VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
      sceneDepth.lastAccess = VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
      sceneDepth.zNear = float(zNear);  // the host's projection: infinite far plane
      sceneDepth.zFar = 0.0f;
      frame.depth = &sceneDepth;
      if (occluding) {
        frame.occluders = &occluders;  // its light-space depth, drawn below
        frame.irradiance = &irradianceTarget;  // cleared below
      }
      if (auto s = shafts->record(cmd, frame); !s) throw std::runtime_error(s.error().message);
    };
    // After the GPU finished the slot: shafts->readStats(slot) gives per-pass GPU times.
    // [embed-end]

    // The host's occluders: its object drawn into a depth image of its own with the renderer's
    // light-space projection (orthographic along the refracted sun), handed over per frame.
    occluding = object.kind == "box" && !noShadow;
    auto projection = shafts->occluderProjection();
    if (!projection) throw std::runtime_error(projection.error().message);
    const uint32_t mapSize = projection.value().suggestedSize;
    HostImage occluderMap = host.image(mapSize, mapSize, depthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                                       VK_IMAGE_ASPECT_DEPTH_BIT);
    auto lightPass = std::make_unique<ObjectPass>(host, VK_FORMAT_UNDEFINED, depthFormat);
    occluders.image = occluderMap.image;
    occluders.view = occluderMap.view;
    occluders.format = depthFormat;
    occluders.width = occluders.height = mapSize;
    occluders.worldToClip = projection.value().worldToClip;  // layout, stage, access: after its depth pass
    // ... and the sunlight on its box: the renderer's irradiance output at the host's depth, which the
    // host's own lit pass (object_lit.frag) turns into the box's caustics and shadows.
    HostImage irradiance = host.image(w, h, colourFormat,
                                      VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                      VK_IMAGE_ASPECT_COLOR_BIT);
    irradianceTarget.image = irradiance.image;
    irradianceTarget.view = irradiance.view;
    irradianceTarget.layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;  // after the host's clear
    irradianceTarget.lastStage = VK_PIPELINE_STAGE_2_CLEAR_BIT;
    irradianceTarget.lastAccess = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    std::array<float, 6> litParams{};
    for (int k = 0; k < 3; ++k) {
      litParams[size_t(k)] = float(scene.water.absorption[size_t(k)] + scene.water.scattering[size_t(k)]);
      litParams[size_t(3 + k)] = float(scene.camera.position[size_t(k)]);
    }
    auto litPass = std::make_unique<ObjectPass>(host, colourFormat, depthFormat, &litParams);
    litPass->setIrradiance(irradiance.view);

    // One frame as a host renders it; when the renderer reports that its sub-volume buffer overflowed
    // (it grows it for the next record), the host simply renders the next frame.
    lightshafts::Result<lightshafts::FrameStats> stats = lightshafts::FrameStats{};
    for (int attempt = 0; attempt < 4; ++attempt) {
      check(vkResetFences(host.device, 1, &host.fence), "vkResetFences");
      VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
      bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
      check(vkBeginCommandBuffer(host.cmd, &bi), "vkBeginCommandBuffer");
      imageBarrier(host.cmd, colour.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                   VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                   VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
      imageBarrier(host.cmd, depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                   VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE,
                   VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                   VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
      // The host's opaque pass: clear, draw the object into colour and depth.
      VkRenderingAttachmentInfo ca{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
      ca.imageView = colour.view;
      ca.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
      ca.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
      ca.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
      VkRenderingAttachmentInfo da{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
      da.imageView = depth.view;
      da.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
      da.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
      da.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
      da.clearValue.depthStencil = {1.0f, 0};
      VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
      ri.renderArea = {{0, 0}, {w, h}};
      ri.layerCount = 1;
      ri.colorAttachmentCount = 1;
      ri.pColorAttachments = &ca;
      ri.pDepthAttachment = &da;
      vkCmdBeginRendering(host.cmd, &ri);
      const VkViewport viewport{0, 0, float(w), float(h), 0, 1};
      const VkRect2D scissor{{0, 0}, {w, h}};
      vkCmdSetViewport(host.cmd, 0, 1, &viewport);
      vkCmdSetScissor(host.cmd, 0, 1, &scissor);
      if (object.kind != "none") objectPass->draw(host.cmd, objectPush(object, basis, zNear), object.kind == "box" ? 36 : 6);
      vkCmdEndRendering(host.cmd);
      if (occluding) {  // the same object, depth only, with the renderer's light-space projection
        imageBarrier(host.cmd, occluderMap.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                     VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_NONE,
                     VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                     VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
        VkRenderingAttachmentInfo la = da;
        la.imageView = occluderMap.view;
        VkRenderingInfo li = ri;
        li.renderArea = {{0, 0}, {mapSize, mapSize}};
        li.colorAttachmentCount = 0;
        li.pDepthAttachment = &la;
        vkCmdBeginRendering(host.cmd, &li);
        const VkViewport lv{0, 0, float(mapSize), float(mapSize), 0, 1};
        const VkRect2D ls{{0, 0}, {mapSize, mapSize}};
        vkCmdSetViewport(host.cmd, 0, 1, &lv);
        vkCmdSetScissor(host.cmd, 0, 1, &ls);
        ObjectPush push = objectPush(object, basis, zNear);
        std::memcpy(push.viewProj, projection.value().worldToClip.data(), sizeof push.viewProj);
        lightPass->draw(host.cmd, push, object.kind == "box" ? 36 : 6);
        vkCmdEndRendering(host.cmd);
      }

      if (occluding) {  // clear the irradiance output
        imageBarrier(host.cmd, irradiance.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                     VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
        const VkClearColorValue zero{};
        const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        vkCmdClearColorImage(host.cmd, irradiance.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &zero, 1, &range);
      }

      recordShafts(host.cmd, 0);

      if (occluding) {  // the host's own lighting of its box by the refracted sunlight
        imageBarrier(host.cmd, irradiance.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                     VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                     VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
        VkMemoryBarrier2 mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};  // after the renderer's blends into the colour target
        mb.srcStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
        mb.srcAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
        mb.dstStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
        mb.dstAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
        VkDependencyInfo md{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
        md.memoryBarrierCount = 1;
        md.pMemoryBarriers = &mb;
        vkCmdPipelineBarrier2(host.cmd, &md);
        VkRenderingAttachmentInfo lc = ca, ld = da;
        lc.loadOp = ld.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
        VkRenderingInfo lr = ri;
        lr.pColorAttachments = &lc;
        lr.pDepthAttachment = &ld;
        vkCmdBeginRendering(host.cmd, &lr);
        vkCmdSetViewport(host.cmd, 0, 1, &viewport);
        vkCmdSetScissor(host.cmd, 0, 1, &scissor);
        ObjectPush push = objectPush(object, basis, zNear);
        for (int k = 0; k < 3; ++k) push.axisV[k] = projection.value().direction[size_t(k)];
        for (int k = 0; k < 3; ++k) push.colour[k] = float(object.albedo / 3.14159265358979323846);
        litPass->draw(host.cmd, push, 36);
        vkCmdEndRendering(host.cmd);
      }

      imageBarrier(host.cmd, colour.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                   VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                   VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
      VkBufferImageCopy region{};
      region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      region.imageExtent = {w, h, 1};
      vkCmdCopyImageToBuffer(host.cmd, colour.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback, 1, &region);
      VkBufferMemoryBarrier2 hb{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
      hb.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
      hb.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
      hb.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
      hb.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
      hb.srcQueueFamilyIndex = hb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      hb.buffer = readback;
      hb.size = VK_WHOLE_SIZE;
      VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
      dep.bufferMemoryBarrierCount = 1;
      dep.pBufferMemoryBarriers = &hb;
      vkCmdPipelineBarrier2(host.cmd, &dep);
      check(vkEndCommandBuffer(host.cmd), "vkEndCommandBuffer");
      VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
      si.commandBufferCount = 1;
      si.pCommandBuffers = &host.cmd;
      check(vkQueueSubmit(host.queue, 1, &si, host.fence), "vkQueueSubmit");
      check(vkWaitForFences(host.device, 1, &host.fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");

      stats = shafts->readStats(0);
      if (!stats) throw std::runtime_error(stats.error().message);
      if (!stats.value().overflow) break;
    }
    if (stats.value().overflow) throw std::runtime_error("the sub-volume buffer still overflows after growing");
    ImageRgb image(w, h);
    void* mapped = nullptr;
    check(vkMapMemory(host.device, readbackMemory, 0, VK_WHOLE_SIZE, 0, &mapped), "vkMapMemory");
    const float* src = static_cast<const float*>(mapped);
    for (size_t i = 0; i < size_t(w) * h; ++i)
      for (int c = 0; c < 3; ++c) image.rgb[i * 3 + c] = src[i * 4 + c];
    vkUnmapMemory(host.device, readbackMemory);

    shafts.reset();  // the device is idle (fence waited)
    objectPass.reset();
    lightPass.reset();
    litPass.reset();
    host.destroy(occluderMap);
    host.destroy(irradiance);
    vkDestroyBuffer(host.device, readback, nullptr);
    vkFreeMemory(host.device, readbackMemory, nullptr);
    host.destroy(colour);
    host.destroy(depth);
    if (host.validationMessages > 0)
      throw std::runtime_error(std::to_string(host.validationMessages) + " validation messages; last: " + host.lastMessage);
    if (!exrPath.empty()) tools::writeExr(exrPath, image, sceneToJson(scene));
    if (!pngPath.empty()) tools::writePng(pngPath, image);
    if (!opt.quiet) {
      const FrameStats& st = stats.value();
      std::fprintf(stderr,
                   "host example: object %s; shafts GPU frame %.2f ms (surface %.2f, decomposition %.2f, raster %.2f, "
                   "composite %.2f); %u sub-volume triangles\n",
                   object.kind.c_str(), st.gpu.frame, st.gpu.surface, st.gpu.decomposition, st.gpu.raster, st.gpu.composite,
                   st.trianglesNeeded);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lightshafts-host-example: %s\n", e.what());
    return 1;
  }
  return 0;
}

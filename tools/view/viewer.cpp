// lightshafts-view's frame loop. The viewer is a host of the Renderer like any embedding engine:
// its own window, device and swapchain (vk_host.h); the shafts are recorded through the public API
// (DeviceInfo + record()) into an RGBA32F target per frame slot, then the viewer's tonemap pass
// (tonemap_pass.h: the tools' PNG curve) writes the swapchain image.
#include "viewer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "camera.h"
#include "common/image_io.h"
#include "lightshafts/renderer.h"
#include "tonemap_pass.h"
#include "vk_host.h"

namespace lightshafts::view {

namespace {

constexpr uint32_t kFramesInFlight = 2;
constexpr VkFormat kRadianceFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
constexpr uint64_t kMeterEvery = 8;  // interactive runs meter the exposure every 8th frame

// ---- input (GLFW callbacks) ----------------------------------------------------------------------

struct Input {
  bool dragging = false;
  double lastX = 0, lastY = 0, dragX = 0, dragY = 0;
  bool resized = false;
  std::vector<int> keys;  // presses and repeats since the last frame
  double scroll = 0;
};

Input& inputOf(GLFWwindow* w) { return *static_cast<Input*>(glfwGetWindowUserPointer(w)); }

void onKey(GLFWwindow* w, int key, int, int action, int) {
  if (action == GLFW_PRESS || action == GLFW_REPEAT) inputOf(w).keys.push_back(key);
}
void onMouseButton(GLFWwindow* w, int button, int action, int) {
  if (button != GLFW_MOUSE_BUTTON_LEFT) return;
  Input& in = inputOf(w);
  in.dragging = action == GLFW_PRESS;
  glfwGetCursorPos(w, &in.lastX, &in.lastY);
}
void onCursor(GLFWwindow* w, double x, double y) {
  Input& in = inputOf(w);
  if (in.dragging) {
    in.dragX += x - in.lastX;
    in.dragY += y - in.lastY;
  }
  in.lastX = x;
  in.lastY = y;
}
void onScroll(GLFWwindow* w, double, double dy) { inputOf(w).scroll += dy; }
void onResize(GLFWwindow* w, int, int) { inputOf(w).resized = true; }

// ---- barriers ------------------------------------------------------------------------------------

// A layout transition of a colour image.
void transition(const gpu::DeviceRef& dev, VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to, VkPipelineStageFlags2 srcStage,
                VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
  const VkImageMemoryBarrier2 b = gpu::imageBarrier(image, VK_IMAGE_ASPECT_COLOR_BIT, from, to, srcStage, srcAccess, dstStage, dstAccess);
  gpu::cmdBarriers(dev, cmd, nullptr, 0, &b, 1);
}

void hostReadBarrier(const gpu::HostFunctions& vk, VkCommandBuffer cmd) {
  VkMemoryBarrier2 m{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
  m.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
  m.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
  m.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
  m.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.memoryBarrierCount = 1;
  dep.pMemoryBarriers = &m;
  vk.vkCmdPipelineBarrier2(cmd, &dep);
}

void copyImageToBuffer(const gpu::HostFunctions& vk, VkCommandBuffer cmd, VkImage image, VkExtent2D extent, VkBuffer buffer) {
  VkBufferImageCopy region{};
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {extent.width, extent.height, 1};
  vk.vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer, 1, &region);
}

// ---- the viewer ----------------------------------------------------------------------------------

// Whether p lies inside (or within 5 cm of) one of the scene's objects (a mesh: its bounding box).
bool insideObject(const Scene& s, const Vec3& p) {
  constexpr double kMargin = 0.05;
  for (const SceneObject& o : s.objects) {
    if (o.shape != SceneObject::Shape::Sphere) {
      bool in = true;
      for (int a = 0; a < 3; ++a) in = in && p[a] >= o.min[a] - kMargin && p[a] <= o.max[a] + kMargin;
      if (in) return true;
    } else {
      const double dx = p[0] - o.center[0], dy = p[1] - o.center[1], dz = p[2] - o.center[2], r = o.radius + kMargin;
      if (dx * dx + dy * dy + dz * dz <= r * r) return true;
    }
  }
  return false;
}

struct FrameSlot {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  VkSemaphore acquired = VK_NULL_HANDLE;
  gpu::Image radiance;         // the renderer's colour target for this slot
  gpu::Buffer readback;        // RGBA32F copy of `radiance` when metering the exposure
  bool submitted = false;
  bool readbackPending = false;
  bool screenshotPending = false;
  bool exposureKnown = false;  // tone-mapped with a metered or manual exposure
  double frameTime = 0;        // wave time of the frame recorded in this slot
  VkExtent2D extent{};         // the part of `radiance` drawn (the render size, or less while moving)
  uint64_t frameNumber = 0;
};

class Viewer {
 public:
  explicit Viewer(const ViewerOptions& opt)
      : opt_(opt), scene_(opt.scene), camera_(opt.scene.camera), lastFreeCamera_(opt.scene.camera) {
    baseAbsorption_ = scene_.water.absorption;
    baseScattering_ = scene_.water.scattering;
    time_ = scene_.surface.time;
    paused_ = opt.paused;
    manualExposure_ = opt.exposure;
  }
  ~Viewer();
  void run();

 private:
  void create();
  void recreateTargets();  // swapchain, radiance targets, readback buffers; the device is idle
  void destroyTargets();
  bool frame(bool screenshotFrame);  // false: the swapchain was out of date, nothing was drawn
  void recordFrame(FrameSlot& s, uint32_t imageIndex, bool screenshotFrame);
  void recordTonemap(VkCommandBuffer cmd, uint32_t imageIndex, bool screenshotFrame);
  void finishSlot(FrameSlot& s);     // after its fence: stats, exposure metering, screenshot
  void waitIdle();
  void handleInput(double dt);
  void updateScene();
  Scene drawnScene() const;
  VkExtent2D drawnExtent() const;
  bool insideAnObject(const Vec3& p) const { return insideObject(scene_, p); }
  void updateTitle();
  void writeScreenshot();
  double exposure() const { return manualExposure_ > 0 ? manualExposure_ : meteredExposure_ > 0 ? meteredExposure_ : 1.0; }

  ViewerOptions opt_;
  Scene scene_;
  ViewCamera camera_;
  ViewCamera lastFreeCamera_;  // the last camera outside every object (the eye may not enter one)
  Rgb baseAbsorption_{}, baseScattering_{};
  double turbidity_ = 1.0;
  double time_ = 0;
  bool paused_ = false;
  bool moving_ = false;         // this frame: something moved since the last one (the interactive budget)
  bool drawnMoving_ = false;    // the frame last drawn used the interactive budget
  double manualExposure_ = 0;   // > 0: fixed
  double meteredExposure_ = 0;  // automatic; 0 until the first metering
  bool quit_ = false;

  std::unique_ptr<WindowHost> host_;
  Input input_;
  std::unique_ptr<TonemapPass> tonemap_;
  std::unique_ptr<Renderer> renderer_;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  std::array<FrameSlot, kFramesInFlight> slots_{};
  uint32_t slot_ = 0;
  uint64_t frameIndex_ = 0;
  VkExtent2D renderExtent_{};  // the radiance targets' size: the window's times --scale

  FrameStats lastStats_{};  // of the latest finished frame
  uint64_t lastStatsFrame_ = 0;
  double lastStatsTime_ = 0;
  bool lastExposureKnown_ = false;

  gpu::Buffer screenshotBuffer_;
  VkExtent2D screenshotExtent_{};
  bool screenshotReady_ = false;
};

void Viewer::create() {
  HostOptions ho;
  ho.width = scene_.camera.width;
  ho.height = scene_.camera.height;
  ho.device = opt_.device;
  ho.validation = opt_.validation;
  host_ = std::make_unique<WindowHost>(ho);
  GLFWwindow* w = host_->window();
  glfwSetWindowUserPointer(w, &input_);
  glfwSetKeyCallback(w, onKey);
  glfwSetMouseButtonCallback(w, onMouseButton);
  glfwSetCursorPosCallback(w, onCursor);
  glfwSetScrollCallback(w, onScroll);
  glfwSetFramebufferSizeCallback(w, onResize);

  const gpu::HostFunctions& vk = host_->vk();
  const VkDevice device = host_->device();
  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = host_->queueFamily();
  gpu::check(vk.vkCreateCommandPool(device, &pci, nullptr, &pool_), "vkCreateCommandPool");
  for (FrameSlot& s : slots_) {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    gpu::check(vk.vkAllocateCommandBuffers(device, &ai, &s.cmd), "vkAllocateCommandBuffers");
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    fci.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    gpu::check(vk.vkCreateFence(device, &fci, nullptr, &s.fence), "vkCreateFence");
    VkSemaphoreCreateInfo sci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    gpu::check(vk.vkCreateSemaphore(device, &sci, nullptr, &s.acquired), "vkCreateSemaphore");
  }
  tonemap_ = std::make_unique<TonemapPass>(*host_, kFramesInFlight);

  // The embedding path: the renderer gets this device through DeviceInfo, like any host's.
  DeviceInfo info = host_->deviceInfo(kFramesInFlight, kRadianceFormat);
  if (!opt_.quiet) info.diagnostics = [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); };
  auto r = Renderer::create(info);
  if (!r) throw std::runtime_error("Renderer::create: " + r.error().message);
  renderer_ = std::move(r.value());
  recreateTargets();
}

Viewer::~Viewer() {
  if (!host_) return;
  const gpu::HostFunctions& vk = host_->vk();
  const VkDevice device = host_->device();
  vk.vkDeviceWaitIdle(device);
  renderer_.reset();  // the device is idle with respect to everything recorded
  tonemap_.reset();
  destroyTargets();
  for (FrameSlot& s : slots_) {
    if (s.fence) vk.vkDestroyFence(device, s.fence, nullptr);
    if (s.acquired) vk.vkDestroySemaphore(device, s.acquired, nullptr);
  }
  if (pool_) vk.vkDestroyCommandPool(device, pool_, nullptr);
  host_.reset();
}

void Viewer::destroyTargets() {
  for (FrameSlot& s : slots_) {
    s.radiance.reset();
    s.readback.reset();
    s.readbackPending = s.screenshotPending = false;
  }
  screenshotBuffer_.reset();
}

void Viewer::recreateTargets() {
  destroyTargets();
  host_->recreateSwapchain(kFramesInFlight);
  const Swapchain& sw = host_->swapchain();
  if (!sw.handle) return;  // minimised
  tonemap_->setTargetFormat(sw.format);
  renderExtent_ = {std::max(1u, uint32_t(std::lround(sw.extent.width * opt_.scale))),
                   std::max(1u, uint32_t(std::lround(sw.extent.height * opt_.scale)))};
  const VkDeviceSize bytes = VkDeviceSize(renderExtent_.width) * renderExtent_.height * 16;
  for (uint32_t i = 0; i < kFramesInFlight; ++i) {
    FrameSlot& s = slots_[i];
    s.radiance = gpu::Image(host_->dev(), renderExtent_.width, renderExtent_.height, kRadianceFormat,
                            VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                                VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                            VK_IMAGE_ASPECT_COLOR_BIT, "radiance");
    s.readback = gpu::Buffer(host_->dev(), bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, gpu::MemoryKind::HostReadback, "exposure readback");
    tonemap_->bindRadiance(i, s.radiance.view());
  }
  if (sw.readable)
    screenshotBuffer_ = gpu::Buffer(host_->dev(), VkDeviceSize(sw.extent.width) * sw.extent.height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                    gpu::MemoryKind::HostReadback, "screenshot readback");
}

void Viewer::recordFrame(FrameSlot& s, uint32_t imageIndex, bool screenshotFrame) {
  const gpu::HostFunctions& vk = host_->vk();
  const gpu::DeviceRef& dev = host_->dev();
  const VkCommandBuffer cmd = s.cmd;
  gpu::check(vk.vkResetCommandBuffer(cmd, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  gpu::check(vk.vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");

  // The radiance target: cleared to 0, then the renderer adds the shafts. It hands the image
  // back in the layout it got (TRANSFER_DST) with its writes visible to the clear stage.
  const VkImage rad = s.radiance.handle();
  transition(dev, cmd, rad, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
             VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_2_COPY_BIT, 0, VK_PIPELINE_STAGE_2_CLEAR_BIT,
             VK_ACCESS_2_TRANSFER_WRITE_BIT);
  const VkClearColorValue zero{};
  const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vk.vkCmdClearColorImage(cmd, rad, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &zero, 1, &range);
  FrameInputs in;
  in.color.image = rad;
  in.color.view = s.radiance.view();
  in.color.layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  in.color.lastStage = VK_PIPELINE_STAGE_2_CLEAR_BIT;
  in.color.lastAccess = VK_ACCESS_2_TRANSFER_WRITE_BIT;
  in.color.width = s.extent.width;
  in.color.height = s.extent.height;
  in.slot = slot_;
  const Status st = renderer_->record(cmd, in);
  if (!st) {
    vk.vkEndCommandBuffer(cmd);
    throw std::runtime_error("Renderer::record: " + st.error().message);
  }

  // Meter the exposure from a copy of the radiance: until it is known, then every kMeterEvery
  // frames; every frame in scripted runs, so that the last frame's exposure does not depend on timing.
  const bool meter = manualExposure_ <= 0 && (opt_.frames > 0 || meteredExposure_ <= 0 || frameIndex_ % kMeterEvery == 0);
  if (meter) {
    transition(dev, cmd, rad, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_CLEAR_BIT,
               VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
    copyImageToBuffer(vk, cmd, rad, s.extent, s.readback.handle());
    transition(dev, cmd, rad, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT, 0,
               VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  } else {
    transition(dev, cmd, rad, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_CLEAR_BIT,
               VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  }
  s.readbackPending = meter;
  s.exposureKnown = lastExposureKnown_ = manualExposure_ > 0 || meteredExposure_ > 0;

  recordTonemap(cmd, imageIndex, screenshotFrame);
  if (meter || screenshotFrame) hostReadBarrier(vk, cmd);
  s.screenshotPending = screenshotFrame;
  gpu::check(vk.vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
}

// Tone-maps the slot's radiance into swapchain image imageIndex and leaves that in PRESENT_SRC
// (copied into the screenshot buffer first on a screenshot frame).
void Viewer::recordTonemap(VkCommandBuffer cmd, uint32_t imageIndex, bool screenshotFrame) {
  const gpu::HostFunctions& vk = host_->vk();
  const gpu::DeviceRef& dev = host_->dev();
  const Swapchain& sw = host_->swapchain();
  const VkImage swap = sw.images[imageIndex];
  transition(dev, cmd, swap, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, 0,
             VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
  VkRenderingAttachmentInfo color{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  color.imageView = sw.views[imageIndex];
  color.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  color.loadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
  ri.renderArea = {{0, 0}, sw.extent};
  ri.layerCount = 1;
  ri.colorAttachmentCount = 1;
  ri.pColorAttachments = &color;
  vk.vkCmdBeginRendering(cmd, &ri);
  tonemap_->record(cmd, slot_, sw.extent, slots_[slot_].extent, exposure(), sw.encodeSrgb);
  vk.vkCmdEndRendering(cmd);

  if (screenshotFrame) {  // read back what the window shows
    transition(dev, cmd, swap, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
               VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
               VK_ACCESS_2_TRANSFER_READ_BIT);
    copyImageToBuffer(vk, cmd, swap, sw.extent, screenshotBuffer_.handle());
    transition(dev, cmd, swap, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_2_COPY_BIT, 0,
               VK_PIPELINE_STAGE_2_NONE, 0);
    screenshotExtent_ = sw.extent;
  } else {
    transition(dev, cmd, swap, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
               VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_NONE, 0);
  }
}

void Viewer::finishSlot(FrameSlot& s) {
  if (!s.submitted) return;
  s.submitted = false;
  auto st = renderer_->readStats(uint32_t(&s - slots_.data()));
  if (!st) throw std::runtime_error("Renderer::readStats: " + st.error().message);
  const FrameStats& stats = st.value();
  if (stats.valid && (s.frameNumber >= lastStatsFrame_ || !lastStats_.valid)) {
    lastStatsFrame_ = s.frameNumber;
    lastStats_ = stats;
    lastStatsTime_ = s.frameTime;
  }
  // A frame that overflowed the sub-volume buffer dropped geometry: it is not metered.
  if (s.readbackPending && stats.valid && !stats.overflow) {
    const size_t n = size_t(s.extent.width) * s.extent.height;
    ImageRgb img(s.extent.width, s.extent.height);
    const float* src = static_cast<const float*>(s.readback.mapped());
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) img.rgb[i * 3 + c] = src[i * 4 + c];
    const double target = tools::autoExposure(img);
    // Scripted runs take the metered value as is; interactively the exposure adapts smoothly.
    meteredExposure_ = meteredExposure_ <= 0 || opt_.frames > 0 ? target : std::sqrt(meteredExposure_ * target);
  }
  s.readbackPending = false;
  if (s.screenshotPending) {
    s.screenshotPending = false;
    screenshotReady_ = true;
  }
}

void Viewer::waitIdle() {
  gpu::check(host_->vk().vkDeviceWaitIdle(host_->device()), "vkDeviceWaitIdle");
  for (FrameSlot& s : slots_) finishSlot(s);
}

bool Viewer::frame(bool screenshotFrame) {
  const gpu::HostFunctions& vk = host_->vk();
  const VkDevice device = host_->device();
  FrameSlot& s = slots_[slot_];
  gpu::check(vk.vkWaitForFences(device, 1, &s.fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  finishSlot(s);
  host_->checkValidation();

  VkSwapchainKHR swapchain = host_->swapchain().handle;
  uint32_t imageIndex = 0;
  VkResult r = vk.vkAcquireNextImageKHR(device, swapchain, UINT64_MAX, s.acquired, VK_NULL_HANDLE, &imageIndex);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) return false;
  if (r != VK_SUCCESS && r != VK_SUBOPTIMAL_KHR) gpu::check(r, "vkAcquireNextImageKHR");

  updateScene();
  drawnMoving_ = moving_ || !paused_;
  const Status ss = renderer_->setScene(drawnScene());  // its camera's size: drawnExtent()
  if (!ss) throw std::runtime_error("Renderer::setScene: " + ss.error().message);
  s.frameTime = scene_.surface.time;
  s.frameNumber = frameIndex_;
  s.extent = drawnExtent();
  recordFrame(s, imageIndex, screenshotFrame);

  gpu::check(vk.vkResetFences(device, 1, &s.fence), "vkResetFences");
  const VkSemaphore rendered = host_->swapchain().rendered[imageIndex];
  const VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = 1;
  si.pWaitSemaphores = &s.acquired;
  si.pWaitDstStageMask = &waitStage;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &s.cmd;
  si.signalSemaphoreCount = 1;
  si.pSignalSemaphores = &rendered;
  gpu::check(vk.vkQueueSubmit(host_->queue(), 1, &si, s.fence), "vkQueueSubmit");
  s.submitted = true;

  VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = &rendered;
  pi.swapchainCount = 1;
  pi.pSwapchains = &swapchain;
  pi.pImageIndices = &imageIndex;
  r = vk.vkQueuePresentKHR(host_->queue(), &pi);
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR)
    input_.resized = true;
  else
    gpu::check(r, "vkQueuePresentKHR");
  // Until the exposure is metered, wait for the metering frame so that the next one has it.
  if (s.readbackPending && meteredExposure_ <= 0) {
    gpu::check(vk.vkWaitForFences(device, 1, &s.fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    finishSlot(s);
  }
  slot_ = (slot_ + 1) % kFramesInFlight;
  ++frameIndex_;
  return true;
}

// ---- interaction ---------------------------------------------------------------------------------

void Viewer::updateScene() {
  double crest = 0;
  for (const Wave& w : scene_.surface.waves) crest += w.amplitude;
  camera_.clampBelow(-crest - 0.05);  // the eye stays under water
  if (scene_.floor) camera_.clampAbove(-scene_.floor->depth + 0.05);  // and above the floor
  if (insideAnObject(camera_.camera(scene_.camera).position)) camera_ = lastFreeCamera_;  // and outside the objects
  lastFreeCamera_ = camera_;
  scene_.camera = camera_.camera(scene_.camera);
  scene_.camera.width = renderExtent_.width;
  scene_.camera.height = renderExtent_.height;
  scene_.surface.time = time_;
  for (int k = 0; k < 3; ++k) {
    scene_.water.absorption[k] = baseAbsorption_[k] * turbidity_;
    scene_.water.scattering[k] = baseScattering_[k] * turbidity_;
  }
}

// The scene as drawn this frame: the scene itself when everything is still, the interactive
// budget (a coarser level of detail, at most --moving-resolution) while something moves.
Scene Viewer::drawnScene() const {
  Scene s = scene_;
  if (!drawnMoving_) return s;
  const VkExtent2D e = drawnExtent();
  s.camera.width = e.width;
  s.camera.height = e.height;
  s.render.lodPixels = std::max(s.render.lodPixels, opt_.movingLodPixels);
  s.render.lodAttenuation = std::max(s.render.lodAttenuation, opt_.movingLodAttenuation);
  if (opt_.movingResolution > 0) s.surface.resolution = std::min(s.surface.resolution, std::max(opt_.movingResolution, 2u));
  return s;
}

// The size drawn this frame: the render size, or --moving-scale of it while something moves.
VkExtent2D Viewer::drawnExtent() const {
  if (!drawnMoving_ || opt_.movingScale >= 1) return renderExtent_;
  return {std::max(1u, uint32_t(std::lround(renderExtent_.width * opt_.movingScale))),
          std::max(1u, uint32_t(std::lround(renderExtent_.height * opt_.movingScale)))};
}

void Viewer::handleInput(double dt) {
  const std::vector<int> keys = std::move(input_.keys);
  input_.keys.clear();
  const double current = manualExposure_ > 0 ? manualExposure_ : std::max(meteredExposure_, 1e-9);
  moving_ = false;
  for (int key : keys) {
    // Keys that change what is drawn (not the exposure, the help, quitting, the pause itself).
    const bool still = key == GLFW_KEY_ESCAPE || key == GLFW_KEY_H || key == GLFW_KEY_SPACE || key == GLFW_KEY_MINUS ||
                       key == GLFW_KEY_EQUAL || key == GLFW_KEY_X;
    moving_ = moving_ || !still;
    switch (key) {
      case GLFW_KEY_ESCAPE: quit_ = true; break;
      case GLFW_KEY_H:
        std::fprintf(stdout, "%s", keyHelp());
        std::fflush(stdout);
        break;
      case GLFW_KEY_SPACE: paused_ = !paused_; break;
      case GLFW_KEY_C: camera_.toggleMode(); break;
      case GLFW_KEY_R: camera_.reset(); break;
      case GLFW_KEY_LEFT: scene_.sun.azimuthDeg = std::remainder(scene_.sun.azimuthDeg - 5.0, 360.0); break;
      case GLFW_KEY_RIGHT: scene_.sun.azimuthDeg = std::remainder(scene_.sun.azimuthDeg + 5.0, 360.0); break;
      case GLFW_KEY_UP: scene_.sun.zenithDeg = std::max(0.0, scene_.sun.zenithDeg - 2.0); break;
      case GLFW_KEY_DOWN: scene_.sun.zenithDeg = std::min(85.0, scene_.sun.zenithDeg + 2.0); break;
      case GLFW_KEY_LEFT_BRACKET: turbidity_ = std::max(0.05, turbidity_ / 1.25); break;
      case GLFW_KEY_RIGHT_BRACKET: turbidity_ = std::min(50.0, turbidity_ * 1.25); break;
      case GLFW_KEY_COMMA: scene_.water.g = std::max(-0.95, scene_.water.g - 0.05); break;
      case GLFW_KEY_PERIOD: scene_.water.g = std::min(0.95, scene_.water.g + 0.05); break;
      case GLFW_KEY_N: scene_.surface.resolution = std::max(8u, scene_.surface.resolution / 2); break;
      case GLFW_KEY_M: scene_.surface.resolution = std::min(1024u, scene_.surface.resolution * 2); break;
      case GLFW_KEY_MINUS: manualExposure_ = current / 1.25; break;
      case GLFW_KEY_EQUAL: manualExposure_ = current * 1.25; break;
      case GLFW_KEY_X: manualExposure_ = meteredExposure_ = 0; break;
      default: break;
    }
  }
  // Movement: held keys, metres per second of wall time (Shift: 4x), capped per frame so that one
  // slow frame (software rendering) does not jump far.
  GLFWwindow* w = host_->window();
  auto held = [&](int k) { return glfwGetKey(w, k) == GLFW_PRESS ? 1.0 : 0.0; };
  const double step = std::min(dt, 0.25) * 2.0 * (held(GLFW_KEY_LEFT_SHIFT) > 0 ? 4.0 : 1.0);
  const double fwd = held(GLFW_KEY_W) - held(GLFW_KEY_S) + 0.5 * input_.scroll;
  const double right = held(GLFW_KEY_D) - held(GLFW_KEY_A);
  const double up = held(GLFW_KEY_E) - held(GLFW_KEY_Q);
  input_.scroll = 0;
  if (fwd != 0 || right != 0 || up != 0) camera_.move(fwd * step, right * step, up * step);
  if (input_.dragX != 0 || input_.dragY != 0) camera_.drag(input_.dragX, input_.dragY);
  moving_ = moving_ || fwd != 0 || right != 0 || up != 0 || input_.dragX != 0 || input_.dragY != 0;
  input_.dragX = input_.dragY = 0;
}

void Viewer::updateTitle() {
  char buf[640];
  const PassTimes& g = lastStats_.gpu;
  const Scene drawn = drawnScene();
  std::snprintf(buf, sizeof buf,
                "lightshafts-view | %ux%u grid %u | %s budget: lod %.0f px, attenuation %.2g, row step %u | GPU %.1f ms: surface %.1f, decomposition %.1f, raster %.1f, "
                "composite %.1f%s | t %.2f s%s | sun %.0f/%.0f | turbidity %.2f | g %.2f | exposure %s%.3g | %s",
                drawn.camera.width, drawn.camera.height, drawn.surface.resolution, drawnMoving_ ? "moving" : "full",
                drawn.render.lodPixels, drawn.render.lodAttenuation, lastStats_.shaftsRowStep, g.frame, g.surface, g.decomposition, g.raster,
                g.composite, lastStats_.overflow ? " (overflow)" : "", lastStatsTime_, paused_ ? " (paused)" : "", scene_.sun.zenithDeg,
                scene_.sun.azimuthDeg, turbidity_, scene_.water.g, manualExposure_ > 0 ? "" : "auto ", exposure(),
                camera_.mode() == ViewCamera::Mode::Fly ? "fly" : "orbit");
  glfwSetWindowTitle(host_->window(), buf);
}

void Viewer::writeScreenshot() {
  if (!screenshotReady_) throw std::runtime_error("no frame was rendered for the screenshot");
  const uint32_t w = screenshotExtent_.width, h = screenshotExtent_.height;
  std::vector<uint8_t> rgb(size_t(w) * h * 3);
  const uint8_t* src = static_cast<const uint8_t*>(screenshotBuffer_.mapped());
  const VkFormat f = host_->swapchain().format;
  const bool bgra = f == VK_FORMAT_B8G8R8A8_SRGB || f == VK_FORMAT_B8G8R8A8_UNORM;
  for (size_t i = 0; i < size_t(w) * h; ++i) {
    rgb[i * 3 + 0] = src[i * 4 + (bgra ? 2 : 0)];
    rgb[i * 3 + 1] = src[i * 4 + 1];
    rgb[i * 3 + 2] = src[i * 4 + (bgra ? 0 : 2)];
  }
  tools::writePngRgb8(opt_.screenshot, w, h, rgb);
}

void Viewer::run() {
  create();
  if (!opt_.screenshot.empty() && !host_->swapchain().readable)
    throw std::runtime_error("--screenshot: the window surface does not allow reading its images (no TRANSFER_SRC usage)");
  if (!opt_.quiet && opt_.frames == 0) std::fprintf(stderr, "lightshafts-view on %s; press H for the keys\n", host_->deviceName().c_str());

  auto last = std::chrono::steady_clock::now();
  uint64_t drawn = 0;
  uint32_t extra = 0;  // scripted runs: frames drawn beyond --frames (see below)
  while (!quit_ && !glfwWindowShouldClose(host_->window())) {
    glfwPollEvents();
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    handleInput(dt);
    if (input_.resized || !host_->swapchain().handle) {
      input_.resized = false;
      waitIdle();
      recreateTargets();
      if (!host_->swapchain().handle) {
        glfwWaitEvents();  // minimised
        continue;
      }
    }
    const bool lastFrame = opt_.frames > 0 && drawn + 1 >= uint64_t(opt_.frames) + extra;
    if (!frame(lastFrame && !opt_.screenshot.empty())) {
      input_.resized = true;
      continue;
    }
    ++drawn;
    if (!paused_) time_ += opt_.frames > 0 ? opt_.timeStep : std::min(dt, 0.25);
    updateTitle();
    if (lastFrame) {
      waitIdle();
      host_->checkValidation();
      // One more frame when this one overflowed the sub-volume buffer (the renderer grows it) or
      // had no metered exposure yet (the very first frame with automatic exposure).
      if ((lastStats_.overflow || !lastExposureKnown_) && extra < 4) {
        ++extra;
        screenshotReady_ = false;
        continue;
      }
      if (lastStats_.overflow) throw std::runtime_error("the sub-volume buffer still overflows after growing");
      break;
    }
  }
  waitIdle();
  host_->checkValidation();
  if (opt_.screenshot.empty()) return;
  writeScreenshot();
  if (!opt_.quiet) {
    const PassTimes& g = lastStats_.gpu;
    std::fprintf(stderr,
                 "lightshafts-view on %s: %llu frames, last at t = %.3f s (%s budget), drawn at %ux%u (row step %u): GPU %.2f ms (surface %.2f, "
                 "decomposition %.2f, raster %.2f, composite %.2f), exposure %.4g; wrote %s (%ux%u)\n",
                 host_->deviceName().c_str(), static_cast<unsigned long long>(drawn), lastStatsTime_, drawnMoving_ ? "moving" : "full",
                 drawnExtent().width, drawnExtent().height, lastStats_.shaftsRowStep,
                 g.frame, g.surface, g.decomposition,
                 g.raster, g.composite, exposure(), opt_.screenshot.c_str(), screenshotExtent_.width, screenshotExtent_.height);
  }
}

}  // namespace

const char* keyHelp() {
  return "Keys:\n"
         "  mouse drag (left)   look around (fly) / swing around the target (orbit)\n"
         "  W S / mouse wheel   forward, back (orbit: toward, away from the target)\n"
         "  A D                 left, right\n"
         "  Q E                 down, up (the eye stays under water)\n"
         "  Shift               move 4x faster\n"
         "  C                   toggle fly / orbit camera\n"
         "  R                   reset the camera to the scene's\n"
         "  Space               pause / run the waves\n"
         "  Left Right          sun azimuth -/+ 5 deg\n"
         "  Up Down             sun zenith -/+ 2 deg (0..85)\n"
         "  [ ]                 turbidity (scales absorption and scattering) / and x 1.25\n"
         "  , .                 Henyey-Greenstein g -/+ 0.05\n"
         "  N M                 surface grid resolution / and x 2\n"
         "  - =                 exposure / and x 1.25 (manual)\n"
         "  X                   automatic exposure again\n"
         "  H                   print these keys\n"
         "  Esc                 quit\n";
}

void runViewer(const ViewerOptions& options) {
  Viewer v(options);
  v.run();
}

}  // namespace lightshafts::view

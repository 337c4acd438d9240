// The embedding contract of renderer.h: no global state (two renderers on one device), targets of
// any size from one frame to the next (resize), destroy/recreate without leaking Vulkan objects,
// synchronization validation clean, and errors at the boundary returned as values with reasons.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>

#include "gpu_fixture.h"
#include "image_stats.h"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

namespace lightshafts::testing {
namespace {

// The Khronos validation layer of Debian 12 (1.3.239) leaks about 7 KB of its synchronization
// validator's own state at vkDestroyDevice (reference cycles only: LeakSanitizer finds no direct
// leak; the same test without synchronization validation is leak-free under ASan). In sanitizer
// builds, allocations made on this thread while a synchronization-validation context lives are
// exempt from leak checking; every code path of ours here is leak-checked by the other tests.
struct SyncValidatorLeaksIgnored {
#if defined(__SANITIZE_ADDRESS__)
  SyncValidatorLeaksIgnored() { __lsan_disable(); }
  ~SyncValidatorLeaksIgnored() { __lsan_enable(); }
#endif
};

bool identical(const ImageRgb& a, const ImageRgb& b) { return a.width == b.width && a.height == b.height && a.rgb == b.rgb; }

std::unique_ptr<Renderer> makeRenderer(HeadlessContext& ctx, const Scene& s, uint32_t framesInFlight = 1) {
  auto r = Renderer::create(ctx.deviceInfo(framesInFlight));
  if (!r) throw std::runtime_error(r.error().message);
  if (Status st = r.value()->setScene(s); !st) throw std::runtime_error(st.error().message);
  return std::move(r.value());
}

// Two renderers with different scenes, used alternately on one device, each give the image a lone
// renderer gives: nothing is shared between them (a shared buffer or pipeline state would mix them).
TEST_F(GpuTest, TwoRenderersOnOneDeviceDoNotInterfere) {
  HeadlessContext& ctx = sharedContext();
  Scene a = smallDefaultScene(64, 48, 12);
  Scene b = smallDefaultScene(64, 48, 9);
  b.sun.zenithDeg = 50;
  b.camera.lookAt = {4, 3, -2};
  const ImageRgb aloneA = renderGpu(a).image, aloneB = renderGpu(b).image;
  ASSERT_FALSE(identical(aloneA, aloneB));
  auto ra = makeRenderer(ctx, a), rb = makeRenderer(ctx, b);
  for (int i = 0; i < 2; ++i) {
    EXPECT_TRUE(identical(ctx.render(*ra, 64, 48).image, aloneA)) << "frame " << i;
    EXPECT_TRUE(identical(ctx.render(*rb, 64, 48).image, aloneB)) << "frame " << i;
  }
}

// The host's targets change size between frames: every frame equals a fresh renderer's frame at
// that size (stale viewport, uniforms or buffers sized for the old target would show).
TEST_F(GpuTest, ResizeOfTheHostTargetBetweenFrames) {
  HeadlessContext& ctx = sharedContext();
  const Scene s = smallDefaultScene(64, 48, 10);
  auto r = makeRenderer(ctx, s, 2);
  for (auto [w, h] : {std::pair{64u, 48u}, {96u, 40u}, {32u, 64u}, {64u, 48u}}) {
    Scene sized = s;
    sized.camera.width = w;
    sized.camera.height = h;
    const ImageRgb fresh = renderGpu(sized).image;
    EXPECT_TRUE(identical(ctx.render(*r, w, h).image, fresh)) << w << "x" << h;
  }
}

// 100 create/render/destroy cycles on a device of their own: when that device is destroyed, the
// validation layer's object tracker reports every Vulkan object a renderer failed to destroy.
TEST(Embedding, DestroyAndRecreate100TimesLeaksNoVulkanObject) {
  auto messages = std::make_shared<std::atomic<int>>(0);
  {
    ContextOptions o;
    o.validation = true;
    o.onValidationMessage = [messages](const std::string&) { messages->fetch_add(1); };
    auto ctx = HeadlessContext::create(o);
    const Scene s = smallDefaultScene(16, 12, 4);
    // Every cycle creates a renderer with its buffers, pools and query pools; every 10th also builds
    // its pipelines (setScene) and renders (shader compilation under validation costs seconds).
    for (int i = 0; i < 100; ++i) {
      auto created = Renderer::create(ctx->deviceInfo(1 + i % 3));
      ASSERT_TRUE(created) << created.error().message;
      if (i % 10 == 0) {
        ASSERT_TRUE(created.value()->setScene(s));
        const auto f = ctx->render(*created.value(), 16, 12);
        ASSERT_TRUE(allFinite(f.image));
      }
    }
    EXPECT_EQ(messages->load(), 0);
  }  // vkDestroyDevice: leaked objects are reported here
  EXPECT_EQ(messages->load(), 0) << "the validation layer reported objects left alive";
}

// Synchronization validation (hazards between the renderer's passes, its frames in flight and the
// host's images, including a host depth buffer) on a context of its own.
TEST(Embedding, SynchronizationValidationIsClean) {
  auto messages = std::make_shared<std::atomic<int>>(0);
  {
    [[maybe_unused]] SyncValidatorLeaksIgnored ignored;
    ContextOptions o;
    o.validation = true;
    o.synchronizationValidation = true;
    o.onValidationMessage = [messages](const std::string&) { messages->fetch_add(1); };
    auto ctx = HeadlessContext::create(o);
    Scene s = smallDefaultScene(48, 32, 8);
    s.water.ambient = {0.1, 0.2, 0.3};
    s.sky.radiance = {5, 8, 10};
    DeviceInfo info = ctx->deviceInfo(2);
    info.vertexBufferBytes = 1024 * 3 * 48;  // several batches per frame: their barriers are checked too
    auto created = Renderer::create(info);
    ASSERT_TRUE(created);
    std::unique_ptr<Renderer> r = std::move(created.value());
    ASSERT_TRUE(r->setScene(s));
    HostDepth depth;
    depth.values.assign(48 * 32, 0.99f);
    for (int i = 0; i < 3; ++i) ctx->render(*r, 48, 32, i == 1 ? &depth : nullptr);
    s.surface.resolution = 12;  // buffers re-created between frames
    ASSERT_TRUE(r->setScene(s));
    ctx->render(*r, 48, 32, &depth);
  }
  EXPECT_EQ(messages->load(), 0);
}

// A frame needing more triangles than the vertex buffer's budget is emitted and drawn in batches
// (also what keeps the buffer within maxStorageBufferRange): the image is the single-batch image,
// bit for bit, since the additive blend order is the slot order either way.
TEST_F(GpuTest, BatchedFramesEqualOneBatchFrames) {
  HeadlessContext& ctx = sharedContext();
  const Scene s = smallDefaultScene(96, 64, 24);
  for (const Decomposition d : {Decomposition::Volumes, Decomposition::Tetrahedra}) {
    SCOPED_TRACE(d == Decomposition::Volumes ? "volumes" : "tetrahedra");
    Scene sd = s;
    sd.render.decomposition = d;
    const HeadlessContext::Frame one = renderGpu(sd);
    ASSERT_EQ(one.stats.batches, 1u);
    DeviceInfo small = ctx.deviceInfo();
    small.vertexBufferBytes = 1024 * 3 * 48;  // 1024 triangles of tetrahedra regions (1536 of hulls) per batch
    auto r = Renderer::create(small);
    ASSERT_TRUE(r);
    ASSERT_TRUE(r.value()->setScene(sd));
    const HeadlessContext::Frame batched = ctx.render(*r.value(), 96, 64);
    EXPECT_EQ(batched.attempts, 1) << "the first frame's capacity is planned at record time, from the scene";
    EXPECT_FALSE(batched.stats.overflow);
    EXPECT_EQ(batched.stats.trianglesNeeded, one.stats.trianglesNeeded);
    EXPECT_GE(batched.stats.triangleCapacity, batched.stats.trianglesNeeded);
    EXPECT_GT(batched.stats.batches, 2u);
    EXPECT_TRUE(identical(batched.image, one.image));
  }
}

// Misuse at the boundary gives an error value that names the problem, never an abort.
// A slot that drew a batched proposed frame and then a conventional one: the conventional frame's
// statistics come from the CPU, not from the proposed frame's counters still in the slot (which
// once made readStats report an overflow, and HeadlessContext::render retry and give up).
TEST_F(GpuTest, ConventionalAfterBatchedFrameReportsNoOverflow) {
  HeadlessContext& ctx = sharedContext();
  Scene s = smallDefaultScene(96, 64, 64);
  DeviceInfo small = ctx.deviceInfo();
  small.vertexBufferBytes = 1024 * 3 * 48;  // 1536 hull triangles per batch
  auto r = Renderer::create(small);
  ASSERT_TRUE(r);
  ASSERT_TRUE(r.value()->setScene(s));
  const HeadlessContext::Frame batched = ctx.render(*r.value(), 96, 64);
  ASSERT_GT(batched.stats.trianglesNeeded, batched.stats.triangleCapacity / batched.stats.batches)
      << "the slot's counters must need more than one batch holds";
  s.render.method = Method::Conventional;
  ASSERT_TRUE(r.value()->setScene(s));
  const HeadlessContext::Frame conventional = ctx.render(*r.value(), 96, 64);
  EXPECT_FALSE(conventional.stats.overflow);
  EXPECT_EQ(conventional.attempts, 1);
  EXPECT_EQ(conventional.stats.batches, 1u);
  EXPECT_GT(conventional.stats.tetrahedra, 0u);
}

TEST_F(GpuTest, BoundaryErrorsAreValuesWithReasons) {
  HeadlessContext& ctx = sharedContext();
  DeviceInfo none;
  auto bad = Renderer::create(none);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("instance"), std::string::npos);
  DeviceInfo tooMany = ctx.deviceInfo(9);
  auto bad2 = Renderer::create(tooMany);
  ASSERT_FALSE(bad2);
  EXPECT_NE(bad2.error().message.find("framesInFlight"), std::string::npos);

  auto r = Renderer::create(ctx.deviceInfo(2));
  ASSERT_TRUE(r);
  FrameInputs in;
  const Status early = r.value()->record(VK_NULL_HANDLE, in);
  ASSERT_FALSE(early);
  EXPECT_NE(early.error().message.find("setScene"), std::string::npos);
  Scene s = smallDefaultScene(16, 12, 4);
  s.surface.resolution = 1;
  const Status badScene = r.value()->setScene(s);
  ASSERT_FALSE(badScene);
  EXPECT_NE(badScene.error().message.find("surface.resolution"), std::string::npos);
  ASSERT_TRUE(r.value()->setScene(smallDefaultScene(16, 12, 4)));
  in.slot = 2;
  const Status slot = r.value()->record(VK_NULL_HANDLE, in);
  ASSERT_FALSE(slot);
  EXPECT_NE(slot.error().message.find("slot"), std::string::npos);
  auto stats = r.value()->readStats(5);
  ASSERT_FALSE(stats);
}

}  // namespace
}  // namespace lightshafts::testing

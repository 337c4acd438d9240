// Faults a host meets (docs/reliability.md): every allocation, buffer, image, pipeline, descriptor
// and query-pool creation that Renderer::create, setScene and a first frame make is failed in turn
// (a vkGetInstanceProcAddr interposer, tests/support/fault_injection.h), and so is every host
// allocation through DeviceInfo::allocator. Each time: the call reports an Error naming the failed
// Vulkan call and its VkResult, nothing crashes or hangs, the renderer is then usable (or was never
// made), and the validation layer's object tracker reports nothing left alive when the device is
// destroyed. Device loss from a submit or a query read is reported by readStats and record().
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "fault_injection.h"
#include "gpu/device.h"
#include "gpu_fixture.h"
#include "lightshafts/context.h"
#include "lightshafts/renderer.h"

namespace {

using namespace lightshafts;
using lightshafts::testing::FailingAllocator;
using lightshafts::testing::FaultInjector;

Scene tinyScene() { return lightshafts::testing::smallDefaultScene(24, 16, 8); }

struct Outcome {
  bool failed = false;       // some stage reported an error
  std::string stage, message;
  VkResult result = VK_SUCCESS;
  bool usableAfter = false;  // with faults off: setScene + a frame work (or create does)
  uint32_t validation = 0;   // validation messages, including leaks reported at vkDestroyDevice
  std::string lastValidation;
  int64_t calls = 0;         // faultable calls made while armed
};

// One run on a fresh context (its own instance and device, validation on): create, setScene, one
// frame, with fault `n` armed by `arm`; then faults off, and the renderer (or a new one) must work.
template <class Arm, class Disarm, class Calls>
Outcome run(const Scene& scene, const VkAllocationCallbacks* allocator, Arm arm, Disarm disarm, Calls calls) {
  Outcome o;
  {
    ContextOptions co;
    co.validation = true;
    co.quiet = std::getenv("LIGHTSHAFTS_FAULT_VERBOSE") == nullptr;
    co.interposeProcAddr = &FaultInjector::interpose;
    uint32_t validation = 0;
    std::string last;
    // The layer reports a VkResult error the driver returned (a failed host allocation reaches the
    // driver below the layer) as a message that is just the result's name: that one is the fault
    // itself, not a problem; every other message (a leak at vkDestroyDevice, misuse) counts.
    co.onValidationMessage = [&](const std::string& m) {
      if (m == "VK_ERROR_OUT_OF_HOST_MEMORY") return;
      ++validation, last = m;
    };
    auto ctx = HeadlessContext::create(co);
    DeviceInfo info = ctx->deviceInfo();
    info.allocator = allocator;
    std::unique_ptr<Renderer> renderer;
    arm();
    auto fail = [&](const char* stage, const std::string& message, VkResult r) {
      o.failed = true, o.stage = stage, o.message = message, o.result = r;
    };
    auto created = Renderer::create(info);
    if (!created) {
      fail("create", created.error().message, created.error().vkResult);
    } else {
      renderer = std::move(created.value());
      Status s = renderer->setScene(scene);
      if (!s) {
        fail("setScene", s.error().message, s.error().vkResult);
      } else {
        try {
          ctx->render(*renderer, scene.camera.width, scene.camera.height);
        } catch (const std::exception& e) {
          fail("first frame", e.what(), VK_ERROR_UNKNOWN);
        }
      }
    }
    o.calls = calls();
    disarm();
    try {
      if (!renderer) {
        auto again = Renderer::create(info);
        if (again) renderer = std::move(again.value());
      }
      if (renderer && renderer->setScene(scene)) {
        const HeadlessContext::Frame f = ctx->render(*renderer, scene.camera.width, scene.camera.height);
        bool finite = true;
        for (float v : f.image.rgb) finite = finite && std::isfinite(v);
        o.usableAfter = finite;
      }
    } catch (const std::exception& e) {
      o.lastValidation = std::string("after the fault: ") + e.what();
    }
    renderer.reset();
    ctx.reset();  // vkDestroyDevice: the object tracker reports anything still alive
    o.validation = validation;
    if (o.lastValidation.empty()) o.lastValidation = last;
  }
  return o;
}

TEST(FaultInjection, EveryFailingVulkanCallIsReportedAndLeavesNothingBehind) {
  const Scene scene = tinyScene();
  FaultInjector& fi = FaultInjector::get();
  // A clean run counts the faultable calls.
  const Outcome clean = run(scene, nullptr, [&] { fi.arm(-1); }, [&] { fi.disarm(); }, [&] { return fi.calls(); });
  ASSERT_FALSE(clean.failed) << clean.stage << ": " << clean.message;
  ASSERT_EQ(clean.validation, 0u) << clean.lastValidation;
  ASSERT_GT(clean.calls, 10);
  int covered = 0;
  for (int64_t n = 0; n < clean.calls; ++n) {
    const Outcome o = run(scene, nullptr, [&] { fi.arm(n); }, [&] { fi.disarm(); }, [&] { return fi.calls(); });
    const std::string what = "fault " + std::to_string(n) + " (" + fi.injected() + " -> " + gpu::resultName(fi.injectedResult()) + ")";
    ASSERT_FALSE(fi.injected().empty()) << what << ": not reached";
    EXPECT_TRUE(o.failed) << what << ": no error reported";
    EXPECT_NE(o.message.find(fi.injected()), std::string::npos) << what << " at " << o.stage << ": " << o.message;
    EXPECT_NE(o.message.find(gpu::resultName(fi.injectedResult())), std::string::npos) << what << ": " << o.message;
    if (o.stage != "first frame") {
      EXPECT_EQ(o.result, fi.injectedResult()) << what << ": " << o.message;
    }
    EXPECT_TRUE(o.usableAfter) << what << ": the renderer does not work once faults stop; " << o.lastValidation;
    EXPECT_EQ(o.validation, 0u) << what << ": " << o.lastValidation;
    ++covered;
  }
  std::printf("fault injection: %d Vulkan calls failed in turn (create, setScene, first frame), all reported and clean\n",
              covered);
}

TEST(FaultInjection, EveryFailingHostAllocationIsReportedAndLeavesNothingBehind) {
  const Scene scene = tinyScene();
  FailingAllocator alloc;
  FaultInjector::get().arm(-1);
  const Outcome clean = run(scene, alloc.callbacks(), [&] { alloc.arm(-1); }, [&] { alloc.disarm(); }, [&] { return alloc.calls(); });
  ASSERT_FALSE(clean.failed) << clean.stage << ": " << clean.message;
  ASSERT_EQ(clean.validation, 0u) << clean.lastValidation;
  ASSERT_EQ(alloc.live(), 0) << "host allocations left alive after the renderer was destroyed";
  ASSERT_GT(clean.calls, 0);
  int covered = 0;
  for (int64_t n = 0; n < clean.calls; ++n) {
    const Outcome o = run(scene, alloc.callbacks(), [&] { alloc.arm(n); }, [&] { alloc.disarm(); }, [&] { return alloc.calls(); });
    const std::string what = "host allocation " + std::to_string(n);
    ASSERT_TRUE(alloc.failed()) << what << ": not reached";
    EXPECT_TRUE(o.failed) << what << ": no error reported";
    EXPECT_NE(o.message.find("VK_ERROR_OUT_OF_HOST_MEMORY"), std::string::npos) << what << " at " << o.stage << ": " << o.message;
    EXPECT_TRUE(o.usableAfter) << what << ": " << o.lastValidation;
    EXPECT_EQ(o.validation, 0u) << what << ": " << o.lastValidation;
    EXPECT_EQ(alloc.live(), 0) << what << ": host allocations left alive";
    ++covered;
  }
  std::printf("fault injection: %d host allocations failed in turn, all reported and clean\n", covered);
}

// Device loss from a submit or from a query read: readStats and the next record() say so, nothing
// waits forever, and the renderer and device can still be destroyed.
TEST(FaultInjection, DeviceLossIsReportedByReadStatsAndRecord) {
  const Scene scene = tinyScene();
  FaultInjector& fi = FaultInjector::get();
  for (const auto at : {FaultInjector::LossAt::Submit, FaultInjector::LossAt::QueryRead}) {
    SCOPED_TRACE(at == FaultInjector::LossAt::Submit ? "loss at submit" : "loss at query read");
    fi.arm(-1);
    ContextOptions co;
    co.validation = true;
    co.quiet = true;
    co.interposeProcAddr = &FaultInjector::interpose;
    auto ctx = HeadlessContext::create(co);
    auto created = Renderer::create(ctx->deviceInfo());
    ASSERT_TRUE(created) << created.error().message;
    auto& renderer = *created.value();
    ASSERT_TRUE(renderer.setScene(scene));
    ctx->render(renderer, 24, 16);  // a good frame first
    const auto frameError = [&] {
      try {
        ctx->render(renderer, 24, 16);
      } catch (const std::exception& e) {
        return std::string(e.what());
      }
      return std::string("no error");
    };
    fi.armDeviceLoss(at, 0);
    const std::string message = frameError();
    EXPECT_NE(message.find("VK_ERROR_DEVICE_LOST"), std::string::npos) << message;
    ASSERT_TRUE(fi.deviceLost());
    const auto st = renderer.readStats(0);
    ASSERT_FALSE(st) << "readStats after a device loss";
    EXPECT_EQ(st.error().vkResult, VK_ERROR_DEVICE_LOST) << st.error().message;
    EXPECT_NE(st.error().message.find("device"), std::string::npos) << st.error().message;
    // record() reports it too, whatever the host does next.
    const std::string recordMessage = frameError();
    EXPECT_NE(recordMessage.find("VK_ERROR_DEVICE_LOST"), std::string::npos) << recordMessage;
    created.value().reset();
    ctx.reset();
    fi.restoreDevice();
  }
}

// More memory than the device allows: a grid whose surface buffer exceeds maxStorageBufferRange is
// refused at setScene with what it would need and the largest grid that fits, nothing allocated,
// and the renderer goes on working. (A frame needing more triangles than the vertex buffer holds is
// drawn in batches: GpuTest.BatchedFramesEqualOneBatchFrames.)
TEST(FaultInjection, GridBeyondTheDeviceLimitIsRefusedWithWhatItNeeds) {
  HeadlessContext& ctx = lightshafts::testing::sharedContext();
  auto r = Renderer::create(ctx.deviceInfo(1));
  ASSERT_TRUE(r) << r.error().message;
  Scene s = tinyScene();
  s.surface.resolution = 4096;  // 768 MiB of surface: above every maxStorageBufferRange of 128 MiB..512 MiB
  const Status st = r.value()->setScene(s);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().vkResult, VK_ERROR_OUT_OF_DEVICE_MEMORY);
  EXPECT_EQ(st.error().message.rfind("surface.resolution 4096: the surface buffer would need 768 MiB", 0), 0u) << st.error().message;
  EXPECT_NE(st.error().message.find("maxStorageBufferRange"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("the largest grid"), std::string::npos) << st.error().message;
  EXPECT_EQ(r.value()->surfaceBytes(), 0u) << "nothing may have been allocated";
  ASSERT_TRUE(r.value()->setScene(tinyScene()));
  const HeadlessContext::Frame f = ctx.render(*r.value(), 24, 16);
  EXPECT_GT(f.image.rgb[0] + f.image.rgb[100], 0.0f);
}

}  // namespace

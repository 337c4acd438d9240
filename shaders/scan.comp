#version 460
// Scan pass: per-volume triangle counts -> exclusive offsets (in place), the total, and the indirect
// draw arguments of each batch. One workgroup; each invocation scans a contiguous chunk, so the offsets are exact
// integers independent of scheduling.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = LIGHTSHAFTS_SCAN_GROUP_SIZE) in;
layout(std430, set = 0, binding = kBindingCounts) buffer CountsBuf { uint counts[]; };
layout(std430, set = 0, binding = kBindingCounters) buffer CountersBuf { CountersGpu counters; };

shared uint partial[LIGHTSHAFTS_SCAN_GROUP_SIZE];
shared uint kept[LIGHTSHAFTS_SCAN_GROUP_SIZE];

void main() {
  uint volumes = frame.volumeCount;
  uint lane = gl_LocalInvocationID.x;
  uint chunk = (volumes + kScanGroupSize - 1u) / kScanGroupSize;
  uint begin = min(lane * chunk, volumes), end = min(begin + chunk, volumes);
  uint sum = 0u, nonzero = 0u;
  for (uint v = begin; v < end; ++v) {
    uint c = counts[v];
    sum += c;
    nonzero += c > 0u ? 1u : 0u;
  }
  partial[lane] = sum;
  kept[lane] = nonzero;
  barrier();
  if (lane == 0u) {
    uint run = 0u, keptTotal = 0u;
    for (uint i = 0u; i < kScanGroupSize; ++i) {
      uint s = partial[i];
      partial[i] = run;
      run += s;
      keptTotal += kept[i];
    }
    uint capacity = frame.batchCapacity;  // triangles per batch
    for (uint k = 0u; k < kMaxBatches; ++k) {
      uint begin = k * capacity;
      uint n = run > begin ? min(run - begin, capacity) : 0u;
      counters.draws[k] = uvec4(n * 3u, 1u, 0u, 0u);
    }
    counters.trianglesNeeded = run;
    counters.volumesKept = keptTotal;
    counts[volumes] = run;  // offsets[v + 1] - offsets[v] is volume v's triangle count
  }
  barrier();
  uint run = partial[lane];
  for (uint v = begin; v < end; ++v) {
    uint c = counts[v];
    counts[v] = run;
    run += c;
  }
}

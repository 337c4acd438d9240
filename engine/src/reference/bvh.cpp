#include "bvh.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace lightshafts::reference {

namespace {
constexpr uint32_t kLeafSize = 4;

inline bool slab(const float lo[3], const float hi[3], const double o[3], const double invD[3], double lMax) {
  double t0 = 0.0, t1 = lMax;
  for (int a = 0; a < 3; ++a) {
    double tn = (double(lo[a]) - o[a]) * invD[a];
    double tf = (double(hi[a]) - o[a]) * invD[a];
    if (std::isnan(tn) || std::isnan(tf)) {  // o on the slab's plane with d parallel to it
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    if (tn > tf) std::swap(tn, tf);
    t0 = std::max(t0, tn);
    t1 = std::min(t1, tf);
    if (t0 > t1) return false;
  }
  return true;
}
}  // namespace

void Bvh::build(std::vector<BvhBox> boxes) {
  nodes_.clear();
  order_.resize(boxes.size());
  for (uint32_t i = 0; i < order_.size(); ++i) order_[i] = i;
  if (boxes.empty()) {
    boxes_.clear();
    return;
  }
  std::vector<float> centroid(boxes.size() * 3);
  for (size_t i = 0; i < boxes.size(); ++i)
    for (int a = 0; a < 3; ++a) centroid[i * 3 + a] = 0.5f * (boxes[i].lo[a] + boxes[i].hi[a]);

  nodes_.reserve(2 * boxes.size() / kLeafSize + 2);
  struct Task {
    uint32_t node, begin, end;
  };
  std::vector<Task> stack;
  nodes_.push_back({});
  stack.push_back({0, 0, uint32_t(boxes.size())});
  while (!stack.empty()) {
    const Task task = stack.back();
    stack.pop_back();
    Node node;
    float clo[3], chi[3];
    for (int a = 0; a < 3; ++a) {
      node.lo[a] = clo[a] = std::numeric_limits<float>::infinity();
      node.hi[a] = chi[a] = -std::numeric_limits<float>::infinity();
    }
    for (uint32_t k = task.begin; k < task.end; ++k) {
      const uint32_t p = order_[k];
      for (int a = 0; a < 3; ++a) {
        node.lo[a] = std::min(node.lo[a], boxes[p].lo[a]);
        node.hi[a] = std::max(node.hi[a], boxes[p].hi[a]);
        clo[a] = std::min(clo[a], centroid[p * 3 + a]);
        chi[a] = std::max(chi[a], centroid[p * 3 + a]);
      }
    }
    const uint32_t n = task.end - task.begin;
    if (n <= kLeafSize) {
      node.first = task.begin;
      node.count = n;
      nodes_[task.node] = node;
      continue;
    }
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (chi[a] - clo[a] > chi[axis] - clo[axis]) axis = a;
    const uint32_t mid = task.begin + n / 2;
    std::nth_element(order_.begin() + task.begin, order_.begin() + mid, order_.begin() + task.end,
                     [&](uint32_t x, uint32_t y) {
                       const float cx = centroid[x * 3 + axis], cy = centroid[y * 3 + axis];
                       return cx < cy || (cx == cy && x < y);
                     });
    node.first = uint32_t(nodes_.size());
    node.count = 0;
    nodes_[task.node] = node;
    nodes_.push_back({});
    nodes_.push_back({});
    stack.push_back({node.first + 1, mid, task.end});
    stack.push_back({node.first, task.begin, mid});
  }
  boxes_.resize(boxes.size());
  for (size_t k = 0; k < order_.size(); ++k) boxes_[k] = boxes[order_[k]];
}

void Bvh::query(const double o[3], const double invD[3], double lMax, std::vector<uint32_t>& out) const {
  if (nodes_.empty()) return;
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!slab(node.lo, node.hi, o, invD, lMax)) continue;
    if (node.count > 0) {
      for (uint32_t k = node.first; k < node.first + node.count; ++k)
        if (slab(boxes_[k].lo, boxes_[k].hi, o, invD, lMax)) out.push_back(order_[k]);
    } else {
      stack[top++] = node.first + 1;
      stack[top++] = node.first;
    }
  }
}

}  // namespace lightshafts::reference

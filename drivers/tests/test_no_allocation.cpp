// The per-cycle paths of the codec, the packer and the supervisor allocate nothing (a counting global
// operator new sees every heap allocation of this test program).
#include "drivers/can/driver_supervisor.hpp"
#include "drivers/can/setpoint_packer.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace ema::drivers::can {
namespace {

TEST(drivers_NoAllocation, PackingAndSupervisingACycleAllocateNothing) {
  CanLinkConfig c;
  for (std::uint8_t n = 1; n <= 8; ++n) {
    c.node_ids.push_back(n);
    c.coils.push_back({n, 0});
  }
  SetpointPacker packer(c);
  DriverSupervisor sup(c);
  control::CoilVector current(8);
  current.setConstant(1.5);
  CycleFrames out;
  const Frame hb = encode(Heartbeat{2, NodeState::kOperational, 0, 0});
  const Frame st = encode(Status{2, 0, 150, 30, 0, 192, 0});
  Frame bad = st;
  bad.data[3] ^= 1;

  const long before = g_allocations.load();
  for (int cycle = 0; cycle < 100; ++cycle) {
    packer.pack(current, out);
    sup.on_frame(hb, cycle);
    sup.on_frame(st, cycle);
    sup.on_frame(bad, cycle);
    sup.update(cycle);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace ema::drivers::can

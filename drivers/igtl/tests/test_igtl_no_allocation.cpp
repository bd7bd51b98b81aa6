// IgtlPositionSource::poll, the loop's side of the OpenIGTLink source, allocates nothing on the calling
// thread (the receiver thread, which decodes with the library, may; it is not the real-time thread):
// finite, non-finite and rejected messages alike.
#include "drivers/igtl/igtl_position_source.hpp"
#include "drivers/igtl/igtl_publisher.hpp"
#include "drivers/igtl/tests/igtl_test_support.hpp"
#include "tests/support/counting_new.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <thread>

namespace {

using namespace ema::drivers::igtl;

TEST(drivers_igtl_NoAllocation, PollingAllocatesNothingOnTheLoopsThread) {
  auto r = IgtlPositionSource::create(ema::drivers::igtl::testing::loopback_server(1));
  ASSERT_TRUE(r.source) << r.error;
  PublisherOptions p;
  p.port = r.source->port();
  std::string error;
  auto pub = IgtlPublisher::create(p, error);
  ASSERT_TRUE(pub) << error;
  for (int i = 0; i < 200 && !pub->connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(pub->connected());
  const std::string wrong = pack_message(MessageKind::kPosition, "Tracker", "", Eigen::Matrix4d::Identity(), 0);

  long allocated = 0;
  int handed_over = 0;
  for (int cycle = 1; cycle <= 100; ++cycle) {
    const double x = cycle % 10 == 0 ? std::numeric_limits<double>::quiet_NaN() : cycle;
    ASSERT_TRUE(pub->send(Eigen::Vector3d(x, 0, 0), 0));
    ASSERT_TRUE(pub->send_raw(wrong.data(), static_cast<int>(wrong.size())));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const long before = ema::testing::thread_allocations();
    const auto m = r.source->poll();
    allocated += ema::testing::thread_allocations() - before;
    handed_over += m ? 1 : 0;
  }
  EXPECT_EQ(allocated, 0);
  EXPECT_GT(handed_over, 0);  // the path under test ran
}

}  // namespace

// ReopeningJoystick over a FIFO in the file system: the device path is opened again after the writer
// (the "device") goes away and comes back, as a re-plugged joystick would; the loop's read() allocates
// nothing, also in the cycle that swaps the new device in.
#include "drivers/input/reopening_joystick.hpp"

#include "tests/support/counting_new.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <linux/input.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

namespace ema::drivers::input {
namespace {

namespace fs = std::filesystem;

class FakeClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const override { return 0; }
};

JoystickConfig fifo_stick(const std::string& path) {
  JoystickConfig c;
  c.device = path;
  for (int k = 0; k < 2; ++k) {  // a FIFO has no EVIOCGABS: configured calibration
    c.axes[static_cast<std::size_t>(k)].min = 0;
    c.axes[static_cast<std::size_t>(k)].max = 1023;
    c.axes[static_cast<std::size_t>(k)].center = 512;
  }
  c.reopen_period_ns = 10'000'000;
  return c;
}

void write_event(int fd, std::uint16_t type, std::uint16_t code, std::int32_t value) {
  input_event e{};
  e.type = type;
  e.code = code;
  e.value = value;
  ASSERT_EQ(::write(fd, &e, sizeof e), static_cast<ssize_t>(sizeof e));
}

void press_deadman(int fd, std::int32_t x_raw) {
  write_event(fd, EV_ABS, ABS_X, x_raw);
  write_event(fd, EV_KEY, BTN_TRIGGER, 1);
  write_event(fd, EV_SYN, SYN_REPORT, 0);
}

/// read() until pred holds; a liveness bound (the worker retries every 10 ms), not a timing claim.
template <class Pred>
hal::JoystickState read_until(ReopeningJoystick& js, Pred pred) {
  hal::JoystickState s = js.read();
  for (int i = 0; i < 2000 && !pred(s); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    s = js.read();
  }
  return s;
}

class FifoDevice : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (fs::temp_directory_path() / ("ema_reopen_" + std::to_string(::getpid()) + ".fifo")).string();
    fs::remove(path_);
    ASSERT_EQ(::mkfifo(path_.c_str(), 0600), 0);
  }
  void TearDown() override { fs::remove(path_); }
  /// A writer end that holds the FIFO open (O_RDWR never blocks and never reads EOF on its own).
  int plug() const { return ::open(path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC); }
  std::string path_;
};

TEST_F(FifoDevice, ALostDeviceIsOpenedAgainAndItsDeadmanArmsOnlyOnAPressAfterTheReopen) {
  FakeClock clock;
  int w = plug();
  ASSERT_GE(w, 0);
  const JoystickConfig cfg = fifo_stick(path_);
  ReopeningJoystick js(cfg, clock, cfg.reopen_period_ns);
  press_deadman(w, 1023);
  hal::JoystickState s = read_until(js, [](const hal::JoystickState& x) { return x.deadman; });
  ASSERT_TRUE(s.connected);
  EXPECT_TRUE(s.deadman);
  EXPECT_DOUBLE_EQ(s.deflection[0], 1.0);

  // Unplugged: the only writer closes; the reader sees end of stream and reads as lost, deadman released.
  ::close(w);
  s = read_until(js, [](const hal::JoystickState& x) { return !x.connected; });
  EXPECT_FALSE(s.connected);
  EXPECT_FALSE(s.deadman);
  EXPECT_EQ(js.device().disconnect_reason(), Disconnect::kEndOfFile);

  // Plugged again: the worker opens the path again and the loop swaps the new device in. The swapping
  // read() allocates nothing on the loop's thread (the worker, which does allocate, built the device and
  // frees the lost one).
  w = plug();
  ASSERT_GE(w, 0);
  const std::uint64_t before = js.reopens();
  long allocations_in_read = 0;
  for (int i = 0; i < 2000 && js.reopens() == before; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const long a = ema::testing::thread_allocations();
    s = js.read();
    allocations_in_read += ema::testing::thread_allocations() - a;
  }
  ASSERT_GT(js.reopens(), before);
  EXPECT_EQ(allocations_in_read, 0);
  // The worker may have counted attempts that found no writer yet; the device in use is the new one.
  s = js.read();
  EXPECT_TRUE(s.connected);
  EXPECT_FALSE(s.deadman);  // nothing pressed on the new device yet
  press_deadman(w, 0);
  s = read_until(js, [](const hal::JoystickState& x) { return x.deadman; });
  EXPECT_TRUE(s.connected);
  EXPECT_TRUE(s.deadman);
  EXPECT_DOUBLE_EQ(s.deflection[0], -1.0);
  ::close(w);
}

TEST_F(FifoDevice, AMissingDeviceAtStartUpIsAnErrorNamingIt) {
  FakeClock clock;
  fs::remove(path_);
  JoystickConfig cfg = fifo_stick(path_);
  try {
    ReopeningJoystick js(cfg, clock, cfg.reopen_period_ns);
    FAIL() << "opened a missing device";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path_), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ema::drivers::input

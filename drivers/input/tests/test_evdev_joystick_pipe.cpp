// The driver reading recorded event streams through a pipe: the same read(), framing and decoding the
// device path runs, without uinput.
#include "drivers/input/evdev_joystick.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ema::drivers::input {
namespace {

class FakeClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const override { return t; }
  std::int64_t t = 0;
};

/// Events of an evemu-record file ("E: <sec>.<usec> <type hex> <code hex> <value>" lines).
std::vector<input_event> load_evemu(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::vector<input_event> out;
  std::string line;
  while (std::getline(in, line)) {
    long sec = 0;
    long usec = 0;
    unsigned type = 0;
    unsigned code = 0;
    int value = 0;
    if (std::sscanf(line.c_str(), "E: %ld.%ld %x %x %d", &sec, &usec, &type, &code, &value) != 5) continue;
    input_event e{};
    e.input_event_sec = sec;
    e.input_event_usec = usec;
    e.type = static_cast<std::uint16_t>(type);
    e.code = static_cast<std::uint16_t>(code);
    e.value = value;
    out.push_back(e);
  }
  return out;
}

/// The bench stick of data/stick_session.evemu: 0..1023 centred at 512 (configured: a pipe has no
/// EVIOCGABS), dead zone 0.05, Y inverted so that pushing forward (raw minimum) reads +1.
JoystickConfig bench_stick() {
  JoystickConfig c;
  c.device = "/test/stick_session";
  for (int k = 0; k < 2; ++k) {
    c.axes[static_cast<std::size_t>(k)].min = 0;
    c.axes[static_cast<std::size_t>(k)].max = 1023;
    c.axes[static_cast<std::size_t>(k)].center = 512;
    c.axes[static_cast<std::size_t>(k)].dead_zone = 0.05;
  }
  c.axes[1].invert = true;
  return c;
}

struct Pipe {
  Pipe() {
    if (::pipe(fd) != 0) throw std::runtime_error("pipe");
  }
  ~Pipe() { close_writer(); }
  void write_bytes(const void* p, std::size_t n) const {
    ASSERT_EQ(::write(fd[1], p, n), static_cast<ssize_t>(n));
  }
  void write_events(const std::vector<input_event>& e, std::size_t from, std::size_t to) const {
    write_bytes(e.data() + from, (to - from) * sizeof(input_event));
  }
  void close_writer() {
    if (fd[1] >= 0) ::close(fd[1]);
    fd[1] = -1;
  }
  int fd[2] = {-1, -1};
};

input_event ev(std::uint16_t type, std::uint16_t code, std::int32_t value) {
  input_event e{};
  e.type = type;
  e.code = code;
  e.value = value;
  return e;
}

TEST(input_EvdevJoystickPipe, ReplaysARecordedSessionFrameByFrame) {
  const std::vector<input_event> rec = load_evemu(EMA_INPUT_TEST_DATA "/stick_session.evemu");
  ASSERT_EQ(rec.size(), 15u);  // 3 + 2 + 4 + 3 + 3 events in the five frames
  Pipe p;
  FakeClock clock;
  EvdevJoystick js(p.fd[0], bench_stick(), clock);
  EXPECT_FALSE(js.is_evdev());

  // Expected per frame, with center 512 and dead zone 0.05 (x -> (|x| - 0.05) / 0.95):
  //  1 at rest: 0, 0, deadman up;      2 deadman down;
  //  3 X 1023 -> +1, Y 0 -> -1 inverted -> +1;
  //  4 X 768 -> 256/511 = 0.50098 -> (0.50098 - 0.05) / 0.95 = 0.47472; auto-repeat keeps the deadman;
  //  5 deadman up, reset down.
  struct Expect {
    double x, y;
    bool deadman, reset;
  };
  const Expect want[] = {{0, 0, false, false},
                         {0, 0, true, false},
                         {1, 1, true, false},
                         {(256.0 / 511.0 - 0.05) / 0.95, 1, true, false},
                         {(256.0 / 511.0 - 0.05) / 0.95, 1, false, true}};
  std::size_t from = 0;
  std::size_t frame = 0;
  for (std::size_t i = 0; i < rec.size(); ++i) {
    if (!(rec[i].type == EV_SYN && rec[i].code == SYN_REPORT)) continue;
    p.write_events(rec, from, i + 1);
    from = i + 1;
    clock.t += 100'000'000;
    const hal::JoystickState s = js.read();
    const Expect& w = want[frame];
    EXPECT_TRUE(s.connected) << "frame " << frame;
    EXPECT_NEAR(s.deflection[0], w.x, 1e-12) << "frame " << frame;
    EXPECT_NEAR(s.deflection[1], w.y, 1e-12) << "frame " << frame;
    EXPECT_DOUBLE_EQ(s.deflection[2], 0.0);
    EXPECT_EQ(s.deadman, w.deadman) << "frame " << frame;
    EXPECT_EQ(s.reset, w.reset) << "frame " << frame;
    EXPECT_EQ(s.timestamp_ns, clock.t) << "frame " << frame;  // confirmed live at this read (loop clock)
    ++frame;
  }
  EXPECT_EQ(frame, 5u);
  EXPECT_EQ(js.counters().events, 15u);
  EXPECT_EQ(js.counters().frames, 5u);
}

TEST(input_EvdevJoystickPipe, AnEventSplitAcrossWritesIsHeldUntilComplete) {
  Pipe p;
  FakeClock clock;
  EvdevJoystick js(p.fd[0], bench_stick(), clock);
  const input_event frame[2] = {ev(EV_KEY, BTN_TRIGGER, 1), ev(EV_SYN, SYN_REPORT, 0)};
  const auto* b = reinterpret_cast<const unsigned char*>(frame);
  p.write_bytes(b, 10);
  EXPECT_FALSE(js.read().deadman);
  p.write_bytes(b + 10, sizeof frame - 10);
  EXPECT_TRUE(js.read().deadman);
}

TEST(input_EvdevJoystickPipe, APipesDeadmanCountsOnlyFromAPress) {
  // A pipe has no EVIOCGKEY: a stick already held when it is opened shows only autorepeats (value 2).
  // They arm nothing; a release and a fresh press (value 1) do.
  Pipe p;
  FakeClock clock;
  EvdevJoystick js(p.fd[0], bench_stick(), clock);
  const input_event repeat[2] = {ev(EV_KEY, BTN_TRIGGER, 2), ev(EV_SYN, SYN_REPORT, 0)};
  p.write_bytes(repeat, sizeof repeat);
  EXPECT_FALSE(js.read().deadman);
  const input_event release_press[4] = {ev(EV_KEY, BTN_TRIGGER, 0), ev(EV_SYN, SYN_REPORT, 0),
                                        ev(EV_KEY, BTN_TRIGGER, 1), ev(EV_SYN, SYN_REPORT, 0)};
  p.write_bytes(release_press, sizeof release_press);
  EXPECT_TRUE(js.read().deadman);
}

TEST(input_EvdevJoystickPipe, NothingToReadLeavesTheStateAndDoesNotBlock) {
  Pipe p;
  FakeClock clock;
  EvdevJoystick js(p.fd[0], bench_stick(), clock);
  const input_event frame[2] = {ev(EV_KEY, BTN_TRIGGER, 1), ev(EV_SYN, SYN_REPORT, 0)};
  p.write_bytes(frame, sizeof frame);
  EXPECT_TRUE(js.read().deadman);
  // An empty pipe with a live writer: read() returns at once (EAGAIN) and the state stands.
  for (int i = 0; i < 3; ++i) {
    const hal::JoystickState s = js.read();
    EXPECT_TRUE(s.connected);
    EXPECT_TRUE(s.deadman);
  }
}

TEST(input_EvdevJoystickPipe, TheEndOfTheStreamReadsAsDisconnectedWithTheDeadmanReleased) {
  Pipe p;
  FakeClock clock;
  EvdevJoystick js(p.fd[0], bench_stick(), clock);
  const input_event frame[3] = {ev(EV_KEY, BTN_TRIGGER, 1), ev(EV_ABS, ABS_X, 1023), ev(EV_SYN, SYN_REPORT, 0)};
  p.write_bytes(frame, sizeof frame);
  ASSERT_TRUE(js.read().deadman);
  p.close_writer();
  const hal::JoystickState s = js.read();
  EXPECT_FALSE(s.connected);
  EXPECT_FALSE(s.deadman);
  EXPECT_DOUBLE_EQ(s.deflection[0], 0.0);
  EXPECT_EQ(js.disconnect_reason(), Disconnect::kEndOfFile);
  EXPECT_FALSE(js.read().connected);  // latched
}

TEST(input_EvdevJoystickPipe, SilenceBeyondTheTimeoutReadsAsDisconnectedUntilEventsReturn) {
  Pipe p;
  FakeClock clock;
  JoystickConfig c = bench_stick();
  c.silence_timeout_ns = 100'000'000;
  EvdevJoystick js(p.fd[0], c, clock);
  const input_event frame[2] = {ev(EV_KEY, BTN_TRIGGER, 1), ev(EV_SYN, SYN_REPORT, 0)};
  p.write_bytes(frame, sizeof frame);
  EXPECT_TRUE(js.read().deadman);
  clock.t += 100'000'000;  // exactly the timeout: still connected
  EXPECT_TRUE(js.read().connected);
  clock.t += 1;
  hal::JoystickState s = js.read();
  EXPECT_FALSE(s.connected);
  EXPECT_FALSE(s.deadman);
  EXPECT_EQ(js.disconnect_reason(), Disconnect::kSilence);
  p.write_bytes(frame, sizeof frame);
  s = js.read();
  EXPECT_TRUE(s.connected);
  EXPECT_TRUE(s.deadman);
}

TEST(input_EvdevJoystickPipe, ADroppedBufferReleasesTheDeadmanUntilItIsPressedAgain) {
  Pipe p;
  FakeClock clock;
  EvdevJoystick js(p.fd[0], bench_stick(), clock);
  const std::vector<input_event> s = {ev(EV_KEY, BTN_TRIGGER, 1), ev(EV_SYN, SYN_REPORT, 0),
                                      ev(EV_SYN, SYN_DROPPED, 0), ev(EV_KEY, BTN_TRIGGER, 1),
                                      ev(EV_SYN, SYN_REPORT, 0),  ev(EV_ABS, ABS_X, 1023),
                                      ev(EV_SYN, SYN_REPORT, 0)};
  p.write_events(s, 0, 2);
  ASSERT_TRUE(js.read().deadman);
  p.write_events(s, 2, s.size());
  const hal::JoystickState st = js.read();
  EXPECT_TRUE(st.connected);
  EXPECT_FALSE(st.deadman);  // the press inside the dropped frame does not count
  EXPECT_DOUBLE_EQ(st.deflection[0], 1.0);
  EXPECT_EQ(js.counters().drops, 1u);
}

TEST(input_EvdevJoystickPipe, AnAxisWithoutAnyCalibrationIsRefusedNamingTheField) {
  Pipe p;
  FakeClock clock;
  JoystickConfig c = bench_stick();
  c.axes[1].min.reset();
  c.axes[1].max.reset();
  try {
    EvdevJoystick js(p.fd[0], c, clock);
    FAIL() << "accepted an axis with no calibration";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("joystick.axes[1].min/max"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/test/stick_session"), std::string::npos) << e.what();
  }
}

TEST(input_EvdevJoystick, AReadErrorReadsAsDisconnected) {
  // Without uinput there is no way to unplug a device here; a directory descriptor gives read() an error
  // (EISDIR) through the same path ENODEV takes.
  FakeClock clock;
  const int fd = ::open("/", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  EvdevJoystick js(fd, bench_stick(), clock);
  const hal::JoystickState s = js.read();
  EXPECT_FALSE(s.connected);
  EXPECT_FALSE(s.deadman);
  EXPECT_EQ(js.disconnect_reason(), Disconnect::kReadError);
  EXPECT_STREQ(to_string(js.disconnect_reason()), "read error");
}

TEST(input_EvdevJoystick, AMissingDeviceIsRefusedNamingIt) {
  FakeClock clock;
  JoystickConfig c = bench_stick();
  c.device = "/nonexistent/input/event99";
  try {
    EvdevJoystick js(c, clock);
    FAIL() << "opened a missing device";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/input/event99"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ema::drivers::input

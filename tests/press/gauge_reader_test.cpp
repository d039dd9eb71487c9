// The gauge reader on a real pseudo-terminal: every line is stamped on the
// caller's clock when it is read at the port, by the reader's own thread, not
// when the control loop gets round to asking (a test clock makes it exact);
// lines that arrive together are spread over the time since the last read.
#include "anamorph/press/gauge_reader.h"

#include <fcntl.h>
#include <pty.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

namespace anamorph::press {
namespace {

struct Pty {
  int master = -1, slave = -1;
  std::string name;
  Pty() {
    char buf[128] = {0};
    if (openpty(&master, &slave, buf, nullptr, nullptr) != 0) return;
    name = buf;
    termios t{};
    tcgetattr(slave, &t);
    cfmakeraw(&t);
    tcsetattr(slave, TCSANOW, &t);
  }
  ~Pty() { Close(); }
  void Close() {
    for (int* fd : {&master, &slave}) {
      if (*fd >= 0) ::close(*fd);
      *fd = -1;
    }
  }
  // Bytes sent that nobody has read at the port yet.
  int Unread() const {
    int n = -1;
    ioctl(slave, FIONREAD, &n);
    return n;
  }
  void Send(const std::string& text) const { ASSERT_EQ(::write(master, text.data(), text.size()), static_cast<ssize_t>(text.size())); }
};

// Waits for an event (not a duration): true once `done` holds, false after 10 s.
template <class F>
bool WaitFor(F done) {
  for (int i = 0; i < 2000; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

TEST(GaugeReader, StampsEachLineWhenItIsReadAtThePort) {
  Pty pty;
  ASSERT_FALSE(pty.name.empty());
  std::atomic<double> clock{1.0};
  GaugeOptions go;
  go.device = pty.name;
  GaugeReader reader(go, [&] { return clock.load(); });
  ASSERT_TRUE(reader.Open().ok());
  pty.Send("H+0010.500 mm\r\n");
  ASSERT_TRUE(WaitFor([&] { return reader.lines_ok() == 1; }));
  clock = 2.0;
  pty.Send("H+0011.250 mm\r\nnot a number\r\n");
  ASSERT_TRUE(WaitFor([&] { return reader.lines_ok() == 2 && reader.lines_bad() == 1; }));
  // The loop asks much later: the samples keep the times they were read at.
  clock = 5.0;
  ASSERT_TRUE(reader.Poll(5.0).ok());
  const std::vector<GaugeSample> samples = reader.TakeSamples();
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[0].height_mm, 10.5);
  EXPECT_EQ(samples[0].t_s, 1.0);
  EXPECT_EQ(samples[1].height_mm, 11.25);
  EXPECT_EQ(samples[1].t_s, 2.0);
  EXPECT_EQ(samples[1].sequence, samples[0].sequence + 1);
  // Each was sent after the port's previous read (the reader's start, then 1.0).
  EXPECT_EQ(samples[0].t_earliest_s, 1.0);
  EXPECT_EQ(samples[1].t_earliest_s, 1.0);
  ASSERT_TRUE(reader.latest().has_value());
  EXPECT_EQ(reader.latest()->t_s, 2.0);
  EXPECT_TRUE(reader.TakeSamples().empty());  // each sample is taken once
  // A line split across two reads is stamped when its end arrives.
  pty.Send("H+0012.");
  ASSERT_TRUE(WaitFor([&] { return pty.Unread() == 0; }));  // the reader has taken the first part
  EXPECT_EQ(reader.lines_ok(), 2);                          // and it is no line yet
  clock = 6.0;
  pty.Send("000 mm\n");
  ASSERT_TRUE(WaitFor([&] { return reader.lines_ok() == 3; }));
  const std::vector<GaugeSample> split = reader.TakeSamples();
  ASSERT_EQ(split.size(), 1u);
  EXPECT_EQ(split[0].height_mm, 12.0);
  EXPECT_EQ(split[0].t_s, 6.0);
  EXPECT_EQ(split[0].t_earliest_s, 2.0);  // its first part came in the read at 5.0, so after 2.0
  // Lines that arrive together (a late port or machine) were sent since the
  // previous read at 6.0: spread evenly over that time, the last one now.
  clock = 7.0;
  pty.Send("H+0013.000 mm\r\nH+0013.500 mm\r\nH+0014.000 mm\r\nH+0014.500 mm\r\n");
  ASSERT_TRUE(WaitFor([&] { return reader.lines_ok() == 7; }));
  const std::vector<GaugeSample> burst = reader.TakeSamples();
  ASSERT_EQ(burst.size(), 4u);
  for (size_t i = 0; i < burst.size(); ++i) {
    EXPECT_EQ(burst[i].height_mm, 13.0 + 0.5 * i);
    EXPECT_DOUBLE_EQ(burst[i].t_s, 6.25 + 0.25 * i);
    EXPECT_EQ(burst[i].t_earliest_s, 6.0);  // any of them can have been sent right after 6.0
  }
  reader.Close();
}

TEST(GaugeReader, UnpluggingIsAStatusNotACrash) {
  Pty pty;
  ASSERT_FALSE(pty.name.empty());
  GaugeOptions go;
  go.device = pty.name;
  GaugeReader reader(go);
  ASSERT_TRUE(reader.Open().ok());
  pty.Send("H+0001.000 mm\n");
  ASSERT_TRUE(WaitFor([&] { return reader.lines_ok() == 1; }));
  pty.Close();  // the cable pulled: the port hangs up
  IoStatus st;
  ASSERT_TRUE(WaitFor([&] {
    st = reader.Poll(0.0);
    return !st.ok();
  }));
  EXPECT_EQ(st.error, IoError::kUnplugged);
  EXPECT_NE(st.message.find("unplugged"), std::string::npos) << st.message;
  EXPECT_EQ(reader.latest()->height_mm, 1.0);  // what was read before is kept
  reader.Close();  // must not throw or terminate (libserial pitfall)
  EXPECT_FALSE(reader.Poll(0.0).ok());
}

TEST(GaugeReader, PollModeSendsTheQueryAgainOnlyAfterAReply) {
  Pty pty;
  ASSERT_FALSE(pty.name.empty());
  fcntl(pty.master, F_SETFL, fcntl(pty.master, F_GETFL) | O_NONBLOCK);
  GaugeOptions go;
  go.device = pty.name;
  go.mode = "poll";
  go.query = "M1?\r\n";
  GaugeReader reader(go);
  ASSERT_TRUE(reader.Open().ok());
  auto queries = [&] {
    std::string got;
    char buf[256];
    for (ssize_t n; (n = ::read(pty.master, buf, sizeof(buf))) > 0;) got.append(buf, static_cast<size_t>(n));
    size_t count = 0;
    for (size_t pos = 0; (pos = got.find("M1?", pos)) != std::string::npos; ++pos) ++count;
    return count;
  };
  ASSERT_TRUE(reader.Poll(0.00).ok());
  ASSERT_TRUE(reader.Poll(0.02).ok());  // no reply yet, not timed out: no second query
  size_t sent = 0;
  ASSERT_TRUE(WaitFor([&] { return (sent += queries()) >= 1; }));
  EXPECT_EQ(sent, 1u);
  pty.Send("H+0002.000 mm\r\n");
  ASSERT_TRUE(WaitFor([&] { return reader.lines_ok() == 1; }));
  ASSERT_TRUE(reader.Poll(0.04).ok());  // replied: the next query goes out
  ASSERT_TRUE(WaitFor([&] { return (sent += queries()) >= 2; }));
  ASSERT_TRUE(reader.Poll(0.30).ok());  // no reply for 0.26 s (> 0.2 s): asked again
  ASSERT_TRUE(WaitFor([&] { return (sent += queries()) >= 3; }));
  EXPECT_EQ(sent, 3u);
  reader.Close();
}

}  // namespace
}  // namespace anamorph::press

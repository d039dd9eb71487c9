// The simulator is a real Modbus peer: a plain libmodbus client (no anamorph
// code) talks to it over TCP and RTU, and its gauge is a real pty.
#include "anamorph/press/simulator.h"

#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include <chrono>
#include <thread>

#include "anamorph/mesh/error.h"
#include "anamorph/press/gauge_reader.h"
#include "anamorph/press/modbus_client.h"
#include "anamorph/press/plc_io.h"
#include "sim_fixture.h"

namespace anamorph::press {
namespace {

void SleepMs(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

TEST(Simulator, PlainLibmodbusClientUsesTheDocumentedDefaultMap) {
  SimulatorOptions so;
  so.gauge_pty = false;
  so.pressure_noise_bar = 0.0;
  PressSimulator sim(so);
  sim.Start();
  const ModbusEndpoint e = ParseModbusUrl(sim.tcp_url());
  EXPECT_GT(e.port, 0);
  modbus_t* ctx = modbus_new_tcp("127.0.0.1", e.port);
  ASSERT_NE(ctx, nullptr);
  modbus_set_slave(ctx, 1);
  ASSERT_EQ(modbus_connect(ctx), 0);
  // Holding 0-1: pump command, f32 ABCD (big-endian words); holding 2: watchdog.
  const auto w = EncodeFloat(30.0f, WordOrder::kABCD);
  const uint16_t regs[3] = {w[0], w[1], 7};
  ASSERT_EQ(modbus_write_registers(ctx, 0, 3, regs), 3);
  ASSERT_EQ(modbus_write_bit(ctx, 1, 1), 1);  // inlet open
  for (uint16_t wd = 8; wd < 18; ++wd) {       // keep the watchdog alive while the pump spins up
    SleepMs(30);
    ASSERT_EQ(modbus_write_register(ctx, 2, wd), 1);
  }
  uint16_t in[10];  // the PLC echoes the watchdog as it is written
  ASSERT_EQ(modbus_read_input_registers(ctx, 0, 10, in), 10);
  const float pump_feedback = DecodeFloat(in + 2, WordOrder::kABCD);
  const float volume = DecodeFloat(in + 4, WordOrder::kABCD);
  EXPECT_NEAR(pump_feedback, 30.0f, 1.0f);   // the pump followed the command
  EXPECT_GT(volume, 0.05f);                  // and delivered water
  EXPECT_EQ(in[7], 17);                      // watchdog echo
  EXPECT_EQ(in[6], 0);                       // fault word
  uint8_t vent_feedback = 9;
  ASSERT_EQ(modbus_read_input_bits(ctx, 0, 1, &vent_feedback), 1);
  EXPECT_EQ(vent_feedback, 0);
  // Stop refreshing the watchdog: the PLC vents by itself and flags it.
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(modbus_read_input_registers(ctx, 6, 1, in), 1);
    if (in[0] & 1) break;
    SleepMs(20);
  }
  EXPECT_EQ(in[0] & 1, 1);
  SleepMs(20);
  ASSERT_EQ(modbus_read_input_bits(ctx, 0, 1, &vent_feedback), 1);
  EXPECT_EQ(vent_feedback, 1);
  SleepMs(300);  // the pump runs down (60 ms time constant)
  const auto snap = sim.Snapshot();
  EXPECT_TRUE(snap.watchdog_tripped);
  EXPECT_TRUE(snap.vent_open);
  EXPECT_NEAR(snap.physics.pump_flow_l_min, 0.0, 1.0);
  modbus_close(ctx);
  modbus_free(ctx);
  sim.Stop();
}

TEST(Simulator, ServesRtuOnAPtyAndExceptionFault) {
  SimulatorOptions so;
  so.tcp_url = "";
  so.rtu_pty = true;
  so.gauge_pty = false;
  PressSimulator sim(so);
  sim.Start();
  ASSERT_FALSE(sim.rtu_device().empty());
  ModbusOptions mo;
  mo.url = "rtu:" + sim.rtu_device() + "?baud=115200";
  mo.timeout_ms = 200;
  mo.retries = 0;
  ModbusClient client(mo);
  ASSERT_TRUE(client.Connect().ok());
  PlcIo io(so.map, client);
  ASSERT_TRUE(io.Write({{"pump_command", 12.5}, {"watchdog", 3}, {"vent_valve", 1}}).ok());
  SleepMs(100);
  std::map<std::string, double> v;
  ASSERT_TRUE(io.Read({"pressure", "pump_feedback", "watchdog_echo", "vent_valve_feedback", "fault_word"}, v).ok());
  EXPECT_EQ(v["watchdog_echo"], 3.0);
  EXPECT_EQ(v["vent_valve_feedback"], 1.0);
  EXPECT_NEAR(v["pressure"], 0.0, 0.05);
  EXPECT_EQ(sim.Snapshot().pump_command_l_min, 12.5);
  sim.Inject("exception_replies");
  const IoStatus st = io.Read({"pressure"}, v);
  EXPECT_EQ(st.error, IoError::kException) << st.message;
  client.Close();
  sim.Stop();
}

TEST(Simulator, ServerGoneAndSlowRepliesGiveBoundedErrors) {
  SimulatorOptions so;
  so.gauge_pty = false;
  so.slow_reply_ms = 300;
  PressSimulator sim(so);
  sim.Start();
  ModbusOptions mo;
  mo.url = sim.tcp_url();
  mo.timeout_ms = 50;
  mo.retries = 2;
  ModbusClient client(mo);
  ASSERT_TRUE(client.Connect().ok());
  PlcIo io(so.map, client);
  std::map<std::string, double> v;
  ASSERT_TRUE(io.Read({"pressure"}, v).ok());
  sim.Inject("slow_replies");
  const long before = client.transactions();
  EXPECT_EQ(io.Read({"pressure"}, v).error, IoError::kTimeout);
  EXPECT_LE(client.transactions() - before, 3);  // 1 + 2 retries, no more
  sim.Stop();
  // Server gone entirely.
  const IoStatus gone = io.Read({"pressure"}, v);
  EXPECT_FALSE(gone.ok());
}

TEST(Simulator, GaugeStreamsPollsAndUnplugs) {
  SimulatorOptions so;
  so.tcp_url = "";
  so.gauge_noise_mm = 0.0;
  PressSimulator sim(so);
  sim.Start();
  GaugeOptions go;
  go.device = sim.gauge_device();
  GaugeReader reader(go);
  ASSERT_TRUE(reader.Open().ok());
  for (int i = 0; i < 50 && reader.lines_ok() < 5; ++i) {
    SleepMs(10);
    ASSERT_TRUE(reader.Poll(i * 0.01).ok());
  }
  EXPECT_GE(reader.lines_ok(), 5);
  ASSERT_TRUE(reader.latest().has_value());
  EXPECT_NEAR(reader.latest()->height_mm, 0.0, 1e-9);
  sim.Inject("gauge_unplugged");
  IoStatus st;
  for (int i = 0; i < 100 && st.ok(); ++i) {
    SleepMs(10);
    st = reader.Poll(1.0 + i * 0.01);
  }
  EXPECT_EQ(st.error, IoError::kUnplugged) << st.message;
  reader.Close();  // must not throw or terminate (libserial pitfall)
  sim.Stop();
}

TEST(Simulator, GaugePollMode) {
  SimulatorOptions so;
  so.tcp_url = "";
  so.gauge_mode = "poll";
  PressSimulator sim(so);
  sim.Start();
  GaugeOptions go;
  go.device = sim.gauge_device();
  go.mode = "poll";
  go.query = "M1?\r\n";
  GaugeReader reader(go);
  ASSERT_TRUE(reader.Open().ok());
  for (int i = 0; i < 100 && reader.lines_ok() < 3; ++i) {
    ASSERT_TRUE(reader.Poll(i * 0.02).ok());
    SleepMs(20);
  }
  EXPECT_GE(reader.lines_ok(), 3);
  sim.Stop();
}

TEST(GaugeLine, RegexAndScale) {
  const std::regex keyence(R"(^M0,([-+0-9.]+))");
  EXPECT_NEAR(*ParseGaugeLine("M0,+0012.345", keyence, 1.0, 0.0), 12.345, 1e-12);
  EXPECT_NEAR(*ParseGaugeLine("M0,-0000.500", keyence, 2.0, 1.0), 0.0, 1e-12);
  EXPECT_FALSE(ParseGaugeLine("ER,01", keyence, 1.0, 0.0).has_value());
  const std::regex any(GaugeOptions{}.regex);
  EXPECT_NEAR(*ParseGaugeLine("H+0120.123 mm", any, 1.0, 0.0), 120.123, 1e-12);
  GaugeOptions bad;
  bad.regex = "no capture";
  EXPECT_THROW(GaugeReader{bad}, Error);
}

TEST(FaultSpec, ParsesTriggersAndRejectsUnknown) {
  const FaultSpec a = ParseFaultSpec("burst@h=60");
  EXPECT_EQ(a.kind, "burst");
  EXPECT_EQ(a.at_height_mm, 60.0);
  EXPECT_EQ(ParseFaultSpec("leak@t=2.5").at_time_s, 2.5);
  EXPECT_LT(ParseFaultSpec("stuck_pump").at_time_s, 0.0);
  EXPECT_THROW(ParseFaultSpec("flood"), Error);
  EXPECT_THROW(ParseFaultSpec("leak@x=3"), Error);
  const auto list = ParseFaultFile("# faults\nleak@t=1\n\nburst@h=50  # late\n", "faults.txt");
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1].kind, "burst");
  EXPECT_THROW(ParseFaultFile("leak\nnope\n", "faults.txt"), Error);
}

}  // namespace
}  // namespace anamorph::press

namespace anamorph::press {
namespace {

TEST(Simulator, TimeScaleRunsThePhysicsFaster) {
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
  struct Run {
    double t_first_s;                 // plant time just after the first command was answered
    SimulatorSnapshot at_last_write;  // taken right after the last write was answered
    double wall_min_s, wall_max_s;    // bounds on the wall time the simulator had run by then
  };
  auto pumped_after = [&](double time_scale) {
    SimulatorOptions so;
    so.gauge_pty = false;
    so.time_scale = time_scale;
    so.watchdog_timeout_ms = 5000.0;  // a stalled test thread must not stop the pump
    PressSimulator sim(so);
    const Clock::time_point before_start = Clock::now();
    sim.Start();
    const Clock::time_point after_start = Clock::now();
    ModbusOptions mo;
    mo.url = sim.tcp_url();
    ModbusClient client(mo);
    PlcIo io(so.map, client);
    Clock::time_point before_last;
    double t_first = 0.0;
    for (int i = 1; i <= 25; ++i) {  // 0.5 s at 50 Hz, watchdog kept alive
      before_last = Clock::now();
      EXPECT_TRUE(io.Write({{"pump_command", 60.0}, {"watchdog", i}, {"inlet_valve", 1.0}}).ok());
      if (i == 1) t_first = sim.Snapshot().physics.t_s;
      if (i < 25) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    Run r{t_first, sim.Snapshot(), 0.0, 0.0};
    const Clock::time_point after_snapshot = Clock::now();
    r.wall_min_s = seconds(before_last - after_start);
    r.wall_max_s = seconds(after_snapshot - before_start);
    sim.Stop();
    return r;
  };
  // The plant runs on the wall clock, time_scale x as fast, however the
  // simulator's threads are scheduled: every request advances it to the
  // moment it is served (to within one physics step of 2 ms).
  const SimulatorOptions defaults;
  const double step = 1.0 / defaults.physics_rate_hz;
  for (double scale : {1.0, 4.0}) {
    SCOPED_TRACE(scale);
    const Run r = pumped_after(scale);
    EXPECT_GE(r.at_last_write.physics.t_s, scale * (r.wall_min_s - step) - 1e-9);
    EXPECT_LE(r.at_last_write.physics.t_s, scale * r.wall_max_s + 1e-9);
    EXPECT_NEAR(r.at_last_write.physics.t_s, r.at_last_write.physics_steps * scale * step, 1e-9);
    // The pump (60 L/min = 1 L/s, 60 ms lag) ran in plant time from the first command on.
    const double t_end = r.at_last_write.physics.t_s, lag = defaults.physics.pump_time_constant_s;
    EXPECT_LE(r.at_last_write.physics.pumped_l, t_end);
    EXPECT_GE(r.at_last_write.physics.pumped_l, t_end - r.t_first_s - lag);
  }
}

}  // namespace
}  // namespace anamorph::press

#include "anamorph/press/simulator.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <pty.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "anamorph/mesh/error.h"

namespace anamorph::press {

const std::vector<std::string>& FaultKinds() {
  static const std::vector<std::string> kinds = {"gauge_stall", "gauge_unplugged", "server_gone", "slow_replies",
                                                 "exception_replies", "leak", "burst", "stuck_pump",
                                                 "broken_pressure_wire", "watchdog_ignored", "gauge_stuck",
                                                 "modbus_frozen"};
  return kinds;
}

FaultSpec ParseFaultSpec(const std::string& text) {
  FaultSpec f;
  const auto at = text.find('@');
  f.kind = text.substr(0, at);
  if (std::find(FaultKinds().begin(), FaultKinds().end(), f.kind) == FaultKinds().end()) {
    std::string all;
    for (const auto& k : FaultKinds()) all += (all.empty() ? "" : ", ") + k;
    throw Error("fault \"" + text + "\": unknown kind \"" + f.kind + "\" (known: " + all + ")");
  }
  if (at == std::string::npos) return f;
  const std::string cond = text.substr(at + 1);
  try {
    size_t used = 0;
    if (cond.rfind("t=", 0) == 0) {
      f.at_time_s = std::stod(cond.substr(2), &used);
      if (used + 2 != cond.size() || f.at_time_s < 0) throw std::invalid_argument("");
    } else if (cond.rfind("h=", 0) == 0) {
      f.at_height_mm = std::stod(cond.substr(2), &used);
      if (used + 2 != cond.size() || f.at_height_mm < 0) throw std::invalid_argument("");
    } else {
      throw std::invalid_argument("");
    }
  } catch (const std::exception&) {
    throw Error("fault \"" + text + "\": the trigger must be @t=SECONDS or @h=MILLIMETRES (>= 0)");
  }
  return f;
}

std::vector<FaultSpec> ParseFaultFile(const std::string& text, const std::string& where) {
  std::vector<FaultSpec> out;
  std::stringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    line.erase(0, line.find_first_not_of(" \t\r"));
    line.erase(line.find_last_not_of(" \t\r") + 1);
    if (line.empty()) continue;
    try {
      out.push_back(ParseFaultSpec(line));
    } catch (const Error& e) {
      throw Error(where + ":" + std::to_string(n) + ": " + e.what());
    }
  }
  return out;
}

void SimulatorOptions::Check() const {
  physics.Check();
  map.Check();
  auto rule = [](bool ok, const std::string& what) {
    if (!ok) throw Error("simulator: " + what);
  };
  if (!tcp_url.empty()) {
    const ModbusEndpoint e = ParseModbusUrl(tcp_url);
    rule(e.kind == ModbusEndpoint::Kind::kTcp, "--modbus must be tcp://HOST:PORT (RTU is served with --rtu pty)");
  }
  rule(time_scale > 0.0 && time_scale <= 100.0, "time_scale = " + std::to_string(time_scale) + ": must be in (0, 100]");
  rule(gauge_rate_hz > 0.0 && gauge_rate_hz <= 2000.0, "gauge_rate_hz = " + std::to_string(gauge_rate_hz) + ": must be in (0, 2000]");
  rule(physics_rate_hz >= 50.0 && physics_rate_hz <= 5000.0, "physics_rate_hz must be in [50, 5000]");
  rule(gauge_noise_mm >= 0.0 && pressure_noise_bar >= 0.0, "noise must be >= 0");
  rule(watchdog_timeout_ms > 0.0, "watchdog_timeout_ms must be > 0");
  rule(gauge_mode == "stream" || gauge_mode == "poll", "gauge mode must be stream or poll");
}

struct PressSimulator::Impl {
  explicit Impl(const SimulatorOptions& o) : options(o), physics(o.physics), rng(o.seed) {}

  SimulatorOptions options;
  mutable std::mutex mutex;  // guards everything below except the atomics
  PressPhysics physics;
  std::mt19937 rng;
  modbus_mapping_t* mapping = nullptr;
  std::vector<bool> fired;
  std::set<std::string> active;
  std::vector<std::string> triggered;
  bool vent_open = false, inlet_open = false, watchdog_tripped = false, watchdog_armed = false;
  double pump_command = 0.0;
  double max_pressure = 0.0;
  long physics_steps = 0;
  double stepped_wall = 0.0;  // wall time the plant has been integrated to
  std::normal_distribution<double> noise{0.0, 1.0};
  int last_watchdog = -1;
  double last_watchdog_wall = 0.0;
  std::atomic<long> requests{0};

  bool running = false;  // the register mapping exists and the plant runs
  std::atomic<bool> stop{false};
  std::atomic<bool> server_gone{false}, frozen{false}, slow{false}, exceptions{false}, gauge_stalled{false}, gauge_unplugged{false};
  std::thread physics_thread, tcp_thread, rtu_thread, gauge_thread;
  modbus_t* tcp_ctx = nullptr;
  modbus_t* rtu_ctx = nullptr;
  int listen_fd = -1;
  int port = 0;
  int rtu_master = -1, rtu_slave = -1;
  int gauge_master = -1, gauge_slave = -1;
  std::string rtu_name, gauge_name;
  std::chrono::steady_clock::time_point t0;

  double Wall() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }

  // --- register access (mutex held) ---
  void Set(const std::string& name, double value) {
    if (!options.map.Has(name)) return;
    const RegisterSpec& s = options.map.Get(name);
    switch (s.type) {
      case RegisterType::kDiscrete: mapping->tab_input_bits[s.address] = value != 0.0; break;
      case RegisterType::kCoil: mapping->tab_bits[s.address] = value != 0.0; break;
      case RegisterType::kInput: EncodeRaw(s.ToRaw(value), s.format, s.word_order, mapping->tab_input_registers + s.address); break;
      case RegisterType::kHolding: EncodeRaw(s.ToRaw(value), s.format, s.word_order, mapping->tab_registers + s.address); break;
    }
  }
  double Get(const std::string& name) const {
    if (!options.map.Has(name)) return 0.0;
    const RegisterSpec& s = options.map.Get(name);
    switch (s.type) {
      case RegisterType::kDiscrete: return mapping->tab_input_bits[s.address];
      case RegisterType::kCoil: return mapping->tab_bits[s.address];
      case RegisterType::kInput: return s.ToEngineering(DecodeRaw(mapping->tab_input_registers + s.address, s.format, s.word_order));
      case RegisterType::kHolding: return s.ToEngineering(DecodeRaw(mapping->tab_registers + s.address, s.format, s.word_order));
    }
    return 0.0;
  }

  void Fire(const std::string& kind) {  // mutex held
    if (active.count(kind)) return;
    active.insert(kind);
    triggered.push_back(kind);
    if (kind == "leak") physics.StartLeak();
    if (kind == "burst") physics.Burst();
    if (kind == "stuck_pump") physics.StickPump();
    if (kind == "server_gone") server_gone = true;
    if (kind == "slow_replies") slow = true;
    if (kind == "modbus_frozen") frozen = true;
    if (kind == "exception_replies") exceptions = true;
    if (kind == "gauge_stall") gauge_stalled = true;
    if (kind == "gauge_unplugged") gauge_unplugged = true;
  }

  // The plant runs on the wall clock: AdvanceTo(now) integrates it in steps
  // of 1 / physics_rate_hz wall seconds (each time_scale x as long in plant
  // time) with the valves and pump as they were commanded, whichever thread
  // calls it and however late. Every request and every gauge line advances
  // it first, so what the host reads and the height the gauge sends are those
  // of the moment they are served, and a command takes effect when it
  // arrives: a loaded machine delays the threads, not the plant. (mutex held)
  void AdvanceTo(double now) {
    const double dt_wall = 1.0 / options.physics_rate_hz;
    while (stepped_wall + dt_wall <= now) {
      stepped_wall += dt_wall;
      StepPlant(stepped_wall, dt_wall);
    }
  }

  void StepPlant(double wall, double dt_wall) {
    // PLC: vents, stops the pump and closes the inlet when the host stops refreshing.
    const bool ignored = active.count("watchdog_ignored") != 0;
    watchdog_tripped = !ignored && watchdog_armed && (wall - last_watchdog_wall) * 1000.0 > options.watchdog_timeout_ms;
    pump_command = Get("pump_command");
    vent_open = Get("vent_valve") != 0.0;
    inlet_open = options.map.Has("inlet_valve") ? Get("inlet_valve") != 0.0 : true;
    PhysicsInputs in{pump_command, vent_open, inlet_open};
    if (watchdog_tripped) in = PhysicsInputs{0.0, true, !options.map.Has("inlet_valve")};
    vent_open = in.vent_open;
    inlet_open = in.inlet_open;
    physics.Step(dt_wall * options.time_scale, in);
    ++physics_steps;
    const PhysicsState& s = physics.state();
    max_pressure = std::max(max_pressure, s.pressure_bar);
    for (size_t i = 0; i < options.faults.size(); ++i) {
      if (fired[i]) continue;
      const FaultSpec& f = options.faults[i];
      const bool due = (f.at_time_s < 0 && f.at_height_mm < 0) || (f.at_time_s >= 0 && s.t_s >= f.at_time_s) ||
                       (f.at_height_mm >= 0 && s.height_mm >= f.at_height_mm);
      if (due) {
        fired[i] = true;
        Fire(f.kind);
      }
    }
    double p_reading = s.pressure_bar + options.pressure_noise_bar * noise(rng);
    if (active.count("broken_pressure_wire")) p_reading = -options.transducer_span_bar / 4.0;
    Set("pressure", p_reading);
    Set("pump_feedback", s.pump_flow_l_min);
    Set("volume", s.pumped_l);
    Set("fault_word", watchdog_tripped ? 1.0 : 0.0);
    Set("vent_valve_feedback", vent_open ? 1.0 : 0.0);
    Set("height", s.height_mm + options.gauge_noise_mm * noise(rng));
  }

  // After a request was served (mutex held): the PLC sees a new watchdog
  // value the moment it is written, and echoes it.
  void AfterRequest(double now) {
    const int wd = static_cast<int>(Get("watchdog"));
    if (wd == last_watchdog) return;
    if (last_watchdog != -1 || wd != 0) watchdog_armed = true;
    last_watchdog = wd;
    last_watchdog_wall = now;
    if (active.count("watchdog_ignored") == 0) Set("watchdog_echo", wd);
  }

  // Keeps the plant (and time-triggered faults) going while nobody asks.
  void PhysicsLoop() {
    MaybeRealtime();
    while (!stop) {
      std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / options.physics_rate_hz));
      std::lock_guard<std::mutex> lock(mutex);
      AdvanceTo(Wall());
    }
  }

  int ExpectedReplyBytes(const uint8_t* req, int header) const {
    const int fc = req[header];
    const int count = (req[header + 3] << 8) | req[header + 4];
    if (fc == 1 || fc == 2) return 5 + (count + 7) / 8;
    if (fc == 3 || fc == 4) return 5 + 2 * count;
    return 8;
  }

  void Reply(modbus_t* ctx, const uint8_t* query, int length) {
    ++requests;
    if (frozen) return;  // connected, but nothing answers (a hung PLC program)
    if (slow) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(options.slow_reply_ms));
    if (exceptions) {
      modbus_reply_exception(ctx, query, MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE);
      return;
    }
    std::lock_guard<std::mutex> lock(mutex);
    const double now = Wall();
    AdvanceTo(now);
    modbus_reply(ctx, query, length, mapping);
    AfterRequest(now);
  }

  void TcpLoop() {
    MaybeRealtime();
    std::vector<int> clients;
    std::vector<uint8_t> query(MODBUS_TCP_MAX_ADU_LENGTH);
    while (!stop) {
      if (server_gone) {
        for (int c : clients) ::close(c);
        clients.clear();
        if (listen_fd >= 0) ::close(listen_fd);
        listen_fd = -1;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      fd_set set;
      FD_ZERO(&set);
      FD_SET(listen_fd, &set);
      int maxfd = listen_fd;
      for (int c : clients) {
        FD_SET(c, &set);
        maxfd = std::max(maxfd, c);
      }
      timeval tv{0, 50000};
      const int r = ::select(maxfd + 1, &set, nullptr, nullptr, &tv);
      if (r <= 0) continue;
      if (FD_ISSET(listen_fd, &set)) {
        const int c = ::accept(listen_fd, nullptr, nullptr);
        if (c >= 0) clients.push_back(c);
      }
      for (size_t i = 0; i < clients.size();) {
        const int c = clients[i];
        if (!FD_ISSET(c, &set)) { ++i; continue; }
        modbus_set_socket(tcp_ctx, c);
        const int rc = modbus_receive(tcp_ctx, query.data());
        if (rc > 0) {
          Reply(tcp_ctx, query.data(), rc);
          ++i;
        } else if (rc == 0) {
          ++i;
        } else {
          ::close(c);
          clients.erase(clients.begin() + static_cast<long>(i));
        }
      }
    }
    for (int c : clients) ::close(c);
  }

  void RtuLoop() {
    MaybeRealtime();
    std::vector<uint8_t> query(MODBUS_RTU_MAX_ADU_LENGTH);
    while (!stop) {
      const int rc = modbus_receive(rtu_ctx, query.data());
      if (rc <= 0) {
        if (rc < 0 && errno != ETIMEDOUT) std::this_thread::sleep_for(std::chrono::milliseconds(5));
        continue;
      }
      if (server_gone) continue;  // a dead PLC on a serial line is silent
      if (options.emulate_baud) {
        const double bytes = rc + ExpectedReplyBytes(query.data(), 1);
        std::this_thread::sleep_for(std::chrono::duration<double>(bytes * 10.0 / options.rtu_baud));
      }
      Reply(rtu_ctx, query.data(), rc);
    }
  }

  void GaugeLoop() {
    MaybeRealtime();
    const double period = 1.0 / options.gauge_rate_hz;
    std::normal_distribution<double> noise(0.0, 1.0);
    std::mt19937 grng(options.seed + 17);
    auto next = std::chrono::steady_clock::now();
    std::string pending;
    bool have_stuck = false;
    double stuck_value = 0.0;
    while (!stop) {
      if (gauge_unplugged) {
        if (gauge_master >= 0) {
          ::close(gauge_master);
          ::close(gauge_slave);
          gauge_master = gauge_slave = -1;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      bool send = false;
      if (options.gauge_mode == "stream") {
        // A gauge samples on its own clock: lines this thread was too late
        // for are lost, not sent in a burst of stale values afterwards.
        const auto step = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(period));
        next += step;
        if (next + step < std::chrono::steady_clock::now()) next = std::chrono::steady_clock::now();
        std::this_thread::sleep_until(next);
        send = true;
      } else {
        pollfd p{gauge_master, POLLIN, 0};
        if (::poll(&p, 1, 20) > 0 && (p.revents & POLLIN)) {
          char buf[256];
          const ssize_t n = ::read(gauge_master, buf, sizeof(buf));
          if (n > 0) pending.append(buf, static_cast<size_t>(n));
        }
        const auto nl = pending.find_first_of("\r\n");
        if (nl != std::string::npos) {
          pending.clear();
          send = true;
        }
      }
      if (!send || gauge_stalled || gauge_unplugged) continue;
      double h;
      bool stuck, burst;
      {
        std::lock_guard<std::mutex> lock(mutex);
        AdvanceTo(Wall());  // the height now, as the line goes out
        h = physics.state().height_mm;
        stuck = active.count("gauge_stuck") != 0;
        burst = physics.state().burst;
      }
      if (burst) h -= 10.0;  // the torn sheet sags under the gauge
      if (stuck && have_stuck) h = stuck_value;
      else h += options.gauge_noise_mm * noise(grng);
      if (stuck && !have_stuck) {
        have_stuck = true;
        stuck_value = h;
      }
      char line[64];
      const int len = std::snprintf(line, sizeof(line), "%s%+010.3f mm\r\n", options.gauge_prefix.c_str(), h);
      const ssize_t w = ::write(gauge_master, line, static_cast<size_t>(len));
      (void)w;  // a full pty buffer (nobody reading) drops the line, like a real gauge
    }
  }

  void MaybeRealtime() const {
    if (options.realtime_priority <= 0) return;
    sched_param rt{};
    rt.sched_priority = options.realtime_priority;
    pthread_setschedparam(pthread_self(), SCHED_FIFO, &rt);  // best effort
  }

  static void MakeRaw(int fd) {
    termios t{};
    if (tcgetattr(fd, &t) == 0) {
      cfmakeraw(&t);
      tcsetattr(fd, TCSANOW, &t);
    }
  }

  static void OpenPty(int& master, int& slave, std::string& name) {
    char buf[128] = {0};
    if (openpty(&master, &slave, buf, nullptr, nullptr) != 0)
      throw Error(std::string("simulator: openpty failed: ") + std::strerror(errno));
    name = buf;
    MakeRaw(slave);
    fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
  }
};

PressSimulator::PressSimulator(const SimulatorOptions& options) : impl_(std::make_unique<Impl>(options)) {
  options.Check();
}

PressSimulator::~PressSimulator() { Stop(); }

void PressSimulator::Start() {
  Impl& m = *impl_;
  const SimulatorOptions& o = m.options;
  int bits = 1, input_bits = 1, regs = 1, input_regs = 1;
  for (const auto& [n, s] : o.map.registers) {
    const int end = s.address + s.Count();
    switch (s.type) {
      case RegisterType::kCoil: bits = std::max(bits, end); break;
      case RegisterType::kDiscrete: input_bits = std::max(input_bits, end); break;
      case RegisterType::kHolding: regs = std::max(regs, end); break;
      case RegisterType::kInput: input_regs = std::max(input_regs, end); break;
    }
  }
  m.mapping = modbus_mapping_new(bits, input_bits, regs, input_regs);
  if (!m.mapping) throw Error("simulator: cannot allocate the register mapping");
  m.fired.assign(o.faults.size(), false);
  m.t0 = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.Set("pump_command", 0.0);
    m.Set("vent_valve", 0.0);
    m.Set("pressure", 0.0);
    m.running = true;
  }
  if (!o.tcp_url.empty()) {
    const ModbusEndpoint e = ParseModbusUrl(o.tcp_url);
    m.tcp_ctx = modbus_new_tcp(e.host.c_str(), e.port);
    if (!m.tcp_ctx) throw Error("simulator: cannot create a Modbus TCP context for " + o.tcp_url);
    m.listen_fd = modbus_tcp_listen(m.tcp_ctx, 8);
    if (m.listen_fd < 0) throw Error("simulator: cannot listen on " + o.tcp_url + ": " + modbus_strerror(errno));
    sockaddr_in addr{};
    socklen_t len = sizeof(addr);
    getsockname(m.listen_fd, reinterpret_cast<sockaddr*>(&addr), &len);
    m.port = ntohs(addr.sin_port);
    modbus_set_indication_timeout(m.tcp_ctx, 1, 0);
    m.tcp_thread = std::thread([&m] { m.TcpLoop(); });
  }
  if (o.rtu_pty) {
    Impl::OpenPty(m.rtu_master, m.rtu_slave, m.rtu_name);
    m.rtu_ctx = modbus_new_rtu(m.rtu_name.c_str(), o.rtu_baud, 'N', 8, 1);
    if (!m.rtu_ctx) throw Error("simulator: cannot create a Modbus RTU context");
    modbus_set_slave(m.rtu_ctx, o.unit_id);
    modbus_set_socket(m.rtu_ctx, m.rtu_master);
    modbus_set_indication_timeout(m.rtu_ctx, 0, 100000);
    m.rtu_thread = std::thread([&m] { m.RtuLoop(); });
  }
  if (o.gauge_pty) {
    Impl::OpenPty(m.gauge_master, m.gauge_slave, m.gauge_name);
    m.gauge_thread = std::thread([&m] { m.GaugeLoop(); });
  }
  m.physics_thread = std::thread([&m] { m.PhysicsLoop(); });
}

void PressSimulator::Stop() {
  if (!impl_) return;
  Impl& m = *impl_;
  m.stop = true;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.running = false;
  }
  for (std::thread* t : {&m.physics_thread, &m.tcp_thread, &m.rtu_thread, &m.gauge_thread})
    if (t->joinable()) t->join();
  if (m.listen_fd >= 0) ::close(m.listen_fd);
  m.listen_fd = -1;
  if (m.tcp_ctx) modbus_free(m.tcp_ctx);
  m.tcp_ctx = nullptr;
  if (m.rtu_ctx) modbus_free(m.rtu_ctx);  // does not close the master fd
  m.rtu_ctx = nullptr;
  for (int* fd : {&m.rtu_master, &m.rtu_slave, &m.gauge_master, &m.gauge_slave}) {
    if (*fd >= 0) ::close(*fd);
    *fd = -1;
  }
  if (m.mapping) modbus_mapping_free(m.mapping);
  m.mapping = nullptr;
}

std::string PressSimulator::tcp_url() const {
  return impl_->tcp_ctx ? "tcp://127.0.0.1:" + std::to_string(impl_->port) : std::string();
}
std::string PressSimulator::rtu_device() const { return impl_->rtu_name; }
std::string PressSimulator::gauge_device() const { return impl_->gauge_name; }

SimulatorSnapshot PressSimulator::Snapshot() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->running) impl_->AdvanceTo(impl_->Wall());  // the plant as it is now
  SimulatorSnapshot s;
  s.physics = impl_->physics.state();
  s.vent_open = impl_->vent_open;
  s.inlet_open = impl_->inlet_open;
  s.pump_command_l_min = impl_->pump_command;
  s.watchdog_tripped = impl_->watchdog_tripped;
  s.max_pressure_bar = impl_->max_pressure;
  s.requests = impl_->requests;
  s.physics_steps = impl_->physics_steps;
  s.triggered = impl_->triggered;
  return s;
}

void PressSimulator::Inject(const std::string& kind) {
  ParseFaultSpec(kind);
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->running) impl_->AdvanceTo(impl_->Wall());  // the fault starts now, not at the last step
  impl_->Fire(kind);
}

}  // namespace anamorph::press

#pragma once
// Modbus TCP/RTU client over libmodbus with bounded timeouts and retries.
// Reconnects itself on connection errors (libmodbus's own link recovery is
// never enabled: it can block forever). Not thread-safe: one I/O thread.
#include <cstdint>
#include <memory>
#include <string>

#include "anamorph/press/io_status.h"
#include "anamorph/press/press_config.h"

namespace anamorph::press {

class ModbusClient {
 public:
  explicit ModbusClient(const ModbusOptions& options);
  ~ModbusClient();
  ModbusClient(const ModbusClient&) = delete;
  ModbusClient& operator=(const ModbusClient&) = delete;

  IoStatus Connect();
  void Close();
  bool connected() const { return connected_; }

  IoStatus ReadBits(RegisterType type, int address, int count, std::uint8_t* dest);
  IoStatus ReadRegisters(RegisterType type, int address, int count, std::uint16_t* dest);
  IoStatus WriteCoil(int address, bool value);
  IoStatus WriteCoils(int address, int count, const std::uint8_t* values);
  IoStatus WriteRegisters(int address, int count, const std::uint16_t* values);

  // Attempts per transaction (1 + retries); SetRetries(0) for the fault path.
  void SetRetries(int retries) { retries_ = retries; }
  int retries() const { return retries_; }
  long transactions() const { return transactions_; }
  long failures() const { return failures_; }

 private:
  template <typename F>
  IoStatus Transact(const char* what, F&& call);

  ModbusOptions options_;
  ModbusEndpoint endpoint_;
  void* ctx_ = nullptr;  // modbus_t
  bool connected_ = false;
  int retries_ = 0;
  long transactions_ = 0;
  long failures_ = 0;
};

}  // namespace anamorph::press

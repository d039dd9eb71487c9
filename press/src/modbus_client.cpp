#include "anamorph/press/modbus_client.h"

#include <modbus/modbus.h>

#include <cerrno>
#include <cstring>

namespace anamorph::press {

namespace {
modbus_t* Ctx(void* p) { return static_cast<modbus_t*>(p); }

IoError Classify(int err) {
  if (err == ETIMEDOUT || err == EAGAIN) return IoError::kTimeout;
  if (err >= MODBUS_ENOBASE && err <= MODBUS_ENOBASE + MODBUS_EXCEPTION_GATEWAY_TARGET) return IoError::kException;
  if (err == EMBBADCRC || err == EMBBADDATA || err == EMBBADEXC || err == EMBMDATA || err == EMBBADSLAVE) return IoError::kProtocol;
  return IoError::kConnection;
}
}  // namespace

ModbusClient::ModbusClient(const ModbusOptions& options) : options_(options), endpoint_(ParseModbusUrl(options.url)),
                                                           retries_(options.retries) {}

ModbusClient::~ModbusClient() {
  Close();
  if (ctx_) modbus_free(Ctx(ctx_));
}

void ModbusClient::Close() {
  if (ctx_ && connected_) modbus_close(Ctx(ctx_));
  connected_ = false;
}

IoStatus ModbusClient::Connect() {
  Close();
  if (!ctx_) {
    if (endpoint_.kind == ModbusEndpoint::Kind::kTcp)
      ctx_ = modbus_new_tcp(endpoint_.host.c_str(), endpoint_.port);
    else
      ctx_ = modbus_new_rtu(endpoint_.device.c_str(), endpoint_.baud, endpoint_.parity, endpoint_.data_bits, endpoint_.stop_bits);
    if (!ctx_) return {IoError::kConnection, std::string("cannot create Modbus context for ") + options_.url + ": " + modbus_strerror(errno)};
    modbus_set_slave(Ctx(ctx_), options_.unit_id);
    const int us = options_.timeout_ms * 1000;
    modbus_set_response_timeout(Ctx(ctx_), us / 1000000, us % 1000000);
    modbus_set_byte_timeout(Ctx(ctx_), us / 1000000, us % 1000000);
    modbus_set_error_recovery(Ctx(ctx_), MODBUS_ERROR_RECOVERY_NONE);
  }
  if (modbus_connect(Ctx(ctx_)) != 0)
    return {IoError::kConnection, "cannot connect to " + options_.url + ": " + modbus_strerror(errno)};
  connected_ = true;
  return IoStatus::Ok();
}

template <typename F>
IoStatus ModbusClient::Transact(const char* what, F&& call) {
  IoStatus last;
  for (int attempt = 0; attempt <= retries_; ++attempt) {
    if (!connected_) {
      IoStatus c = Connect();
      if (!c.ok()) { last = c; ++failures_; continue; }
    }
    ++transactions_;
    if (call(Ctx(ctx_)) >= 0) return IoStatus::Ok();
    const int err = errno;
    ++failures_;
    last = {Classify(err), std::string(what) + " on " + options_.url + " failed: " + modbus_strerror(err)};
    if (last.error == IoError::kConnection) {
      Close();
    } else if (last.error == IoError::kTimeout || last.error == IoError::kProtocol) {
      modbus_flush(Ctx(ctx_));
      // A late reply would be taken for the next one; on TCP reconnecting is the sure flush.
      if (endpoint_.kind == ModbusEndpoint::Kind::kTcp) Close();
    }
  }
  return last;
}

IoStatus ModbusClient::ReadBits(RegisterType type, int address, int count, std::uint8_t* dest) {
  const bool coil = type == RegisterType::kCoil;
  return Transact(coil ? "read coils" : "read discrete inputs", [&](modbus_t* c) {
    return coil ? modbus_read_bits(c, address, count, dest) : modbus_read_input_bits(c, address, count, dest);
  });
}

IoStatus ModbusClient::ReadRegisters(RegisterType type, int address, int count, std::uint16_t* dest) {
  const bool input = type == RegisterType::kInput;
  return Transact(input ? "read input registers" : "read holding registers", [&](modbus_t* c) {
    return input ? modbus_read_input_registers(c, address, count, dest) : modbus_read_registers(c, address, count, dest);
  });
}

IoStatus ModbusClient::WriteCoil(int address, bool value) {
  return Transact("write coil", [&](modbus_t* c) { return modbus_write_bit(c, address, value ? 1 : 0); });
}

IoStatus ModbusClient::WriteCoils(int address, int count, const std::uint8_t* values) {
  return Transact("write coils", [&](modbus_t* c) {
    return count == 1 ? modbus_write_bit(c, address, values[0]) : modbus_write_bits(c, address, count, values);
  });
}

IoStatus ModbusClient::WriteRegisters(int address, int count, const std::uint16_t* values) {
  return Transact("write registers", [&](modbus_t* c) {
    return count == 1 ? modbus_write_register(c, address, values[0]) : modbus_write_registers(c, address, count, values);
  });
}

}  // namespace anamorph::press

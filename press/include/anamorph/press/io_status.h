#pragma once
// Result of one I/O call of the control loop, which never throws.
#include <string>

namespace anamorph::press {

enum class IoError { kNone, kTimeout, kException, kConnection, kProtocol, kUnplugged };

struct IoStatus {
  IoError error = IoError::kNone;
  std::string message;
  bool ok() const { return error == IoError::kNone; }
  static IoStatus Ok() { return {}; }
};

// Fault code of the run log for an I/O error (MODBUS_TIMEOUT, ...).
inline std::string ModbusFaultCode(IoError e) {
  switch (e) {
    case IoError::kTimeout: return "MODBUS_TIMEOUT";
    case IoError::kException: return "MODBUS_EXCEPTION";
    case IoError::kConnection: return "MODBUS_CONNECTION";
    case IoError::kUnplugged: return "MODBUS_CONNECTION";
    default: return "MODBUS_PROTOCOL";
  }
}

}  // namespace anamorph::press

#pragma once
// Named register access over a ModbusClient: reads every readable register of
// the map in as few transactions as possible (contiguous blocks per table) and
// writes named values, encoded with their scale, offset and word order.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "anamorph/press/modbus_client.h"
#include "anamorph/press/press_config.h"

namespace anamorph::press {

class PlcIo {
 public:
  PlcIo(const RegisterMap& map, ModbusClient& client);

  // Reads the named registers (engineering values) into `values`.
  IoStatus Read(const std::vector<std::string>& names, std::map<std::string, double>& values);
  // Writes named values; contiguous holding registers go in one transaction.
  IoStatus Write(const std::vector<std::pair<std::string, double>>& values);

  ModbusClient& client() { return client_; }

 private:
  struct Block {
    RegisterType type;
    int address;
    int count;
    std::vector<const RegisterSpec*> members;
  };
  std::vector<Block> Plan(const std::vector<std::string>& names) const;

  RegisterMap map_;
  ModbusClient& client_;
  std::map<std::string, std::vector<Block>> plans_;  // cache by joined names
};

}  // namespace anamorph::press

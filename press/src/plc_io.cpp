#include "anamorph/press/plc_io.h"

#include <algorithm>
#include <cstdint>

namespace anamorph::press {

namespace {
constexpr int kMaxBlock = 100;  // registers (or bits) per transaction
constexpr int kMaxGap = 8;      // unused registers read to save a transaction
}  // namespace

PlcIo::PlcIo(const RegisterMap& map, ModbusClient& client) : map_(map), client_(client) {}

std::vector<PlcIo::Block> PlcIo::Plan(const std::vector<std::string>& names) const {
  std::vector<const RegisterSpec*> specs;
  for (const auto& n : names) specs.push_back(&map_.Get(n));
  std::sort(specs.begin(), specs.end(), [](const RegisterSpec* a, const RegisterSpec* b) {
    return a->type != b->type ? a->type < b->type : a->address < b->address;
  });
  std::vector<Block> blocks;
  for (const RegisterSpec* s : specs) {
    if (!blocks.empty()) {
      Block& b = blocks.back();
      const int end = std::max(b.address + b.count, s->address + s->Count());
      if (b.type == s->type && s->address <= b.address + b.count + kMaxGap && end - b.address <= kMaxBlock) {
        b.count = end - b.address;
        b.members.push_back(s);
        continue;
      }
    }
    blocks.push_back(Block{s->type, s->address, s->Count(), {s}});
  }
  return blocks;
}

IoStatus PlcIo::Read(const std::vector<std::string>& names, std::map<std::string, double>& values) {
  std::string key;
  for (const auto& n : names) key += n + ",";
  auto it = plans_.find(key);
  if (it == plans_.end()) it = plans_.emplace(key, Plan(names)).first;
  std::uint16_t words[kMaxBlock + 2];
  std::uint8_t bits[kMaxBlock + 2];
  for (const Block& b : it->second) {
    const bool bit = b.type == RegisterType::kCoil || b.type == RegisterType::kDiscrete;
    IoStatus st = bit ? client_.ReadBits(b.type, b.address, b.count, bits) : client_.ReadRegisters(b.type, b.address, b.count, words);
    if (!st.ok()) return st;
    for (const RegisterSpec* s : b.members) {
      const int off = s->address - b.address;
      const double raw = bit ? (bits[off] ? 1.0 : 0.0) : DecodeRaw(words + off, s->format, s->word_order);
      values[s->name] = bit ? raw : s->ToEngineering(raw);
    }
  }
  return IoStatus::Ok();
}

IoStatus PlcIo::Write(const std::vector<std::pair<std::string, double>>& values) {
  struct Item {
    const RegisterSpec* spec;
    double value;
  };
  std::vector<Item> items;
  for (const auto& [n, v] : values) items.push_back({&map_.Get(n), v});
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    return a.spec->type != b.spec->type ? a.spec->type < b.spec->type : a.spec->address < b.spec->address;
  });
  size_t i = 0;
  while (i < items.size()) {
    const RegisterSpec* s = items[i].spec;
    if (s->type == RegisterType::kCoil) {
      // Contiguous coils go in one transaction.
      std::uint8_t bits[kMaxBlock + 2];
      int count = 0;
      size_t k = i;
      while (k < items.size() && items[k].spec->type == RegisterType::kCoil && items[k].spec->address == s->address + count &&
             count < kMaxBlock) {
        bits[count++] = items[k].value != 0.0 ? 1 : 0;
        ++k;
      }
      IoStatus st = client_.WriteCoils(s->address, count, bits);
      if (!st.ok()) return st;
      i = k;
      continue;
    }
    // Holding registers: merge exactly contiguous neighbours (never write gaps).
    std::uint16_t words[kMaxBlock + 2];
    const int start = s->address;
    int count = 0;
    size_t k = i;
    while (k < items.size() && items[k].spec->type == RegisterType::kHolding && items[k].spec->address == start + count &&
           count + items[k].spec->Count() <= kMaxBlock) {
      const RegisterSpec* m = items[k].spec;
      EncodeRaw(m->ToRaw(items[k].value), m->format, m->word_order, words + count);
      count += m->Count();
      ++k;
    }
    if (count == 0) {  // not writable (input, discrete): programming error guarded by Check
      ++i;
      continue;
    }
    IoStatus st = client_.WriteRegisters(start, count, words);
    if (!st.ok()) return st;
    i = k;
  }
  return IoStatus::Ok();
}

}  // namespace anamorph::press

#include "lzf.h"

#include "anamorph/mesh/error.h"

namespace anamorph::scan {

std::string LzfDecompress(std::string_view in, std::size_t out_size, const std::string& what) {
  if (out_size > LzfMaxOutput(in.size())) {
    throw Error(what + ": " + std::to_string(in.size()) + " compressed bytes cannot hold the " +
                std::to_string(out_size) + " bytes the header declares; the file is corrupt");
  }
  std::string out(out_size, '\0');
  std::size_t ip = 0, op = 0;
  auto corrupt = [&](const std::string& why) {
    return Error(what + ": compressed data is corrupt at byte " + std::to_string(ip) + " of " +
                 std::to_string(in.size()) + ": " + why);
  };
  while (ip < in.size()) {
    std::size_t ctrl = static_cast<unsigned char>(in[ip++]);
    if (ctrl < 32) {  // a run of ctrl + 1 literal bytes
      const std::size_t length = ctrl + 1;
      if (length > in.size() - ip) throw corrupt("a literal run goes past the end of the input");
      if (length > out_size - op) throw corrupt("a literal run goes past the declared size");
      out.replace(op, length, in.substr(ip, length));
      ip += length, op += length;
      continue;
    }
    std::size_t length = ctrl >> 5;  // a back reference
    if (length == 7) {
      if (ip >= in.size()) throw corrupt("a back reference is cut off");
      length += static_cast<unsigned char>(in[ip++]);
    }
    if (ip >= in.size()) throw corrupt("a back reference is cut off");
    const std::size_t distance = ((ctrl & 0x1f) << 8) + static_cast<unsigned char>(in[ip++]) + 1;
    length += 2;
    if (distance > op) throw corrupt("a back reference points before the start of the output");
    if (length > out_size - op) throw corrupt("a back reference goes past the declared size");
    // Byte by byte: source and destination may overlap (repeats).
    for (std::size_t k = 0; k < length; ++k, ++op) out[op] = out[op - distance];
  }
  if (op != out_size) {
    throw Error(what + ": compressed data gives " + std::to_string(op) + " bytes, but the header declares " +
                std::to_string(out_size) + "; the file is truncated or corrupt");
  }
  return out;
}

}  // namespace anamorph::scan

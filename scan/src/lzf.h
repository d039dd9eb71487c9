#pragma once
// LZF decompression (the format of PCD's binary_compressed data), with every
// read and write checked against the input and output sizes.
#include <cstddef>
#include <string>
#include <string_view>

namespace anamorph::scan {

// Decompresses `in` into exactly `out_size` bytes. Throws anamorph::Error
// starting with `what` if the data is corrupt: a run or back reference past
// the end of the input or output, a back reference before the start, or a
// result of another size.
std::string LzfDecompress(std::string_view in, std::size_t out_size, const std::string& what);

// The largest output `compressed` bytes of LZF can give (a 3-byte back
// reference yields at most 264 bytes), to refuse lying sizes before allocating.
constexpr std::size_t LzfMaxOutput(std::size_t compressed) { return compressed * 88; }

}  // namespace anamorph::scan

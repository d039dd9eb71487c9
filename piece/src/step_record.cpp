#include "anamorph/piece/step_record.h"

#include <openssl/evp.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <memory>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"

namespace anamorph::piece {

namespace fs = std::filesystem;

const char* Version() { return ANAMORPH_VERSION; }

std::string Sha256OfFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error("cannot read '" + file.string() + "' to checksum it");
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> context(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  EVP_DigestInit_ex(context.get(), EVP_sha256(), nullptr);
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    EVP_DigestUpdate(context.get(), buffer.data(), static_cast<size_t>(in.gcount()));
  }
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_DigestFinal_ex(context.get(), digest, &length);
  static const char* hex = "0123456789abcdef";
  std::string text;
  for (unsigned i = 0; i < length; ++i) text += {hex[digest[i] >> 4], hex[digest[i] & 15]};
  return text;
}

long long ModificationTimeNs(const fs::path& file) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(fs::last_write_time(file).time_since_epoch()).count();
}

std::string PathInPiece(const PieceLayout& piece, const fs::path& file) {
  const fs::path relative = fs::absolute(file).lexically_normal().lexically_relative(fs::absolute(piece.root()).lexically_normal());
  return relative.empty() ? file.string() : relative.generic_string();
}

StepRecord MakeStepRecord(const PieceLayout& piece, const std::string& step, const std::vector<fs::path>& inputs) {
  StepRecord r;
  r.step = step;
  r.version = Version();
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  r.finished_utc = text;
  for (const fs::path& input : inputs)
    r.inputs.push_back({PathInPiece(piece, input), Sha256OfFile(input), ModificationTimeNs(input), "", ""});
  return r;
}

void WriteStepRecord(const fs::path& step_dir, const StepRecord& r) {
  nlohmann::json inputs = nlohmann::json::array();
  for (const InputRecord& i : r.inputs) {
    inputs.push_back({{"path", i.path}, {"sha256", i.sha256}, {"mtime_ns", i.mtime_ns}});
    if (!i.stands_in_for.empty()) inputs.back()["stands_in_for"] = i.stands_in_for;
    if (!i.superseded_by.empty()) inputs.back()["superseded_by"] = i.superseded_by;
  }
  const nlohmann::json j = {{"step", r.step},       {"version", r.version}, {"finished_utc", r.finished_utc},
                            {"inputs", inputs},     {"options", r.options}, {"results", r.results},
                            {"warnings", r.warnings}};
  fs::create_directories(step_dir);
  WriteTextAtomically(step_dir / "step.json", j.dump(2) + "\n");
}

std::optional<StepRecord> ReadStepRecord(const fs::path& step_dir) {
  std::ifstream in(step_dir / "step.json");
  if (!in) return std::nullopt;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
    StepRecord r;
    r.step = j.at("step").get<std::string>();
    r.version = j.at("version").get<std::string>();
    r.finished_utc = j.at("finished_utc").get<std::string>();
    for (const auto& i : j.at("inputs")) {
      r.inputs.push_back({i.at("path").get<std::string>(), i.at("sha256").get<std::string>(), i.at("mtime_ns").get<long long>(),
                          i.value("stands_in_for", std::string()), i.value("superseded_by", std::string())});
    }
    r.options = j.value("options", nlohmann::json::object());
    r.results = j.value("results", nlohmann::json::object());
    r.warnings = j.value("warnings", std::vector<std::string>{});
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw Error((step_dir / "step.json").string() + " is damaged (" + e.what() + "); run the step again to rewrite it");
  }
}

}  // namespace anamorph::piece

// Fuzz target (libFuzzer): the model JSON (hbm model's files, io/model_json.hpp). read_model_file
// either refuses the text (nlohmann::json's parse error, std::invalid_argument naming the key)
// or returns a model that writes and reads back to the same text; anything else is a finding.
#include <cstdint>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "hbm/io/model_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  hbm::io::ModelFile f;
  try {
    f = hbm::io::read_model_file(text);
  } catch (const nlohmann::json::exception&) {
    return 0;
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const std::string once = hbm::io::write_model(f.model, f.resistance);
  const hbm::io::ModelFile again = hbm::io::read_model_file(once);  // must not throw
  if (hbm::io::write_model(again.model, again.resistance) != once) __builtin_trap();
  return 0;
}

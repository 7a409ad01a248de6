// Fuzz target (libFuzzer): hbm run's load-case file (hbm/master/load_case.hpp). read_load_case
// either refuses the file with LoadCaseError (naming the key) or returns a case whose times are
// ordered and positive; anything else is a finding. The input is written to a file of its own
// (the reader takes a path: CSV inputs are relative to it) in a folder whose data/ is the shipped
// cases' (validation/cases/data), the FMU given as an existing file.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "hbm/master/load_case.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  static const std::filesystem::path file = [] {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("hbm_fuzz_load_case_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    std::error_code ec;
    std::filesystem::create_directory_symlink(HBM_FUZZ_CASE_DATA, dir / "data", ec);
    return dir / "case.json";
  }();
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const hbm::master::LoadCase lc = hbm::master::read_load_case(file, HBM_FUZZ_EXISTING_FILE);
    if (!(lc.step > 0.0) || !(lc.stop_time > lc.start_time) || !std::isfinite(lc.stop_time))
      __builtin_trap();
  } catch (const hbm::master::LoadCaseError&) {
  }
  return 0;
}

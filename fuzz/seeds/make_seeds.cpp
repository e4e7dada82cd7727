// Writes the seed corpora of all fuzz targets: <out>/<target>/<seed files>.
//
//   wren_fuzz_seeds <source dir> <out dir>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "valid_inputs.h"
#include "wren/base/error.h"
#include "wren/fuzz/targets.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: wren_fuzz_seeds <source dir> <out dir>\n");
    return 2;
  }
  try {
    const std::filesystem::path source = argv[1], out = argv[2];
    for (const wren::fuzz::Target& target : wren::fuzz::all_targets()) {
      const std::filesystem::path dir = out / std::string(target.name);
      std::filesystem::create_directories(dir);
      for (const wren::fuzz::SeedFile& seed : wren::fuzz::seed_files(target.name, source)) {
        std::ofstream file(dir / seed.name, std::ios::binary | std::ios::trunc);
        file.write(reinterpret_cast<const char*>(seed.bytes.data()),
                   static_cast<std::streamsize>(seed.bytes.size()));
        if (!file)
          wren::fail(wren::ErrorCode::io, "{}: cannot write seed", (dir / seed.name).string());
      }
    }
  } catch (const wren::Error& e) {
    std::fprintf(stderr, "wren_fuzz_seeds: %s\n", e.what());
    return e.exit_code();
  }
  return 0;
}

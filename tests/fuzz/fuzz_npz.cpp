// libFuzzer target: arbitrary bytes as an .npz archive through io::NpzReader (libzip's directory and
// header checks, our .npy header parser and size checks) and the SMPL scan and read. Any exception
// other than io::Error is a bug. Seeds: tests/fuzz/corpus/npz (small files np.savez and
// np.savez_compressed wrote, one per layout).

#include <cstddef>
#include <cstdint>
#include <string>

#include "io/error.hpp"
#include "io/npz_reader.hpp"
#include "io/smpl_import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const declash::io::NpzReader npz =
        declash::io::NpzReader::open_memory(std::string(reinterpret_cast<const char*>(data), size), "fuzz.npz");
    for (std::size_t m = 0; m < npz.members().size(); ++m) (void)npz.read(static_cast<int>(m));
    const declash::io::SmplImportOptions options;
    const declash::io::SmplClipInfo info = declash::io::scan_smpl_file(npz, options);
    (void)declash::io::read_smpl_file(npz, info, options);
  } catch (const declash::io::Error&) {
  }
  return 0;
}

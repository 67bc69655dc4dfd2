// The .npz reader and writer (io/npz_reader, io/npz_writer, io/npy_header, io/npy_values): against NumPy
// itself (files np.savez / np.savez_compressed wrote, read back by np.load), and hand-built bad archives.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "io/error.hpp"
#include "io/npy_values.hpp"
#include "io/npz_reader.hpp"
#include "io/npz_writer.hpp"
#include "tests/io/hdf5_test_files.hpp"
#include "tests/support/python_numpy.hpp"

namespace declash::io {
namespace {

using testing::TempDir;

NpzEntry float_entry(const std::string& key, const char* descr, std::vector<std::int64_t> shape, bool compressed) {
  NpzEntry e;
  e.key = key;
  EXPECT_TRUE(parse_npy_descr(descr, e.header));
  e.header.shape = std::move(shape);
  e.compressed = compressed;
  e.data.assign(static_cast<std::size_t>(e.header.data_bytes()), '\0');
  for (std::size_t i = 0; i < static_cast<std::size_t>(e.header.elements()); ++i) npy_set_float(e.data, e.header, i, 0.25 * double(i) - 3.0);
  return e;
}

TEST(NpyHeader, FormatsAsNumPyAndParsesBack) {
  NpyHeader h;
  ASSERT_TRUE(parse_npy_descr("<f4", h));
  h.shape = {2558, 72};
  const std::string text = format_npy_header(h);
  EXPECT_EQ(text.size() % 64, 0u);
  EXPECT_NE(text.find("{'descr': '<f4', 'fortran_order': False, 'shape': (2558, 72), }"), std::string::npos);
  const NpyHeader back = parse_npy_header(text, "t");
  EXPECT_EQ(back.shape, h.shape);
  EXPECT_EQ(back.descr, "<f4");
  EXPECT_EQ(back.data_offset, text.size());
  h.shape = {5};
  EXPECT_NE(format_npy_header(h).find("(5,)"), std::string::npos);
  h.shape = {};
  EXPECT_NE(format_npy_header(h).find("'shape': ()"), std::string::npos);
}

TEST(NpyHeader, Version2And3AndBigEndianFortran) {
  for (const int version : {2, 3}) {
    const std::string dict = "{'descr': '>f8', 'fortran_order': True, 'shape': (3, 4), }\n";
    std::string text = std::string("\x93NUMPY", 6) + static_cast<char>(version) + '\0';
    const auto length = static_cast<std::uint32_t>(dict.size());
    for (int b = 0; b < 4; ++b) text += static_cast<char>((length >> (8 * b)) & 0xff);
    text += dict;
    const NpyHeader h = parse_npy_header(text, "t");
    EXPECT_EQ(h.version, version);
    EXPECT_TRUE(h.big_endian);
    EXPECT_TRUE(h.fortran_order);
    EXPECT_EQ(h.item_size, 8u);
    EXPECT_EQ(h.shape, (std::vector<std::int64_t>{3, 4}));
    EXPECT_EQ(h.data_offset, 12 + dict.size());
  }
}

TEST(NpyHeader, ObjectAndStructuredArraysRefused) {
  NpyHeader h;
  for (const char* dict : {"{'descr': '|O', 'fortran_order': False, 'shape': (2,), }", "{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (2,), }"}) {
    std::string text = std::string("\x93NUMPY\x01\x00", 8);
    text += static_cast<char>(std::strlen(dict));
    text += '\0';
    text += dict;
    try {
      parse_npy_header(text, "clip.npz:gender");
      FAIL() << "accepted " << dict;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::bad_data);
      EXPECT_NE(std::string(e.what()).find("clip.npz:gender"), std::string::npos) << e.what();
    }
  }
}

TEST(NpyValues, FortranOrderPermutesBackExactly) {
  NpzEntry e = float_entry("a", "<f8", {3, 4, 2}, false);
  e.header.fortran_order = true;
  const std::string c = npy_to_c_order(e.data, e.header);
  EXPECT_EQ(npy_from_c_order(c, e.header), e.data);
  // F-order element (i, j, k) sits at i + 3 j + 12 k; C-order at 8 i + 2 j + k
  EXPECT_EQ(npy_float_at(c, e.header, 8 * 2 + 2 * 1 + 1), npy_float_at(e.data, e.header, 2 + 3 * 1 + 12 * 1));
}

TEST(Npz, OwnArchivesReadBackStoredDeflatedAndZip64) {
  TempDir dir;
  for (const bool zip64 : {false, true}) {
    std::vector<NpzEntry> entries = {float_entry("poses", "<f8", {10, 156}, true), float_entry("trans", ">f4", {10, 3}, false),
                                     float_entry("fps", "<f8", {}, false)};
    NpzWriteOptions options;
    options.force_zip64 = zip64;
    const std::string bytes = write_npz(entries, options);
    const NpzReader npz = NpzReader::open_memory(bytes, "mem.npz");
    ASSERT_EQ(npz.members().size(), 3u);
    for (std::size_t m = 0; m < entries.size(); ++m) {
      EXPECT_EQ(npz.members()[m].key, entries[m].key);
      EXPECT_EQ(npz.members()[m].compressed, entries[m].compressed);
      EXPECT_TRUE(npz.reads_directly(static_cast<int>(m))) << "zip64 " << zip64 << ", member " << m;
      const NpyArray a = npz.read(static_cast<int>(m));
      EXPECT_EQ(a.header.descr, entries[m].header.descr);
      EXPECT_EQ(a.header.shape, entries[m].header.shape);
      EXPECT_EQ(a.data, entries[m].data);
    }
  }
}

TEST(Npz, TruncatedAndInconsistentArchivesExit65NamingFileAndKey) {
  const std::string bytes = write_npz({float_entry("poses", "<f4", {4, 72}, false)});
  for (const std::size_t keep : {bytes.size() / 2, bytes.size() - 10, std::size_t(30)}) {
    try {
      const NpzReader npz = NpzReader::open_memory(bytes.substr(0, keep), "cut.npz");
      (void)npz.read(0);
      FAIL() << "accepted a zip cut to " << keep << " bytes";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::bad_data);
      EXPECT_NE(std::string(e.what()).find("cut.npz"), std::string::npos) << e.what();
    }
  }
  // the .npy header claims 5 frames but the member holds 4: its size disagrees with its header
  std::string lying = bytes;
  const std::size_t at = lying.find("(4, 72)");
  ASSERT_NE(at, std::string::npos);
  lying[at + 1] = '5';
  try {
    const NpzReader npz = NpzReader::open_memory(lying, "lying.npz");
    (void)npz.read(0);
    FAIL() << "accepted a member whose size disagrees with its header";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lying.npz:poses"), std::string::npos) << e.what();
  }
  // a flipped data byte fails the CRC
  std::string flipped = bytes;
  flipped[200] ^= 0x40;
  EXPECT_THROW((void)NpzReader::open_memory(flipped, "crc.npz").read(0), Error);
}

// the direct reads (one pread for a stored member, one libdeflate call for a deflated one) check the CRC-32
// themselves: a CRC changed consistently in the local and central headers passes libzip's open and its
// consistency check, so only the data's own CRC can catch it
TEST(Npz, DirectReadsCheckTheCrcOfStoredAndDeflatedMembers) {
  for (const bool compressed : {false, true}) {
    const std::string bytes = write_npz({float_entry("poses", "<f8", {40, 156}, compressed)});
    ASSERT_TRUE(NpzReader::open_memory(bytes, "good.npz").reads_directly(0));
    std::string wrong = bytes;
    const std::size_t local = wrong.find("PK\x03\x04"), central = wrong.find("PK\x01\x02");
    ASSERT_EQ(local, 0u);
    ASSERT_NE(central, std::string::npos);
    wrong[local + 14] ^= 0x01;    // local header CRC-32
    wrong[central + 16] ^= 0x01;  // central directory CRC-32
    const NpzReader npz = NpzReader::open_memory(wrong, "crc.npz");
    ASSERT_TRUE(npz.reads_directly(0));
    EXPECT_NO_THROW((void)npz.header(0));  // the header alone is not checked (libzip's stream does the same)
    try {
      (void)npz.read(0);
      ADD_FAILURE() << "accepted a wrong CRC, compressed " << compressed;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::bad_data);
      EXPECT_NE(std::string(e.what()).find("crc.npz:poses"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
    }
  }
  // a corrupt deflate stream (bytes flipped in the middle of the member) is refused too
  const std::string deflated = write_npz({float_entry("poses", "<f8", {40, 156}, true)});
  std::string broken = deflated;
  for (std::size_t i = 0; i < 64; ++i) broken[deflated.size() / 3 + i] ^= 0x5a;
  EXPECT_THROW((void)NpzReader::open_memory(broken, "broken.npz").read(0), Error);
}

// read_into reuses a buffer of any size and leaves exactly the member's data in it
TEST(Npz, ReadIntoARecycledBufferGivesTheSameData) {
  const std::vector<NpzEntry> entries = {float_entry("poses", "<f8", {30, 156}, false), float_entry("trans", ">f4", {30, 3}, true)};
  const NpzReader npz = NpzReader::open_memory(write_npz(entries), "mem.npz");
  for (int m = 0; m < 2; ++m)
    for (const std::size_t before : {std::size_t(0), std::size_t(17), entries[static_cast<std::size_t>(m)].data.size(), std::size_t(100000)}) {
      std::string buffer(before, 'x');
      const NpyHeader h = npz.read_into(m, buffer);
      EXPECT_EQ(h.shape, entries[static_cast<std::size_t>(m)].header.shape);
      EXPECT_EQ(buffer, entries[static_cast<std::size_t>(m)].data) << "member " << m << ", buffer of " << before;
    }
}

// NumPy writes every supported kind; declash reads each value and writes archives NumPy reads back equal
TEST(Npz, AgreesWithNumPyBothWays) {
  if (test::python_with_numpy().empty()) GTEST_SKIP() << "no python3 with numpy on this machine (Debian: python3-numpy)";
  TempDir dir;
  const std::string script = R"PY(
import sys, numpy as np
mode, path = sys.argv[1], sys.argv[2]
def arrays():
    a = np.arange(24, dtype='<f8').reshape(4, 6) * 0.5 - 2.0
    return dict(le8=a, be4=a.astype('>f4'), fort=np.asfortranarray(a.astype('<f4')), i64=np.arange(5, dtype='<i8') - 2,
                u1=np.arange(3, dtype='|u1'), be2=np.arange(3, dtype='>i2') - 1, text=np.array('male'),
                texts=np.array(['a', 'bcd', 'é']), raw=np.array(b'bytes'), flag=np.array([True, False]), scalar=np.float64(120.0))
if mode == 'write':
    np.savez(path + '/stored.npz', **arrays())
    np.savez_compressed(path + '/deflated.npz', **arrays())
else:
    got = np.load(path)
    want = arrays()
    assert list(got.files) == list(want.keys()), (got.files, list(want.keys()))
    for k, v in want.items():
        g = got[k]
        assert g.dtype == np.asarray(v).dtype and g.shape == np.asarray(v).shape, (k, g.dtype, g.shape)
        assert g.tobytes(order='A') == np.asarray(v).tobytes(order='A'), k
        assert g.flags.f_contiguous == np.asarray(v).flags.f_contiguous or g.ndim < 2, k
print('ok')
)PY";
  std::string out;
  ASSERT_EQ(test::run_python(dir.file("npz.py"), script, {"write", dir.file("")}, &out), 0) << out;
  for (const char* name : {"stored.npz", "deflated.npz"}) {
    const NpzReader npz = NpzReader::open_file(dir.file(name));
    ASSERT_EQ(npz.members().size(), 11u);
    EXPECT_EQ(npz.members()[0].compressed, std::string(name) == "deflated.npz");
    for (int m = 0; m < 11; ++m) EXPECT_TRUE(npz.reads_directly(m)) << name << " member " << m;
    const NpyArray be4 = npz.read(npz.find("be4"));
    EXPECT_TRUE(be4.header.big_endian);
    for (std::size_t i = 0; i < 24; ++i) EXPECT_EQ(npy_float_at(be4.data, be4.header, i), 0.5 * double(i) - 2.0);
    const NpyArray fort = npz.read(npz.find("fort"));
    EXPECT_TRUE(fort.header.fortran_order);
    const std::string c = npy_to_c_order(fort.data, fort.header);
    for (std::size_t i = 0; i < 24; ++i) EXPECT_EQ(npy_float_at(c, fort.header, i), 0.5 * double(i) - 2.0);
    const NpyArray i64 = npz.read(npz.find("i64"));
    EXPECT_EQ(npy_number_at(i64.data, i64.header, 0), -2.0);
    const NpyArray be2 = npz.read(npz.find("be2"));
    EXPECT_EQ(npy_number_at(be2.data, be2.header, 0), -1.0);
    EXPECT_EQ(npz.read(npz.find("texts")).header.descr, "<U3");
    // and back: every member rewritten by declash, read by NumPy
    std::vector<NpzEntry> entries;
    for (std::size_t m = 0; m < npz.members().size(); ++m) {
      NpyArray a = npz.read(static_cast<int>(m));
      entries.push_back({npz.members()[m].key, a.header, std::move(a.data), npz.members()[m].compressed});
    }
    const std::string copy = dir.file(std::string("copy_") + name);
    std::ofstream(copy, std::ios::binary) << write_npz(entries);
    ASSERT_EQ(test::run_python(dir.file("npz.py"), script, {"read", copy}, &out), 0) << out;
  }
}

}  // namespace
}  // namespace declash::io

// check_netcdf: a netCDF classic header that does not fit its file is
// refused with the byte where it goes wrong, before libnetcdf would allocate
// what it declares; valid files pass (needs no libexodusii).
#include "hexframe/io/check_netcdf.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include "hexframe/util/error.h"
#include "support/bad_input.h"

namespace hexframe {
namespace {

// Appends big-endian 32-bit words.
void put(std::string& s, std::initializer_list<std::uint32_t> words) {
  for (std::uint32_t v : words)
    for (int k = 3; k >= 0; --k) s += static_cast<char>((v >> (8 * k)) & 0xFF);
}
void put_at(std::string& s, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) s[at + k] = static_cast<char>((v >> (8 * (3 - k))) & 0xFF);
}

// CDF-1: one dimension "n" = 2, one double variable "x"(n) with its 16
// bytes of data. Offsets: dimension name length at 16, length at 24,
// variable list at 36, x's entry at 44, its dimension id at 56, its begin at
// 76, data at 80..95.
std::string tiny_cdf1() {
  std::string s("CDF\x01", 4);
  put(s, {0});  // numrecs
  put(s, {0x0A, 1, 1});  // dim_list, one name of 1 byte
  s.append("n\0\0\0", 4);
  put(s, {2});  // its length
  put(s, {0, 0});  // no global attributes
  put(s, {0x0B, 1, 1});  // var_list, one name of 1 byte
  s.append("x\0\0\0", 4);
  put(s, {1, 0, 0, 0});  // rank 1, dimension 0, no attributes
  put(s, {6, 16, 80});  // double, vsize, begin
  s += std::string(16, '\0');
  return s;
}

std::string refusal(const std::string& bytes) {
  return test::error_message([&] { check_netcdf(bytes, "t.exo"); });
}

TEST(CheckNetcdf, ValidFilePassesAndEveryCutIsRefused) {
  const std::string s = tiny_cdf1();
  ASSERT_EQ(s.size(), 96u);
  EXPECT_EQ(refusal(s), "");
  const NetcdfHeader h = check_netcdf(s, "t.exo");
  EXPECT_EQ(h.dimensions, std::vector<std::string>{"n"});
  ASSERT_EQ(h.variables.size(), 1u);
  EXPECT_EQ(h.variables[0].name, "x");
  EXPECT_TRUE(h.variables[0].attributes.empty());
  for (std::size_t cut = 0; cut < s.size(); ++cut) {
    const std::string why = refusal(s.substr(0, cut));
    EXPECT_NE(why.find("t.exo:byte "), std::string::npos) << "cut at " << cut << ": '" << why << "'";
  }
}

TEST(CheckNetcdf, DeclaredLengthsBeyondTheFileAreRefusedWhereDeclared) {
  std::string s = tiny_cdf1();
  put_at(s, 16, 0x7FFFFFF0);  // a 2 GB dimension name
  EXPECT_NE(refusal(s).find("t.exo:byte 16: the netCDF header declares a dimension name of 2147483632 bytes"),
            std::string::npos)
      << refusal(s);
  s = tiny_cdf1();
  put_at(s, 56, 5);  // no dimension 5
  EXPECT_NE(refusal(s).find("t.exo:byte 56: a variable refers to netCDF dimension 5"), std::string::npos)
      << refusal(s);
  s = tiny_cdf1();
  put_at(s, 24, 1000);  // n = 1000: x needs 8000 bytes
  EXPECT_NE(refusal(s).find("t.exo:byte 44: a netCDF variable's data runs past the end"), std::string::npos)
      << refusal(s);
  s = tiny_cdf1();
  put_at(s, 76, 8);  // data inside the header
  EXPECT_NE(refusal(s).find("inside the netCDF header"), std::string::npos) << refusal(s);
  s = tiny_cdf1();
  put_at(s, 28, 0x0C);  // an attribute list where there is none
  put_at(s, 32, 0xFFFFFFFF);
  EXPECT_NE(refusal(s).find("t.exo:byte "), std::string::npos) << refusal(s);
}

TEST(CheckNetcdf, ForeignBytesAreRefusedAndNetcdf4IsLeftToTheLibrary) {
  EXPECT_NE(refusal("MeshVersionFormatted 2\n").find("t.exo:byte 0: not an Exodus II file"), std::string::npos);
  EXPECT_NE(refusal("CDF\x03").find("t.exo:byte 0:"), std::string::npos);
  EXPECT_EQ(refusal(std::string("\x89HDF\r\n\x1a\n", 8)), "");
}

}  // namespace
}  // namespace hexframe

// expect_damage_gives_error_or_mesh: a text reader survives every cut and
// random damage of a valid file.
//
// Feeds read(text, "cut") every prefix of `text`, then 3000 copies with three
// bytes replaced by characters that numbers and keywords are made of (seeded,
// so the cases are the same every run). Each call must either throw
// hexframe::Error or return a mesh whose hexes index existing vertices and
// which has one coordinate span per vertex; any other exception or a crash
// fails the test.
#pragma once

#include <gtest/gtest.h>

#include <random>
#include <string>

#include "hexframe/mesh/hex_mesh.h"
#include "hexframe/util/error.h"

namespace hexframe::test {

template <class Read>
void expect_damage_gives_error_or_mesh(const std::string& valid, Read read) {
  auto check = [&](const std::string& text) {
    try {
      const HexMesh m = read(text, "cut");
      for (const auto& hex : m.hexes)
        for (int v : hex) ASSERT_TRUE(v >= 0 && v < m.nverts());
      ASSERT_EQ(m.source->coord_spans.size(), m.points.size());
    } catch (const Error&) {
    }
  };
  for (std::size_t n = 0; n <= valid.size(); ++n) check(valid.substr(0, n));
  std::mt19937 rng(5);
  const std::string junk = "x-+.e9#\n\r \t0";
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = valid;
    for (int k = 0; k < 3; ++k) text[rng() % text.size()] = junk[rng() % junk.size()];
    check(text);
  }
}

}  // namespace hexframe::test

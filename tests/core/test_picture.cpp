// test_picture.cpp - the pictures' PNG files (image.h): no device needed.
#include "fluid/atomic_file.h"
#include "fluid/image.h"

#include "temp_dir.h"

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

using namespace fluid;

TEST_CASE("a picture survives a PNG round trip", "[image]") {
  test::TempDir dir;
  Image img;
  img.width = 7;
  img.height = 5;
  for (std::uint32_t y = 0; y < img.height; ++y)
    for (std::uint32_t x = 0; x < img.width; ++x)
      img.rgba.insert(img.rgba.end(), {static_cast<std::uint8_t>(30 * x), static_cast<std::uint8_t>(50 * y),
                                       static_cast<std::uint8_t>(x ^ y), static_cast<std::uint8_t>(255 - x)});
  const std::string path = dir.file("p.png");
  write_png(path, img);
  const Image back = read_png(path);
  CHECK(back.width == img.width);
  CHECK(back.height == img.height);
  CHECK(back.rgba == img.rgba);
  CHECK(back.pixel(3, 2)[0] == 90);
  CHECK(back.pixel(3, 2)[1] == 100);
  CHECK_FALSE(std::filesystem::exists(temp_path_for(path)));

  CHECK_THROWS_AS(write_png(dir.file("bad.png"), 4, 4, std::vector<std::uint8_t>(10)), std::invalid_argument);
  CHECK_THROWS_WITH(write_png(dir.file("no/such/dir.png"), img), Catch::Contains("no/such/dir.png"));
  CHECK_THROWS_WITH(read_png(dir.file("missing.png")), Catch::Contains("missing.png"));
  {
    std::ofstream f(dir.file("text.png"));
    f << "not a png at all";
  }
  CHECK_THROWS_WITH(read_png(dir.file("text.png")), Catch::Contains("not a PNG"));
  {
    // A truncated file: the signature, then nothing.
    const std::string full = [&] {
      std::ifstream f(path, std::ios::binary);
      return std::string(std::istreambuf_iterator<char>(f), {});
    }();
    std::ofstream f(dir.file("cut.png"), std::ios::binary);
    f.write(full.data(), 40);
  }
  CHECK_THROWS_WITH(read_png(dir.file("cut.png")), Catch::Contains("cut.png"));
}

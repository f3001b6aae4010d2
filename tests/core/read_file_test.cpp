// Reading files caerl did not write: regular files only, never blocking, never more allocated
// than the file holds; length fields checked against the bytes left.
#include "core/read_file.h"

#include <cstdint>
#include <limits>
#include <sys/stat.h>

#include <catch2/catch.hpp>

#include "core/binary_io.h"
#include "core/error.h"
#include "support/temp_dir.h"

using namespace caerl;
using caerl::test::TempDir;

TEST_CASE("read_file refuses FIFOs, devices and directories at once, and caps the size", "[unit][core]") {
  TempDir dir("read_file_test");
  const std::string fifo = dir.path() + "/fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  // a FIFO without a writer would block a plain open forever; /dev/zero never ends
  CHECK_THROWS_WITH(read_file(fifo, "checkpoint"),
                    "checkpoint " + fifo + ": not a regular file (a device, FIFO or socket)");
  CHECK_THROWS_WITH(read_file("/dev/zero", "checkpoint"),
                    "checkpoint /dev/zero: not a regular file (a device, FIFO or socket)");
  CHECK_THROWS_WITH(read_file(dir.path(), "x"), "x " + dir.path() + ": is a directory");
  CHECK_THROWS_WITH(read_file(dir.path() + "/none", "x"), "x " + dir.path() + "/none: no such file");
  CHECK_FALSE(read_file_if_exists(dir.path() + "/none", "x").has_value());
  const std::string f = dir.write("f.txt", std::string(3000, 'a'));
  CHECK(read_file(f, "x") == std::string(3000, 'a'));
  CHECK_THROWS_WITH(read_file(f, "x", 1024), "x " + f + ": 2 KiB, larger than the 1 KiB such a file can be");
}

TEST_CASE("a length field longer than the bytes left is refused before anything is allocated", "[unit][core]") {
  for (const std::uint64_t n :
       {std::uint64_t{100}, std::numeric_limits<std::uint64_t>::max(), std::numeric_limits<std::uint64_t>::max() - 3}) {
    CAPTURE(n);
    BinaryWriter w;
    w.put(n);  // a string of n bytes, of which 4 follow
    const std::string data = w.str() + "abcd";
    BinaryReader r(data, "checkpoint x");
    CHECK_THROWS_WITH(r.get_string(), Catch::Contains("checkpoint x: a length field (" + std::to_string(n) +
                                                      " bytes) is longer than the 4 bytes left"));
  }
}

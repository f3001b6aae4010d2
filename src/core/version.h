// The source commit this binary was built from, for the record (run logs, `caerl --version`,
// benchmark headers): `git describe --always --dirty` at build time (cmake/version.cmake), e.g.
// "981c356" or "981c356-dirty"; "unknown" when the tree was not a git checkout.
#pragma once

namespace caerl {

const char* build_commit();

}  // namespace caerl

// Mathematical constants shared by the C++ cores (C++17 has no std::numbers).
#pragma once

namespace vmt {

// The 21 significant digits of the POSIX <math.h> constant, so it rounds to the same double.
inline constexpr double pi = 3.14159265358979323846;

}  // namespace vmt

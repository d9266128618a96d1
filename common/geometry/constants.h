#pragma once

namespace rayfarm {

// 2π rounded to float: a full turn, for angles drawn uniformly around an axis.
inline constexpr float kTwoPi = 6.28318530718f;

}  // namespace rayfarm

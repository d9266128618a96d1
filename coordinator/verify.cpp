#include "coordinator/verify.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "common/util/rng.h"

namespace rayfarm::coordinator {
namespace {

// Keeps the choice of verified tiles apart from every other use of the seed.
constexpr uint64_t kVerifyStream = 0x7665726966790001ULL;  // "verify", 1

bool SameBits(const std::vector<Color>& a, const std::vector<Color>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Color)) == 0);
}

}  // namespace

std::vector<bool> TilesToVerify(uint64_t seed, int tileCount, double fraction) {
    std::vector<bool> chosen(size_t(std::max(0, tileCount)), false);
    if (tileCount <= 0 || !(fraction > 0)) return chosen;
    const int count =
        std::min(tileCount, int(std::ceil(std::min(1.0, fraction) * double(tileCount))));
    // The `count` tiles of lowest hash: an exact count, unlike a coin per tile, so "--verify
    // 0.25" checks a quarter of the tiles of any render, however small.
    const uint64_t stream = util::HashCombine(util::Mix64(seed), kVerifyStream);
    std::vector<int> order(static_cast<size_t>(tileCount));
    std::iota(order.begin(), order.end(), 0);
    auto rank = [&](int tile) { return util::HashCombine(stream, uint64_t(tile)); };
    std::nth_element(order.begin(), order.begin() + (count - 1), order.end(),
                     [&](int a, int b) { return rank(a) != rank(b) ? rank(a) < rank(b) : a < b; });
    for (int i = 0; i < count; ++i) chosen[size_t(order[size_t(i)])] = true;
    return chosen;
}

bool SameTileBytes(const render::TileResult& a, const render::TileResult& b) {
    return a.tileIndex == b.tileIndex && a.rect == b.rect && a.rays.camera == b.rays.camera &&
           a.rays.shadow == b.rays.shadow && a.rays.reflection == b.rays.reflection &&
           a.rays.refraction == b.rays.refraction && SameBits(a.interiorPixels, b.interiorPixels) &&
           SameBits(a.borderPartials, b.borderPartials);
}

}  // namespace rayfarm::coordinator

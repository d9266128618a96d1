#pragma once

#include <atomic>
#include <string>
#include <thread>
#include <zmq.hpp>

#include "common/render/world.h"
#include "proto/rayfarm.pb.h"

namespace rayfarm::farmtest {

// How the forger lies.
enum class Lie {
    kNanPixel,         // a white tile with one NaN
    kMissingPixel,     // one interior pixel short
    kNegativePartial,  // a border partial below zero
    kTooManyCameraRays,
    kForgedBundleError,  // "nobody can load this scene", for tile -1: once aborted a render
    kForgedTileFailure,  // every job "fails"
    // Wrong but plausible: passes every check on its own, only a second opinion can tell.
    kWhiteTile,  // a white tile of the right shape and ray counts
    kOneUlpOff,  // the honest render (needs the World) with one value one ulp off
};

// The pid the forger claims in its hello, so a test can find it among the workers.
constexpr int kForgerPid = 999999;

// The hello of a peer a test runs in its own process: this build's protocol, build id and
// math variant (so the coordinator takes it for a real worker), one thread, `host` and `pid`.
proto::Envelope PeerHello(const std::string& host, int pid);

// A peer that speaks the farm protocol and lies: says hello (with this build's id, a perfect
// disguise), asks for two jobs and answers every one with `lie`, heartbeating until it is
// destroyed. `world` is the scene's, for kOneUlpOff.
class Forger {
public:
    Forger(const std::string& endpoint, Lie lie, const render::World* world = nullptr);
    ~Forger();
    int jobs() const { return jobs_; }

private:
    void Run(const std::string& endpoint, Lie lie);
    proto::Envelope Answer(const proto::TileJob& job, Lie lie) const;

    const render::World* world_;
    zmq::context_t context_;
    zmq::socket_t socket_;
    std::atomic<bool> stop_{false};
    std::atomic<int> jobs_{0};
    std::thread thread_;
};

}  // namespace rayfarm::farmtest

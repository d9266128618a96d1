#include "tests/security/forger.h"

#include <cmath>
#include <limits>

#include "common/farm/convert.h"
#include "common/farm/protocol.h"
#include "common/net/framing.h"
#include "common/render/filter.h"
#include "common/render/test_tile_result.h"
#include "common/render/tile_renderer.h"

namespace rayfarm::farmtest {
namespace {

// A white tile of exactly the right shape for `job`.
render::TileResult WhiteTile(const render::RenderSettings& settings, int tileIndex) {
    const render::Filter filter(settings.filter, settings.samplesPerAxis, settings.filterSigma);
    const render::FrameLayout layout(settings.width, settings.height, settings.tileSize, filter);
    return render::test::ResultOfShape(layout, tileIndex, Color(1.0f), Color(1.0f));
}

}  // namespace

Forger::Forger(const std::string& endpoint, Lie lie, const render::World* world)
    : world_(world),
      socket_(context_, zmq::socket_type::dealer),
      thread_([this, endpoint, lie] { Run(endpoint, lie); }) {}

Forger::~Forger() {
    stop_ = true;
    thread_.join();
}

proto::Envelope Forger::Answer(const proto::TileJob& job, Lie lie) const {
    const farm::TileKey key = farm::FromProto(job.key());
    if (lie == Lie::kForgedBundleError) {
        return farm::TileFailedMessage(farm::TileKey{key.renderId, -1, 0},
                                       "no worker can load this scene", farm::TileFailure::kBundle);
    }
    if (lie == Lie::kForgedTileFailure) {
        return farm::TileFailedMessage(key, std::string(5000, 'x') + "\n\x1b[2J",
                                       farm::TileFailure::kTile);
    }
    Expected<render::RenderSettings> settings = farm::FromProto(job.settings());
    render::TileResult result;
    if (lie == Lie::kOneUlpOff && world_) {
        result = render::TileRenderer(*world_, *settings).Render(key.tileIndex);
        // The smallest lie there is: a pixel whose value is off by one unit in the last place.
        float& value = result.interiorPixels.empty() ? result.borderPartials.at(0).x
                                                     : result.interiorPixels.at(0).x;
        value = std::nextafter(value, 2.0f * value + 1.0f);
    } else {
        result = WhiteTile(*settings, key.tileIndex);
    }
    switch (lie) {
        case Lie::kNanPixel:
            result.interiorPixels.at(0).x = std::numeric_limits<float>::quiet_NaN();
            break;
        case Lie::kMissingPixel:
            result.interiorPixels.pop_back();
            break;
        case Lie::kNegativePartial:
            result.borderPartials.at(0).y = -1.0f;
            break;
        case Lie::kTooManyCameraRays:
            result.rays.camera += 1;
            break;
        default:
            break;
    }
    proto::Envelope envelope;
    farm::ToProto(result, key, envelope.mutable_tile_result());
    return envelope;
}

proto::Envelope PeerHello(const std::string& host, int pid) {
    proto::Envelope hello;
    hello.mutable_hello()->set_protocol_version(farm::kProtocolVersion);
    hello.mutable_hello()->set_build_id(farm::BuildId());
    hello.mutable_hello()->set_math_variant(farm::MathVariant());
    hello.mutable_hello()->set_host(host);
    hello.mutable_hello()->set_pid(pid);
    hello.mutable_hello()->set_threads(1);
    return hello;
}

void Forger::Run(const std::string& endpoint, Lie lie) {
    net::ConfigureSocket(socket_);
    socket_.connect(endpoint);
    net::Send(socket_, PeerHello("forger", kForgerPid), nullptr);  // a perfect disguise
    while (!stop_) {
        zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
        zmq::poll(&item, 1, std::chrono::milliseconds(50));
        net::Incoming in;
        while (net::Receive(socket_, &in, nullptr)) {
            if (!in.status.ok()) continue;
            if (in.envelope.has_welcome()) {
                proto::Envelope credit;
                credit.mutable_credit()->set_count(2);
                net::Send(socket_, credit, nullptr);
            } else if (in.envelope.has_tile_job()) {
                ++jobs_;
                net::Send(socket_, Answer(in.envelope.tile_job(), lie), nullptr);
            }
        }
        proto::Envelope beat;
        beat.mutable_heartbeat();
        net::Send(socket_, beat, nullptr);
    }
}

}  // namespace rayfarm::farmtest

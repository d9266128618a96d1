// rayfarm-bench-coordinator: the farm coordinator's ceiling. One peer speaks the worker
// protocol and answers every tile job at once with a result of the right shape, made before
// the run, so the coordinator is the only thing that limits the pace: what it measures is how
// many tile results a second one coordinator accepts (check, assemble, deal again) and the
// coordinator's peak memory for the frame.
//   rayfarm-bench-coordinator [--width W --height H --tile T --runs R]
// The coordinator's loop runs in this process's main thread; its CPU time is that thread's
// (the replaying peer and libzmq's I/O threads are apart).
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include <CLI/CLI.hpp>

#include "common/farm/bundle.h"
#include "common/farm/convert.h"
#include "common/farm/protocol.h"
#include "common/net/framing.h"
#include "common/render/filter.h"
#include "common/render/test_tile_result.h"
#include "common/render/tile.h"
#include "common/util/log.h"
#include "coordinator/farm.h"

namespace rayfarm {
namespace {

using Clock = std::chrono::steady_clock;

constexpr char kScene[] = R"(camera { eye 0 1 4  look_at 0 0.5 0  up 0 1 0  fov 40 }
material red { kd 0.8 0.2 0.2  ks 0.3  phong 40 }
plane { point 0 0 0  normal 0 1 0 }
sphere { center 0 0.6 0  radius 0.6  material red }
light { center 2 4 3  radius 0.5  color 1 1 1  intensity 1 }
)";

// A tile of the right shape with plausible values: what a worker would send for it. Tiles of
// one shape class (interior, an edge, a corner) differ only in their rectangle.
render::TileResult ShapedResult(const render::FrameLayout& layout, int tileIndex) {
    render::TileResult result =
        render::test::ResultOfShape(layout, tileIndex, Color(0.5f), Color(0.25f));
    result.rays.shadow = result.rays.camera;
    return result;
}

// The replaying peer: hello, all the credit a worker may hold, and an answer to every job as
// soon as it arrives.
class ReplayPeer {
public:
    ReplayPeer(const std::string& endpoint, const render::FrameLayout& layout)
        : layout_(layout), socket_(context_, zmq::socket_type::dealer) {
        thread_ = std::thread([this, endpoint] { Run(endpoint); });
    }
    ~ReplayPeer() { Stop(); }
    void Stop() {
        stop_ = true;
        if (thread_.joinable()) thread_.join();
    }
    // From the first job received to the Release: the coordinator's pace alone. After Stop().
    double DealingSeconds() const { return std::chrono::duration<double>(end_ - start_).count(); }
    int answered() const { return answered_; }

private:
    void Run(const std::string& endpoint) {
        net::ConfigureSocket(socket_);
        socket_.connect(endpoint);
        proto::Envelope hello;
        hello.mutable_hello()->set_protocol_version(farm::kProtocolVersion);
        hello.mutable_hello()->set_build_id(farm::BuildId());
        hello.mutable_hello()->set_math_variant(farm::MathVariant());
        hello.mutable_hello()->set_host("replay");
        hello.mutable_hello()->set_pid(1);
        hello.mutable_hello()->set_threads(64);
        net::Send(socket_, hello, nullptr);
        auto lastBeat = Clock::now();
        proto::Envelope answer;
        while (!stop_) {
            zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
            zmq::poll(&item, 1, std::chrono::milliseconds(20));
            net::Incoming in;
            while (net::Receive(socket_, &in, nullptr)) {
                if (!in.status.ok()) continue;
                if (in.envelope.has_welcome()) {
                    proto::Envelope credit;
                    credit.mutable_credit()->set_count(128);
                    net::Send(socket_, credit, nullptr);
                } else if (in.envelope.has_tile_job()) {
                    if (answered_ == 0) start_ = Clock::now();
                    const farm::TileKey key = farm::FromProto(in.envelope.tile_job().key());
                    farm::ToProto(ResultFor(key.tileIndex), key, answer.mutable_tile_result());
                    net::Send(socket_, answer, nullptr);
                    ++answered_;
                } else if (in.envelope.has_release()) {
                    end_ = Clock::now();
                }
            }
            if (Clock::now() - lastBeat > std::chrono::milliseconds(200)) {
                proto::Envelope beat;
                beat.mutable_heartbeat();
                net::Send(socket_, beat, nullptr);
                lastBeat = Clock::now();
            }
        }
    }

    // Tiles of one shape class (by which frame edges they touch) have results of one shape:
    // one is made per class and moved to the tile asked for, so that the peer's own memory
    // stays out of the coordinator's figure.
    const render::TileResult& ResultFor(int tileIndex) {
        const int tx = tileIndex % layout_.tilesX(), ty = tileIndex / layout_.tilesX();
        const int shape = (tx == 0) | (tx == layout_.tilesX() - 1) << 1 | (ty == 0) << 2 |
                          (ty == layout_.tilesY() - 1) << 3;
        auto it = byShape_.find(shape);
        if (it == byShape_.end())
            it = byShape_.emplace(shape, ShapedResult(layout_, tileIndex)).first;
        render::TileResult& result = it->second;
        const render::TileRect rect = layout_.Tile(tileIndex);
        if (rect.width() != result.rect.width() || rect.height() != result.rect.height()) {
            result = ShapedResult(layout_, tileIndex);  // a last row or column cut short
        }
        result.tileIndex = tileIndex;
        result.rect = rect;
        return result;
    }

    render::FrameLayout layout_;
    std::map<int, render::TileResult> byShape_;
    zmq::context_t context_;
    zmq::socket_t socket_;
    std::atomic<bool> stop_{false};
    std::atomic<int> answered_{0};
    Clock::time_point start_{}, end_{};
    std::thread thread_;
};

double ThreadCpuSeconds() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// VmHWM of /proc/self/status, in MiB: the process's peak resident memory.
double PeakMiB() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line)) {
        if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
    }
    return 0;
}

double Median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

int Run(int argc, char** argv) {
    CLI::App app{"The farm coordinator's ceiling: tile results a second, and its peak memory"};
    int width = 4096, height = 2048, tile = 32, runs = 5;
    app.add_option("--width", width)->capture_default_str();
    app.add_option("--height", height)->capture_default_str();
    app.add_option("--tile", tile)->capture_default_str();
    app.add_option("--runs", runs)->capture_default_str()->check(CLI::Range(1, 50));
    CLI11_PARSE(app, argc, argv);
    util::InitLogging("warn");

    farm::SceneBundle bundle;
    bundle.mainFile = "ceiling.sdl";
    bundle.files[bundle.mainFile] = kScene;
    render::RenderSettings settings;
    settings.width = width;
    settings.height = height;
    settings.tileSize = tile;
    const render::Filter filter(settings.filter, settings.samplesPerAxis, settings.filterSigma);
    const render::FrameLayout layout(width, height, tile, filter);
    const std::string endpoint =
        "ipc:///tmp/rayfarm-bench-coordinator-" + std::to_string(::getpid()) + ".ipc";

    std::vector<double> rates, cpuPerTile;
    for (int run = 0; run < runs; ++run) {
        coordinator::FarmOptions options;
        options.listen = endpoint;
        options.progressBar = false;
        options.speculate = false;  // one peer: a backup copy would only go back to it
        options.workerTimeoutSeconds = 20;
        ReplayPeer peer(endpoint, layout);
        const double cpu0 = ThreadCpuSeconds();
        Expected<coordinator::FarmOutput> out =
            coordinator::RenderOnFarm(bundle, settings, options);
        const double cpu = ThreadCpuSeconds() - cpu0;
        if (!out.ok()) {
            std::fprintf(stderr, "rayfarm-bench-coordinator: %s\n", out.status().message().c_str());
            return 1;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the Release arrives
        peer.Stop();
        const double seconds = peer.DealingSeconds();
        rates.push_back(seconds > 0 ? layout.tileCount() / seconds : 0);
        cpuPerTile.push_back(1e6 * cpu / layout.tileCount());
        std::printf(
            "run %d: %d tiles in %.3f s from the first job to the release: %.0f results/s; "
            "coordinator thread %.3f s CPU\n",
            run + 1, layout.tileCount(), seconds, rates.back(), cpu);
    }
    const double frameMiB = double(width) * height * 3 * sizeof(float) / (1024.0 * 1024.0);
    std::printf(
        "%dx%d in %dx%d tiles of %d px, %dx%d samples: median %.0f tile results/s "
        "(min %.0f, max %.0f), %.1f us of coordinator CPU per tile; peak memory %.0f MiB "
        "(%.2fx the %.0f MiB float RGB frame; the replaying peer's results included)\n",
        width, height, layout.tilesX(), layout.tilesY(), tile, settings.samplesPerAxis,
        settings.samplesPerAxis, Median(rates), *std::min_element(rates.begin(), rates.end()),
        *std::max_element(rates.begin(), rates.end()), Median(cpuPerTile), PeakMiB(),
        PeakMiB() / frameMiB, frameMiB);
    return 0;
}

}  // namespace
}  // namespace rayfarm

// Exceptions (a failed allocation, a ZeroMQ error): caught here, with the reason.
int main(int argc, char** argv) {
    try {
        return rayfarm::Run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rayfarm-bench-coordinator: %s\n", e.what());
        return 1;
    }
}

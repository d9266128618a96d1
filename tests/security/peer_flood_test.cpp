// Floods of hostile peers against a coordinator in its own process (`rayfarm render --workers 1
// --listen ipc://…`), whose peak memory is read from /proc/PID/status (VmHWM) while it renders:
// 500 sockets that say hello and nothing more, 200 that finish the handshake and say nothing,
// raw connections that stop in the middle of a huge frame or of one just small enough, and
// 1,000 malformed messages. Each render finishes with the single-process image's bytes, and
// the peak stays within a bound of the same render unattacked; the numbers are printed
// (ctest -L security -V shows them). Endpoints are ipc:// in a private folder only.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <regex>
#include <thread>
#include <zmq.hpp>

#include "common/farm/convert.h"
#include "common/farm/message_size.h"
#include "common/farm/protocol.h"
#include "common/net/framing.h"
#include "common/util/sanitizer.h"
#include "common/util/stopwatch.h"
#include "tests/farm_test_util.h"

namespace rayfarm::farmtest {
namespace {

std::string RayfarmBinary() { return std::string(RAYFARM_BIN_DIR) + "/rayfarm"; }
// util-linux's, in every Debian: runs a program under the resource limits it is given.
constexpr const char* kPrlimit = "/usr/bin/prlimit";

// Under ThreadSanitizer (make tsan) each byte the coordinator touches has shadow memory beside
// it, several times its size, so its peak measures TSan rather than the bound; the floods still
// run there, for the races, and the image must still be the same.
#ifdef RAYFARM_THREAD_SANITIZER
constexpr bool kPeakMemoryIsTheProgram = false;
#else
constexpr bool kPeakMemoryIsTheProgram = true;
#endif

// The render every test attacks: slow enough (a delay after each tile) that the floods hit it
// mid-render and the 5 s hello deadline passes during it.
std::vector<std::string> RenderArgs(const std::string& output) {
    return {"render", ScenePath(), "-o",     output, "--width", "96", "--height", "72",
            "--spp",  "2",         "--seed", "7",    "--tile",  "8",  "-q"};
}

uint64_t PeakKiB(pid_t pid) {
    std::ifstream status("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    while (std::getline(status, line)) {
        if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6));
    }
    return 0;
}

// A port of 127.0.0.1 that was free a moment ago (the kernel's choice).
int FreeTcpPort() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof address;
    int port = 0;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0 &&
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0) {
        port = ntohs(address.sin_port);
    }
    ::close(fd);
    return port;
}

// Whether something listens on `port` of 127.0.0.1.
bool Accepts(int port) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    address.sin_port = htons(uint16_t(port));
    const bool accepted = ::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
    ::close(fd);
    return accepted;
}

// What a hostile peer sends: hello or not, then nothing, junk, or absurd results.
proto::Envelope Hello(int pid) {
    proto::Envelope hello;
    hello.mutable_hello()->set_protocol_version(farm::kProtocolVersion);
    hello.mutable_hello()->set_build_id(farm::BuildId());
    hello.mutable_hello()->set_math_variant(farm::MathVariant());
    hello.mutable_hello()->set_host("flood");
    hello.mutable_hello()->set_pid(pid);
    hello.mutable_hello()->set_threads(1);
    return hello;
}

// `count` libzmq peers, each saying hello (as pids from `firstPid` on) and then nothing until
// `over`; they reconnect when cut, as any libzmq peer does, but never say hello again.
void SayHelloAndNothingMore(const std::string& endpoint, int count, int firstPid,
                            const std::atomic<bool>& over) {
    zmq::context_t context;
    context.set(zmq::ctxopt::max_sockets, 4096);
    std::vector<zmq::socket_t> sockets;
    for (int i = 0; i < count && !over; ++i) {
        sockets.emplace_back(context, zmq::socket_type::dealer);
        net::ConfigureSocket(sockets.back());
        sockets.back().connect(endpoint);
        (void)net::Send(sockets.back(), Hello(firstPid + i), nullptr);
    }
    while (!over) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

// A ZMTP 3.0 peer (NULL mechanism, a DEALER) on the coordinator's ipc:// socket, written byte by
// byte so that it can do what no libzmq peer does: stop in the middle of a frame.
class RawZmtpPeer {
public:
    explicit RawZmtpPeer(const std::string& socketPath) : fd_(::socket(AF_UNIX, SOCK_STREAM, 0)) {
        sockaddr_un address{};
        address.sun_family = AF_UNIX;
        std::snprintf(address.sun_path, sizeof address.sun_path, "%s", socketPath.c_str());
        // Writes wait at most this long at a time, so that `over` is seen.
        const timeval patience{0, 200 * 1000};
        setsockopt(fd_, SOL_SOCKET, SO_SNDTIMEO, &patience, sizeof patience);
        connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
    }
    ~RawZmtpPeer() { ::close(fd_); }
    RawZmtpPeer(const RawZmtpPeer&) = delete;
    RawZmtpPeer& operator=(const RawZmtpPeer&) = delete;

    // The greeting (signature, version 3.0, NULL, not a server) and the READY command, in step
    // with the coordinator's as a libzmq peer does it (libzmq 4.3 drops a peer whose READY comes
    // before its own).
    bool Handshake(const std::atomic<bool>& over) {
        std::string greeting(64, '\0');
        greeting[0] = '\xff';
        greeting[9] = '\x7f';
        greeting[10] = 3;
        greeting.replace(12, 4, "NULL");
        const std::string property =
            std::string("\x0bSocket-Type") + std::string("\0\0\0\6", 4) + "DEALER";
        const std::string body = "\x05READY" + property;
        const std::string ready = std::string("\x04") + char(body.size()) + body;
        if (!connected_ || !Write(greeting.substr(0, 10), over) || !ReadAtLeast(10, over)) {
            return false;
        }
        if (!Write(greeting.substr(10, 2), over) || !ReadAtLeast(64, over)) return false;
        // Its READY: a short command, flags and size after its greeting.
        if (!Write(greeting.substr(12), over) || !ReadAtLeast(66, over)) return false;
        if (!ReadAtLeast(66 + size_t(uint8_t(received_[65])), over)) return false;
        return Write(ready, over);
    }
    bool SendMessage(const std::string& bytes, const std::atomic<bool>& over) {
        return Write(FrameHeader(bytes.size()) + bytes, over);
    }
    // Announces a frame of `announced` bytes and sends the first `sent` of them. False once the
    // coordinator has cut the connection.
    bool StartFrame(uint64_t announced, uint64_t sent, const std::atomic<bool>& over) {
        if (!Write(FrameHeader(announced), over)) return false;
        const std::string chunk(1 << 20, 'x');
        for (uint64_t done = 0; done < sent;) {
            const size_t n = size_t(std::min<uint64_t>(chunk.size(), sent - done));
            if (!Write(chunk.substr(0, n), over)) return false;
            done += n;
        }
        return true;
    }
    // Whether the coordinator has hung up (what it sent is read and dropped).
    bool Cut() {
        char bytes[4096];
        while (!cut_) {
            pollfd p{fd_, POLLIN, 0};
            if (::poll(&p, 1, 0) <= 0) break;
            const ssize_t n = ::recv(fd_, bytes, sizeof bytes, MSG_DONTWAIT);
            if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) cut_ = true;
            if (n < 0) break;
        }
        return cut_;
    }

private:
    // Reads until `size` bytes have come in all; false when the coordinator hung up or is
    // still silent after a long while.
    bool ReadAtLeast(size_t size, const std::atomic<bool>& over) {
        char bytes[256];
        for (int turn = 0; received_.size() < size && turn < 300 && !over; ++turn) {
            pollfd p{fd_, POLLIN, 0};
            if (::poll(&p, 1, 100) <= 0) continue;
            const ssize_t n = ::recv(fd_, bytes, sizeof bytes, MSG_DONTWAIT);
            if (n > 0) received_.append(bytes, size_t(n));
            if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
                cut_ = true;
                return false;
            }
        }
        return received_.size() >= size;
    }
    static std::string FrameHeader(uint64_t size) {
        if (size < 256) return std::string(1, '\0') + char(size);
        std::string header(1, '\x02');  // a long frame, the last of its message
        for (int shift = 56; shift >= 0; shift -= 8) header += char((size >> shift) & 0xff);
        return header;
    }
    bool Write(const std::string& bytes, const std::atomic<bool>& over) {
        for (size_t done = 0; done < bytes.size() && !cut_;) {
            const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
            if (n > 0) {
                done += size_t(n);
            } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
                if (over) return false;
            } else {
                cut_ = true;
            }
        }
        return !cut_;
    }

    int fd_;
    bool connected_ = false;
    bool cut_ = false;
    std::string received_;  // the coordinator's greeting and READY
};

// What the coordinator's last line about its gate says (see Coordinator::ReportGate).
struct GateCounts {
    uint64_t accepted = 0, introduced = 0, closedSilent = 0, closedExcess = 0;
};
std::optional<GateCounts> ReadGateLine(const std::string& log) {
    static const std::regex line(
        "(\\d+) connections, (\\d+) said hello; closed (\\d+) that said nothing for \\d+ s and "
        "(\\d+) beyond");
    std::smatch m;
    if (!std::regex_search(log, m, line)) return std::nullopt;
    return GateCounts{std::stoull(m[1]), std::stoull(m[2]), std::stoull(m[3]), std::stoull(m[4])};
}

// Polls `peers` until all are cut or `over`; returns how many were cut.
int WaitForCuts(std::vector<std::unique_ptr<RawZmtpPeer>>& peers, const std::atomic<bool>& over) {
    while (true) {
        int cut = 0;
        for (auto& peer : peers) cut += peer->Cut() ? 1 : 0;
        if (cut == int(peers.size()) || over) return cut;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
}

struct Attacked {
    int exitStatus = -1;
    uint64_t peakKiB = 0;
    double seconds = 0;
    std::string log;
};

class PeerFloodTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        // 500 sockets here and 500 connections there: more descriptors than the usual 1,024.
        rlimit files{};
        getrlimit(RLIMIT_NOFILE, &files);
        files.rlim_cur = std::min<rlim_t>(files.rlim_max, 8192);
        setrlimit(RLIMIT_NOFILE, &files);
        dir_ = new TempDir;
        reference_ = dir_->path() + "/reference.png";
        ChildProcess single(RayfarmBinary(), RenderArgs(reference_));
        const std::optional<int> status = single.Wait(120);
        ASSERT_TRUE(status && WIFEXITED(*status) && WEXITSTATUS(*status) == 0);
        unattacked_ = new Attacked(RenderUnder(nullptr, "unattacked"));
    }
    static void TearDownTestSuite() {
        delete unattacked_;
        delete dir_;
    }

    // Runs the farm render with `attack` against its endpoint on another thread (it must stop
    // when `over` turns true), reading the coordinator's peak memory until it exits.
    // With `fileLimit`, the coordinator runs under that RLIMIT_NOFILE, soft and hard (prlimit);
    // with `tcpPort`, it listens on that port of 127.0.0.1 (--insecure) instead of ipc://.
    static Attacked RenderUnder(
        const std::function<void(const std::string&, const std::atomic<bool>&)>& attack,
        const std::string& name, size_t fileLimit = 0, int tcpPort = 0) {
        const std::string socketPath = dir_->path() + "/" + name + ".ipc";
        const std::string endpoint =
            tcpPort > 0 ? "tcp://127.0.0.1:" + std::to_string(tcpPort) : "ipc://" + socketPath;
        const std::string output = dir_->path() + "/" + name + ".png";
        const std::string logPath = dir_->path() + "/" + name + ".log";
        std::vector<std::string> args = {"--log-level", "warn"};
        for (const std::string& a : RenderArgs(output)) args.push_back(a);
        const std::vector<std::string> farm = {
            "--workers",        "1", "--listen", endpoint, "--test-worker-delay-ms", "40",
            "--worker-timeout", "60"};
        args.insert(args.end(), farm.begin(), farm.end());
        if (tcpPort > 0) args.push_back("--insecure");
        std::string program = RayfarmBinary();
        if (fileLimit > 0) {
            const std::string limit = std::to_string(fileLimit);
            args.insert(args.begin(), {"--nofile=" + limit + ":" + limit, "--", program});
            program = kPrlimit;
        }
        util::Stopwatch clock;
        ChildProcess coordinator(program, args, logPath);
        while (!(tcpPort > 0 ? Accepts(tcpPort) : std::filesystem::exists(socketPath)) &&
               clock.Seconds() < 30) {
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        std::atomic<bool> over{false};
        std::thread attacker;
        if (attack) attacker = std::thread([&] { attack(endpoint, over); });
        Attacked result;
        std::optional<int> status;
        while (!(status = coordinator.Wait(0.01)) && clock.Seconds() < 240) {
            result.peakKiB = std::max(result.peakKiB, PeakKiB(coordinator.pid()));
        }
        over = true;
        if (attacker.joinable()) attacker.join();
        result.seconds = clock.Seconds();
        result.exitStatus = status && WIFEXITED(*status) ? WEXITSTATUS(*status) : -1;
        result.log = ReadFile(logPath);
        if (result.exitStatus == 0) {
            ChildProcess compare(RayfarmBinary(), {"compare", reference_, output});
            const std::optional<int> same = compare.Wait(60);
            if (!(same && WIFEXITED(*same) && WEXITSTATUS(*same) == 0)) result.exitStatus = 100;
        }
        std::printf("[ numbers  ] %-34s coordinator VmHWM %6.1f MiB, render %5.2f s\n",
                    name.c_str(), double(result.peakKiB) / 1024, result.seconds);
        if (const std::optional<GateCounts> gate = ReadGateLine(result.log)) {
            std::printf(
                "[ numbers  ] %-34s %llu connections, %llu said hello, %llu closed silent, "
                "%llu closed beyond the bound\n",
                "", static_cast<unsigned long long>(gate->accepted),
                static_cast<unsigned long long>(gate->introduced),
                static_cast<unsigned long long>(gate->closedSilent),
                static_cast<unsigned long long>(gate->closedExcess));
        }
        return result;
    }

    static void ExpectSurvived(const Attacked& attacked, uint64_t extraMiB) {
        EXPECT_EQ(attacked.exitStatus, 0) << "100: the image differs\n" << attacked.log;
        if (!kPeakMemoryIsTheProgram) return;
        EXPECT_LT(attacked.peakKiB, unattacked_->peakKiB + extraMiB * 1024)
            << "unattacked: " << unattacked_->peakKiB << " KiB\n"
            << attacked.log;
    }

    static TempDir* dir_;
    static std::string reference_;
    static Attacked* unattacked_;
};
TempDir* PeerFloodTest::dir_ = nullptr;
std::string PeerFloodTest::reference_;
Attacked* PeerFloodTest::unattacked_ = nullptr;

TEST_F(PeerFloodTest, FiveHundredSocketsThatSayHelloAndNothingMore) {
    const Attacked attacked = RenderUnder(
        [](const std::string& endpoint, const std::atomic<bool>& over) {
            SayHelloAndNothingMore(endpoint, 500, 100000, over);
        },
        "500 hello-only sockets");
    ExpectSurvived(attacked, 64);
}

// The file table is what a flood of connections exhausts. Under a limit of 192 descriptors the
// coordinator keeps 107 for workers (coordinator/file_budget.h): the other hellos of 300 are
// refused, and their connections closed within seconds, while the render goes on. Over TCP:
// libzmq 4.3.4 aborts when an ipc:// accept finds the file table full (file_budget.h), and an
// ipc:// endpoint is open to this user's own processes only.
TEST_F(PeerFloodTest, ThreeHundredHellosUnderALimitOf192OpenFiles) {
    const Attacked attacked = RenderUnder(
        [](const std::string& endpoint, const std::atomic<bool>& over) {
            SayHelloAndNothingMore(endpoint, 300, 200000, over);
        },
        "300 hellos, 192 open files", 192, FreeTcpPort());
    ExpectSurvived(attacked, 64);
    static const std::regex refused("refused (\\d+) hellos beyond the 107 workers that 192 open");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(attacked.log, m, refused)) << attacked.log;
    // Fewer than the 193 beyond the bound when slow peers' hellos come after silent ones were
    // declared dead (5 s) and their connections closed, which frees room.
    EXPECT_GT(std::stoull(m[1]), 0u) << attacked.log;
    std::printf("[ numbers  ] %-34s %s hellos refused as the farm was full\n", "",
                m[1].str().c_str());
}

// They finish the ZMTP handshake (libzmq does it) and never say hello; they reconnect when
// closed, as any libzmq peer does. The coordinator keeps at most 64 waiting, each at most 5 s.
TEST_F(PeerFloodTest, TwoHundredSocketsThatNeverSayHello) {
    const Attacked attacked = RenderUnder(
        [](const std::string& endpoint, const std::atomic<bool>& over) {
            zmq::context_t context;
            context.set(zmq::ctxopt::max_sockets, 4096);
            std::vector<zmq::socket_t> sockets;
            for (int i = 0; i < 200; ++i) {
                sockets.emplace_back(context, zmq::socket_type::dealer);
                net::ConfigureSocket(sockets.back());
                sockets.back().connect(endpoint);
            }
            while (!over) std::this_thread::sleep_for(std::chrono::milliseconds(20));
        },
        "200 silent sockets");
    ExpectSurvived(attacked, 32);
    EXPECT_NE(attacked.log.find("that said nothing"), std::string::npos) << attacked.log;
}

// The attack: connections that announce a frame of nearly a gigabyte (the old cap),
// send 64 MiB of it and stall, some before a hello and some after. No honest worker message
// is that big, so the coordinator cuts each at the frame's header, before reading a byte of it.
TEST_F(PeerFloodTest, ConnectionsStalledInAHugeFrameAreCutAtItsHeader) {
    std::atomic<int> cut{0};
    const Attacked attacked = RenderUnder(
        [&cut](const std::string& endpoint, const std::atomic<bool>& over) {
            const std::string path = endpoint.substr(std::strlen("ipc://"));
            std::vector<std::unique_ptr<RawZmtpPeer>> peers;
            for (int i = 0; i < 6 && !over; ++i) {
                peers.push_back(std::make_unique<RawZmtpPeer>(path));
                RawZmtpPeer& peer = *peers.back();
                if (!peer.Handshake(over)) continue;
                if (i % 2 == 1) peer.SendMessage(Hello(300000 + i).SerializeAsString(), over);
                peer.StartFrame((uint64_t(1) << 30) - 1, uint64_t(64) << 20, over);
            }
            cut = WaitForCuts(peers, over);
            while (!over) std::this_thread::sleep_for(std::chrono::milliseconds(20));
        },
        "6 stalled in a 1 GiB frame");
    ExpectSurvived(attacked, 32);
    EXPECT_EQ(cut.load(), 6) << "every oversized frame's connection is cut";
}

// Frames small enough to be a result (32 KiB), stalled one byte short, on 300 connections
// that never say hello: each may hold its frame, but at most 64 wait at once past their first
// second (256 at all) and none longer than the hello deadline, so the coordinator holds a few
// megabytes at most.
TEST_F(PeerFloodTest, HundredsStalledJustUnderTheCapAreBoundedByTheGate) {
    constexpr uint64_t frame = farm::kWorkerMessageOverheadBytes / 2;
    const Attacked attacked = RenderUnder(
        [](const std::string& endpoint, const std::atomic<bool>& over) {
            const std::string path = endpoint.substr(std::strlen("ipc://"));
            std::vector<std::unique_ptr<RawZmtpPeer>> peers;
            for (int i = 0; i < 300 && !over; ++i) {
                peers.push_back(std::make_unique<RawZmtpPeer>(path));
                if (peers.back()->Handshake(over)) peers.back()->StartFrame(frame, frame - 1, over);
            }
            (void)WaitForCuts(peers, over);
        },
        "300 stalled just under the cap");
    ExpectSurvived(attacked, 32);
    const std::optional<GateCounts> gate = ReadGateLine(attacked.log);
    ASSERT_TRUE(gate) << attacked.log;
    // Everything accepted was introduced (the local worker), closed by the gate, or is among
    // those that may wait (256 at most, whatever their age); these peers never leave by
    // themselves.
    EXPECT_GE(gate->closedSilent + gate->closedExcess + 256 + gate->introduced, gate->accepted)
        << attacked.log;
    EXPECT_GT(gate->closedExcess + gate->closedSilent, 0u) << attacked.log;
}

// Random bytes, truncated and oversized envelopes, results for tiles out of range or of
// another render, from peers that said hello and peers that did not.
TEST_F(PeerFloodTest, AThousandMalformedMessagesDuringARender) {
    const Attacked attacked = RenderUnder(
        [](const std::string& endpoint, const std::atomic<bool>& over) {
            zmq::context_t context;
            std::vector<zmq::socket_t> sockets;
            for (int i = 0; i < 10; ++i) {
                sockets.emplace_back(context, zmq::socket_type::dealer);
                net::ConfigureSocket(sockets.back());
                sockets.back().connect(endpoint);
                if (i % 2 == 0) (void)net::Send(sockets.back(), Hello(200000 + i), nullptr);
            }
            proto::Envelope absurd;
            absurd.mutable_tile_result()->mutable_key()->set_render_id(12345);
            absurd.mutable_tile_result()->mutable_key()->set_tile_index(1 << 30);
            absurd.mutable_tile_result()->set_interior_pixels(std::string(1200, '\x7f'));
            const std::string valid = absurd.SerializeAsString();
            std::mt19937 random(14);
            for (int m = 0; m < 1000 && !over; ++m) {
                zmq::socket_t& socket = sockets[size_t(m) % sockets.size()];
                std::string bytes;
                switch (m % 5) {
                    case 0:  // random bytes
                        bytes.resize(1 + random() % 300);
                        for (char& c : bytes) c = char(random());
                        break;
                    case 1:  // a truncated envelope
                        bytes = valid.substr(0, 1 + random() % (valid.size() - 1));
                        break;
                    case 2:  // well-formed, absurd
                        bytes = valid;
                        break;
                    case 3:  // an envelope with no body
                        bytes = "";
                        break;
                    default:  // bigger than any result of this render: the connection is cut
                        bytes = m % 50 == 4 ? std::string(4 << 20, 'x') : valid;
                        break;
                }
                (void)socket.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
            }
            while (!over) std::this_thread::sleep_for(std::chrono::milliseconds(20));
        },
        "1000 malformed messages");
    ExpectSurvived(attacked, 32);
}

}  // namespace
}  // namespace rayfarm::farmtest

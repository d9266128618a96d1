#include "common/net/connection_gate.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/net/curve_sockets.h"
#include "common/net/framing.h"
#include "common/net/zap_authenticator.h"

namespace rayfarm::net {
namespace {

namespace fs = std::filesystem;

// Waits are bounded by this, never asserted against: the machine may be loaded.
constexpr int kPatienceMs = 5000;

// A plain TCP connection that never speaks ZMTP: the silent peer at its simplest (under CURVE:
// one stuck before its handshake).
class RawConnection {
public:
    explicit RawConnection(int port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
        sockaddr_in address{};
        address.sin_family = AF_INET;
        address.sin_port = htons(uint16_t(port));
        address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
    }
    ~RawConnection() { ::close(fd_); }
    RawConnection(const RawConnection&) = delete;
    RawConnection& operator=(const RawConnection&) = delete;
    bool connected() const { return connected_; }
    // Whether the other side hung up within `ms` (what it sent first, its greeting, is read and
    // dropped).
    bool ClosedWithin(int ms) {
        const auto end = Clock::now() + std::chrono::milliseconds(ms);
        char bytes[256];
        while (Clock::now() < end) {
            pollfd p{fd_, POLLIN, 0};
            if (::poll(&p, 1, 20) <= 0) continue;
            const ssize_t n = ::read(fd_, bytes, sizeof bytes);
            if (n <= 0) return true;
        }
        return false;
    }

private:
    int fd_;
    bool connected_ = false;
};

proto::Envelope Hello(const std::string& host) {
    proto::Envelope hello;
    hello.mutable_hello()->set_host(host);
    return hello;
}

proto::Envelope Heartbeat() {
    proto::Envelope beat;
    beat.mutable_heartbeat();
    return beat;
}

class ConnectionGateTest : public ::testing::Test {
protected:
    ~ConnectionGateTest() override {
        gate_.reset();
        router_.close();
        if (!allowList_.empty()) fs::remove_all(allowList_);
    }

    // The gate on a ROUTER bound to an ephemeral port; a CURVE server vetted by an allow-list
    // of `curveClients` when given.
    void StartGate(GateRules rules, const std::vector<const CurveKeyPair*>& curveClients = {}) {
        gate_.emplace(context_, router_, rules);
        ConfigureSocket(router_);
        if (!curveClients.empty()) {
            allowList_ = fs::temp_directory_path() /
                         ("rayfarm_gate_" + std::to_string(::getpid()) + "_" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name());
            fs::remove_all(allowList_);
            fs::create_directories(allowList_);
            int n = 0;
            for (const CurveKeyPair* client : curveClients) {
                std::ofstream(allowList_ / ("client" + std::to_string(n++) + ".pub"))
                    << client->publicKey.z85() << "\n";
            }
            Expected<std::unique_ptr<ZapAuthenticator>> started =
                ZapAuthenticator::Start(context_, allowList_.string());
            ASSERT_TRUE(started.ok()) << started.status().message();
            authenticator_ = std::move(*started);
            MakeCurveServer(router_, serverKeys_);
        }
        router_.bind("tcp://127.0.0.1:*");
        endpoint_ = router_.get(zmq::sockopt::last_endpoint);
        port_ = std::stoi(endpoint_.substr(endpoint_.rfind(':') + 1));
    }

    zmq::socket_t Dealer(const CurveKeyPair* curve = nullptr) {
        zmq::socket_t dealer(context_, zmq::socket_type::dealer);
        ConfigureSocket(dealer);
        if (curve) MakeCurveClient(dealer, *curve, serverKeys_.publicKey);
        dealer.connect(endpoint_);
        return dealer;
    }

    // Turns of the owner's loop for `ms` (or until `wanted` messages came): messages read (a
    // hello introduces its connection), then the gate updated, as the coordinator does.
    // Returns the messages read; the last one's sender is in lastPeer_.
    int Serve(int ms, int wanted = -1) {
        int messages = 0;
        const auto end = Clock::now() + std::chrono::milliseconds(ms);
        while (Clock::now() < end && messages != wanted) {
            zmq::pollitem_t item{router_.handle(), 0, ZMQ_POLLIN, 0};
            zmq::poll(&item, 1, std::chrono::milliseconds(10));
            Incoming in;
            while (ReceiveFrom(router_, &in, nullptr)) {
                if (gate_->Closed(in.sourceFd, Clock::now())) continue;
                ++messages;
                lastPeer_ = in.peer;
                lastFd_ = in.sourceFd;
                EXPECT_GE(in.sourceFd, 0);
                if (in.status.ok() && in.envelope.has_hello()) {
                    gate_->Introduced(in.sourceFd, Clock::now());
                }
            }
            gate_->Update(Clock::now());
        }
        return messages;
    }

    // Runs the owner's loop on another thread while `observe` watches from this one.
    void ServeWhile(const std::function<void()>& observe) {
        std::atomic<bool> done{false};
        std::thread loop([&] {
            const auto end = Clock::now() + std::chrono::milliseconds(2 * kPatienceMs);
            while (!done && Clock::now() < end) Serve(20);
        });
        observe();
        done = true;
        loop.join();
    }

    zmq::context_t context_;
    CurveKeyPair serverKeys_{*GenerateCurveKeyPair()};
    fs::path allowList_;
    std::unique_ptr<ZapAuthenticator> authenticator_;  // outlives router_, as CURVE needs
    zmq::socket_t router_{context_, zmq::socket_type::router};
    std::optional<ConnectionGate> gate_;
    std::string endpoint_;
    int port_ = 0;
    std::string lastPeer_;
    int lastFd_ = -1;
};

TEST_F(ConnectionGateTest, ASilentConnectionIsClosedAfterTheDeadline) {
    StartGate({/*introduceWithinSeconds=*/0.3, /*maxWaiting=*/8});
    RawConnection silent(port_);
    ASSERT_TRUE(silent.connected());
    ServeWhile([&] { EXPECT_TRUE(silent.ClosedWithin(kPatienceMs)); });
    EXPECT_EQ(gate_->counters().closedSilent, 1u);
    EXPECT_EQ(gate_->waiting(), 0u);
}

TEST_F(ConnectionGateTest, AConnectionThatSaysHelloStays) {
    StartGate({/*introduceWithinSeconds=*/0.3, /*maxWaiting=*/8});
    zmq::socket_t dealer = Dealer();
    ASSERT_TRUE(Send(dealer, Hello("test"), nullptr));
    ASSERT_EQ(Serve(kPatienceMs, 1), 1);
    const std::string peer = lastPeer_;
    EXPECT_EQ(gate_->counters().introduced, 1u);
    Serve(1000);  // well past the deadline
    ASSERT_TRUE(Send(dealer, Heartbeat(), nullptr));
    ASSERT_EQ(Serve(kPatienceMs, 1), 1) << "the introduced connection still delivers";
    EXPECT_EQ(lastPeer_, peer) << "on the same connection: it was never cut";
    EXPECT_EQ(gate_->counters().closedSilent, 0u);
    EXPECT_EQ(gate_->counters().accepted, 1u);
}

// A peer the owner is done with holds no descriptor: its connection is closed (its libzmq
// reconnects, and the next message comes on a new connection, as a new peer).
TEST_F(ConnectionGateTest, HangUpClosesAnIntroducedConnection) {
    StartGate({/*introduceWithinSeconds=*/300, /*maxWaiting=*/8});
    zmq::socket_t dealer = Dealer();
    ASSERT_TRUE(Send(dealer, Hello("test"), nullptr));
    ASSERT_EQ(Serve(kPatienceMs, 1), 1);
    const std::string peer = lastPeer_;
    gate_->HangUp(lastFd_, Clock::now());
    EXPECT_EQ(gate_->counters().hungUp, 1u);
    gate_->HangUp(lastFd_, Clock::now());  // once only
    EXPECT_EQ(gate_->counters().hungUp, 1u);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // libzmq reconnects
    ASSERT_TRUE(Send(dealer, Heartbeat(), nullptr));
    ASSERT_EQ(Serve(kPatienceMs, 1), 1);
    EXPECT_NE(lastPeer_, peer) << "the old connection was closed";
    EXPECT_EQ(gate_->counters().accepted, 2u);
}

// Silent peers cannot take more than maxWaiting descriptors: the longest waiting are closed,
// so a real peer arriving in a flood still has its round trip to say hello.
TEST_F(ConnectionGateTest, BeyondTheBoundTheLongestWaitingGoFirst) {
    StartGate({/*introduceWithinSeconds=*/300, /*maxWaiting=*/3, /*chanceSeconds=*/0,
               /*hardMaxWaiting=*/3});
    std::vector<std::unique_ptr<RawConnection>> silent;
    for (int i = 0; i < 5; ++i) {
        silent.push_back(std::make_unique<RawConnection>(port_));
        ASSERT_TRUE(silent.back()->connected());
        // One accept a turn, so the order of arrival is known.
        const auto end = Clock::now() + std::chrono::milliseconds(kPatienceMs);
        while (gate_->counters().accepted < uint64_t(i + 1) && Clock::now() < end) Serve(20);
    }
    EXPECT_EQ(gate_->waiting(), 3u);
    EXPECT_EQ(gate_->counters().closedExcess, 2u);
    for (int i = 0; i < 2; ++i) EXPECT_TRUE(silent[size_t(i)]->ClosedWithin(kPatienceMs)) << i;
    for (int i = 2; i < 5; ++i) EXPECT_FALSE(silent[size_t(i)]->ClosedWithin(100)) << i;

    zmq::socket_t dealer = Dealer();
    ASSERT_TRUE(Send(dealer, Hello("late but real"), nullptr));
    ASSERT_EQ(Serve(kPatienceMs, 1), 1);
    const std::string peer = lastPeer_;
    EXPECT_EQ(gate_->counters().introduced, 1u);
    EXPECT_LE(gate_->waiting(), 3u);
    ASSERT_TRUE(Send(dealer, Heartbeat(), nullptr));
    ASSERT_EQ(Serve(kPatienceMs, 1), 1);
    EXPECT_EQ(lastPeer_, peer) << "the real peer's connection was not the one cut";
}

// Newcomers beyond maxWaiting are given their chance to say hello (a burst of real workers)
// unless they reach the hard bound; once the chance has passed, maxWaiting holds again.
TEST_F(ConnectionGateTest, ABurstGetsItsChanceUpToTheHardBound) {
    StartGate({/*introduceWithinSeconds=*/300, /*maxWaiting=*/3, /*chanceSeconds=*/60,
               /*hardMaxWaiting=*/6});
    std::vector<std::unique_ptr<RawConnection>> silent;
    for (int i = 0; i < 8; ++i) {
        silent.push_back(std::make_unique<RawConnection>(port_));
        ASSERT_TRUE(silent.back()->connected());
        const auto end = Clock::now() + std::chrono::milliseconds(kPatienceMs);
        while (gate_->counters().accepted < uint64_t(i + 1) && Clock::now() < end) Serve(20);
        if (i == 4) {
            EXPECT_EQ(gate_->waiting(), 5u) << "young, beyond maxWaiting but below the hard bound";
            EXPECT_EQ(gate_->counters().closedExcess, 0u);
        }
    }
    EXPECT_EQ(gate_->waiting(), 6u);
    EXPECT_EQ(gate_->counters().closedExcess, 2u);
    // A minute on: the chance has passed for all.
    gate_->Update(Clock::now() + std::chrono::seconds(61));
    EXPECT_EQ(gate_->waiting(), 3u);
    EXPECT_EQ(gate_->counters().closedExcess, 5u);
    for (int i = 0; i < 5; ++i) EXPECT_TRUE(silent[size_t(i)]->ClosedWithin(kPatienceMs)) << i;
    for (int i = 5; i < 8; ++i) EXPECT_FALSE(silent[size_t(i)]->ClosedWithin(100)) << i;
}

// A flood of silent connections that come and go reuses descriptors all the time; the gate
// must never cut an introduced peer for a silent one that had its descriptor before.
TEST_F(ConnectionGateTest, ReusedDescriptorsNeverCutAnIntroducedPeer) {
    StartGate({/*introduceWithinSeconds=*/0.2, /*maxWaiting=*/4, /*chanceSeconds=*/0,
               /*hardMaxWaiting=*/4});
    std::vector<zmq::socket_t> workers;
    std::vector<std::string> peers;
    for (int round = 0; round < 6; ++round) {
        {
            // Silent ones arrive and leave; their descriptors go back to the kernel.
            std::vector<std::unique_ptr<RawConnection>> silent;
            for (int i = 0; i < 6; ++i) silent.push_back(std::make_unique<RawConnection>(port_));
            Serve(50);
        }
        workers.push_back(Dealer());
        ASSERT_TRUE(Send(workers.back(), Hello("worker"), nullptr));
        ASSERT_EQ(Serve(kPatienceMs, 1), 1) << "round " << round;
        peers.push_back(lastPeer_);
    }
    Serve(600);  // past the deadline of everything silent
    EXPECT_EQ(gate_->counters().introduced, 6u);
    EXPECT_EQ(gate_->waiting(), 0u);
    for (size_t w = 0; w < workers.size(); ++w) {
        ASSERT_TRUE(Send(workers[w], Heartbeat(), nullptr));
        ASSERT_EQ(Serve(kPatienceMs, 1), 1) << "worker " << w;
        EXPECT_EQ(lastPeer_, peers[w]) << "worker " << w << " was cut and came back";
    }
}

// With CURVE the gate sees connections from their TCP accept: one stuck before its handshake
// and an admitted client that never says hello are closed, an admitted one that says hello
// stays, and a client with no admitted key is refused by libzmq and never heard.
TEST_F(ConnectionGateTest, UnderCurveOnlyAnIntroducedPeerStays) {
    const CurveKeyPair talker = *GenerateCurveKeyPair();
    const CurveKeyPair quiet = *GenerateCurveKeyPair();
    const CurveKeyPair stranger = *GenerateCurveKeyPair();
    StartGate({/*introduceWithinSeconds=*/0.3, /*maxWaiting=*/8}, {&talker, &quiet});
    RawConnection stuck(port_);
    ASSERT_TRUE(stuck.connected());
    zmq::socket_t quietDealer = Dealer(&quiet);
    zmq::socket_t strangerDealer = Dealer(&stranger);
    ASSERT_TRUE(Send(strangerDealer, Hello("stranger"), nullptr));
    zmq::socket_t talkerDealer = Dealer(&talker);
    ASSERT_TRUE(Send(talkerDealer, Hello("talker"), nullptr));

    ASSERT_EQ(Serve(kPatienceMs, 1), 1) << "the admitted peer's hello";
    const std::string peer = lastPeer_;
    ServeWhile([&] {
        EXPECT_TRUE(stuck.ClosedWithin(kPatienceMs));
        std::this_thread::sleep_for(std::chrono::milliseconds(600));  // the quiet one's deadline
    });
    ASSERT_TRUE(Send(talkerDealer, Heartbeat(), nullptr));
    ASSERT_EQ(Serve(kPatienceMs, 1), 1);
    EXPECT_EQ(lastPeer_, peer) << "the introduced connection was cut";
    EXPECT_EQ(gate_->counters().introduced, 1u);
    // The stuck one and the quiet one (which libzmq then reconnects: closed again).
    EXPECT_GE(gate_->counters().closedSilent, 2u);
    EXPECT_GE(authenticator_->refused(), 1u);
}

}  // namespace
}  // namespace rayfarm::net

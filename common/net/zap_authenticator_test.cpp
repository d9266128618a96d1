#include "common/net/zap_authenticator.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <zmq_addon.hpp>

#include "common/net/curve_sockets.h"

namespace rayfarm::net {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

// Long enough for a loaded machine; every wait below is bounded by it.
constexpr milliseconds kPatience(5000);
// How long "nothing arrives" is watched after the server has said the handshake failed.
constexpr milliseconds kQuiet(300);

bool WaitReadable(zmq::socket_t& socket, milliseconds timeout) {
    zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
    return zmq::poll(&item, 1, timeout) > 0;
}

// A CURVE ROUTER on 127.0.0.1 (an ephemeral port) vetted by a ZapAuthenticator over an
// allow-list directory, with a monitor that reports how each handshake ended.
class ZapAuthenticatorTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("rayfarm_zap_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        Expected<std::unique_ptr<ZapAuthenticator>> started =
            ZapAuthenticator::Start(context_, dir_.string());
        ASSERT_TRUE(started.ok()) << started.status().message();
        authenticator_ = std::move(*started);
        router_ = zmq::socket_t(context_, zmq::socket_type::router);
        router_.set(zmq::sockopt::linger, 0);
        MakeCurveServer(router_, serverKeys_);
        const std::string monitorEndpoint = "inproc://zap-test-monitor";
        ASSERT_EQ(zmq_socket_monitor(
                      router_.handle(), monitorEndpoint.c_str(),
                      ZMQ_EVENT_HANDSHAKE_SUCCEEDED | ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL |
                          ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL | ZMQ_EVENT_HANDSHAKE_FAILED_AUTH),
                  0);
        monitor_ = zmq::socket_t(context_, zmq::socket_type::pair);
        monitor_.set(zmq::sockopt::linger, 0);
        monitor_.connect(monitorEndpoint);
        router_.bind("tcp://127.0.0.1:*");
        endpoint_ = router_.get(zmq::sockopt::last_endpoint);
    }
    void TearDown() override {
        if (router_) zmq_socket_monitor(router_.handle(), nullptr, 0);
        monitor_.close();
        router_.close();
        authenticator_.reset();
        fs::remove_all(dir_);
    }

    CurveKeyPair Authorize(const std::string& name) {
        CurveKeyPair pair = *GenerateCurveKeyPair();
        std::ofstream(dir_ / (name + ".pub")) << pair.publicKey.z85() << "\n";
        return pair;
    }

    // A DEALER that connects to the server; CURVE when `clientKeys` is given.
    zmq::socket_t Client(const CurveKeyPair* clientKeys, const CurveKey& serverKey) {
        zmq::socket_t dealer(context_, zmq::socket_type::dealer);
        dealer.set(zmq::sockopt::linger, 0);
        if (clientKeys) MakeCurveClient(dealer, *clientKeys, serverKey);
        dealer.connect(endpoint_);
        return dealer;
    }

    // The next handshake event of the server socket (0 when none came in time).
    uint16_t NextHandshakeEvent() {
        if (!WaitReadable(monitor_, kPatience)) return 0;
        std::vector<zmq::message_t> parts;
        (void)zmq::recv_multipart(monitor_, std::back_inserter(parts));
        uint16_t event = 0;
        if (!parts.empty() && parts[0].size() >= sizeof event) {
            std::memcpy(&event, parts[0].data(), sizeof event);
        }
        return event;
    }

    // Sends from `client` and says whether the server got anything within kQuiet, after
    // the server has reported the handshake as failed.
    void ExpectNothingPasses(zmq::socket_t& client) {
        (void)client.send(zmq::str_buffer("hello"), zmq::send_flags::dontwait);
        EXPECT_FALSE(WaitReadable(router_, kQuiet)) << "the server received a message";
        EXPECT_FALSE(WaitReadable(client, kQuiet)) << "the client received a message";
    }

    // The server receives "hello" from an admitted client, answers, and the client hears it.
    // Returns the name the connection was admitted as.
    std::string ExchangeWith(zmq::socket_t& client) {
        EXPECT_TRUE(client.send(zmq::str_buffer("hello"), zmq::send_flags::none));
        if (!WaitReadable(router_, kPatience)) {
            ADD_FAILURE() << "the server received nothing";
            return "";
        }
        std::vector<zmq::message_t> parts;
        (void)zmq::recv_multipart(router_, std::back_inserter(parts));
        EXPECT_EQ(parts.size(), 2u);
        if (parts.size() != 2) return "";
        EXPECT_EQ(parts[1].to_string(), "hello");
        const std::string name = AuthenticatedName(parts[1]);
        lastKey_ = AuthenticatedKey(parts[1]);
        std::array<zmq::message_t, 2> reply{zmq::message_t(parts[0].data(), parts[0].size()),
                                            zmq::message_t(std::string("welcome"))};
        EXPECT_TRUE(zmq::send_multipart(router_, reply).has_value());
        EXPECT_TRUE(WaitReadable(client, kPatience)) << "the client heard no answer";
        zmq::message_t answer;
        EXPECT_TRUE(client.recv(answer, zmq::recv_flags::dontwait).has_value());
        EXPECT_EQ(answer.to_string(), "welcome");
        return name;
    }

    fs::path dir_;
    zmq::context_t context_;
    CurveKeyPair serverKeys_{*GenerateCurveKeyPair()};
    std::unique_ptr<ZapAuthenticator> authenticator_;
    zmq::socket_t router_, monitor_;
    std::string endpoint_;
    std::string lastKey_;  // AuthenticatedKey of the last message ExchangeWith received
};

TEST_F(ZapAuthenticatorTest, AllowedClientExchangesMessagesAndIsKnownByItsKeysName) {
    const CurveKeyPair alice = Authorize("alice");
    zmq::socket_t client = Client(&alice, serverKeys_.publicKey);
    EXPECT_EQ(ExchangeWith(client), "alice");
    EXPECT_EQ(NextHandshakeEvent(), ZMQ_EVENT_HANDSHAKE_SUCCEEDED);
    EXPECT_EQ(authenticator_->accepted(), 1u);
    EXPECT_EQ(authenticator_->refused(), 0u);
}

// The key travels with the name, so that the broker can check a connection again after its
// handshake; AdmittedNow then says when that key's file is gone.
TEST_F(ZapAuthenticatorTest, AdmittedConnectionCarriesItsKeyAndAdmittedNowSeesItRemoved) {
    const CurveKeyPair alice = Authorize("alice");
    zmq::socket_t client = Client(&alice, serverKeys_.publicKey);
    EXPECT_EQ(ExchangeWith(client), "alice");
    EXPECT_EQ(lastKey_, alice.publicKey.z85());
    std::unordered_map<std::string, std::string> admitted = authenticator_->AdmittedNow();
    ASSERT_EQ(admitted.count(lastKey_), 1u);
    EXPECT_EQ(admitted[lastKey_], "alice");
    fs::remove(dir_ / "alice.pub");
    EXPECT_EQ(authenticator_->AdmittedNow().count(lastKey_), 0u);
}

TEST_F(ZapAuthenticatorTest, UnknownKeyGetsNothing) {
    (void)Authorize("alice");
    const CurveKeyPair stranger = *GenerateCurveKeyPair();
    zmq::socket_t client = Client(&stranger, serverKeys_.publicKey);
    EXPECT_EQ(NextHandshakeEvent(), ZMQ_EVENT_HANDSHAKE_FAILED_AUTH);
    ExpectNothingPasses(client);
    EXPECT_GE(authenticator_->refused(), 1u);
    EXPECT_EQ(authenticator_->accepted(), 0u);
}

TEST_F(ZapAuthenticatorTest, ClientWithAWrongServerKeyGetsNothing) {
    const CurveKeyPair alice = Authorize("alice");
    const CurveKey impostorServer = GenerateCurveKeyPair()->publicKey;
    zmq::socket_t client = Client(&alice, impostorServer);
    EXPECT_EQ(NextHandshakeEvent(), ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL);
    ExpectNothingPasses(client);
    EXPECT_EQ(authenticator_->accepted(), 0u);  // it never got as far as asking
}

TEST_F(ZapAuthenticatorTest, PlaintextPeerOnTheCurvePortGetsNothing) {
    (void)Authorize("alice");
    zmq::socket_t client = Client(nullptr, serverKeys_.publicKey);
    EXPECT_EQ(NextHandshakeEvent(), ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL);
    ExpectNothingPasses(client);
    EXPECT_EQ(authenticator_->accepted(), 0u);
}

TEST_F(ZapAuthenticatorTest, RemovedKeyFileIsRefusedOnTheNextConnection) {
    const CurveKeyPair alice = Authorize("alice");
    {
        zmq::socket_t first = Client(&alice, serverKeys_.publicKey);
        ASSERT_EQ(ExchangeWith(first), "alice");
        ASSERT_EQ(NextHandshakeEvent(), ZMQ_EVENT_HANDSHAKE_SUCCEEDED);
    }
    fs::remove(dir_ / "alice.pub");
    zmq::socket_t second = Client(&alice, serverKeys_.publicKey);
    EXPECT_EQ(NextHandshakeEvent(), ZMQ_EVENT_HANDSHAKE_FAILED_AUTH);
    ExpectNothingPasses(second);
    EXPECT_EQ(authenticator_->accepted(), 1u);
    EXPECT_GE(authenticator_->refused(), 1u);
}

TEST_F(ZapAuthenticatorTest, AddedKeyFileIsAdmittedWithoutARestart) {
    const CurveKeyPair bob = *GenerateCurveKeyPair();
    {
        zmq::socket_t early = Client(&bob, serverKeys_.publicKey);
        ASSERT_EQ(NextHandshakeEvent(), ZMQ_EVENT_HANDSHAKE_FAILED_AUTH);
    }
    std::ofstream(dir_ / "bob.pub") << bob.publicKey.z85() << "\n";
    zmq::socket_t client = Client(&bob, serverKeys_.publicKey);
    EXPECT_EQ(ExchangeWith(client), "bob");
}

// The farm's local ipc:// workers speak plain ZeroMQ on a socket of the same context: a
// socket without a ZAP domain must not be vetted (libzmq asks ZAP about NULL connections
// only when the socket names a domain).
TEST_F(ZapAuthenticatorTest, PlainSocketOfTheSameContextIsNotVetted) {
    zmq::socket_t plainRouter(context_, zmq::socket_type::router);
    plainRouter.set(zmq::sockopt::linger, 0);
    plainRouter.bind("tcp://127.0.0.1:*");
    zmq::socket_t client(context_, zmq::socket_type::dealer);
    client.set(zmq::sockopt::linger, 0);
    client.connect(plainRouter.get(zmq::sockopt::last_endpoint));
    ASSERT_TRUE(client.send(zmq::str_buffer("hello"), zmq::send_flags::none));
    ASSERT_TRUE(WaitReadable(plainRouter, kPatience));
    std::vector<zmq::message_t> parts;
    (void)zmq::recv_multipart(plainRouter, std::back_inserter(parts));
    ASSERT_EQ(parts.size(), 2u);
    EXPECT_EQ(AuthenticatedName(parts[1]), "");
    EXPECT_EQ(AuthenticatedKey(parts[1]), "");
    EXPECT_EQ(authenticator_->accepted() + authenticator_->refused(), 0u);
}

// The second lock: a CURVE server whose context has no ZAP handler admits nobody (libzmq's
// default would admit everyone; MakeCurveServer turns on ZMQ_ZAP_ENFORCE_DOMAIN).
TEST(CurveServerTest, WithoutAnAuthenticatorNobodyIsAdmitted) {
    zmq::context_t context;
    const CurveKeyPair serverKeys = *GenerateCurveKeyPair(), clientKeys = *GenerateCurveKeyPair();
    zmq::socket_t router(context, zmq::socket_type::router);
    router.set(zmq::sockopt::linger, 0);
    MakeCurveServer(router, serverKeys);
    router.bind("tcp://127.0.0.1:*");
    zmq::socket_t client(context, zmq::socket_type::dealer);
    client.set(zmq::sockopt::linger, 0);
    MakeCurveClient(client, clientKeys, serverKeys.publicKey);
    client.connect(router.get(zmq::sockopt::last_endpoint));
    (void)client.send(zmq::str_buffer("hello"), zmq::send_flags::dontwait);
    EXPECT_FALSE(WaitReadable(router, milliseconds(1000)));
}

TEST(ZapAuthenticatorStartTest, MissingAllowListAndASecondHandlerAreErrors) {
    zmq::context_t context;
    const fs::path dir =
        fs::temp_directory_path() / ("rayfarm_zap_start_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    Expected<std::unique_ptr<ZapAuthenticator>> missing =
        ZapAuthenticator::Start(context, (dir / "absent").string());
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.status().message().find("absent"), std::string::npos);
    Expected<std::unique_ptr<ZapAuthenticator>> first = ZapAuthenticator::Start(context, dir);
    ASSERT_TRUE(first.ok()) << first.status().message();
    Expected<std::unique_ptr<ZapAuthenticator>> second = ZapAuthenticator::Start(context, dir);
    ASSERT_FALSE(second.ok());
    EXPECT_NE(second.status().message().find("already"), std::string::npos);
    first->reset();
    fs::remove_all(dir);
}

}  // namespace
}  // namespace rayfarm::net

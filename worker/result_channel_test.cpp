#include "worker/result_channel.h"

#include <gtest/gtest.h>

#include <thread>

namespace rayfarm::worker {
namespace {

bool WaitForAnswer(ResultChannel& channel) {
    zmq::pollitem_t item{channel.socket().handle(), 0, ZMQ_POLLIN, 0};
    return zmq::poll(&item, 1, std::chrono::milliseconds(5000)) > 0;
}

TEST(ResultChannelTest, CarriesAnAnswerAndItsGenerationFromAnotherThread) {
    zmq::context_t context;
    ResultChannel channel(context);
    uint64_t generation = 0;
    zmq::message_t frame;
    EXPECT_FALSE(channel.TryReceive(&generation, &frame));

    proto::Envelope sent;
    sent.mutable_tile_failed()->set_message("cancelled");
    std::thread sender([&] { ResultSender(context, channel).Send(0x1234567890ull, sent); });
    sender.join();

    ASSERT_TRUE(WaitForAnswer(channel));
    ASSERT_TRUE(channel.TryReceive(&generation, &frame));
    EXPECT_EQ(generation, 0x1234567890ull);
    proto::Envelope received;
    ASSERT_TRUE(received.ParseFromArray(frame.data(), int(frame.size())));
    EXPECT_EQ(received.tile_failed().message(), "cancelled");
    EXPECT_FALSE(channel.TryReceive(&generation, &frame));
}

TEST(ResultChannelTest, TwoChannelsInOneProcessStayApart) {
    zmq::context_t context;
    ResultChannel first(context);
    ResultChannel second(context);
    EXPECT_NE(first.address(), second.address());
}

}  // namespace
}  // namespace rayfarm::worker

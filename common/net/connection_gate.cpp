#include "common/net/connection_gate.h"

#include <sys/socket.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <iterator>
#include <utility>
#include <vector>
#include <zmq_addon.hpp>

#include "common/util/sanitizer.h"

namespace rayfarm::net {
namespace {

// Connections accepted and gone: all the gate needs to know.
constexpr int kWatchedEvents = ZMQ_EVENT_ACCEPTED | ZMQ_EVENT_DISCONNECTED | ZMQ_EVENT_CLOSED;
// libzmq drops monitor events beyond the monitor's high-water mark; a flood of connections
// between two turns of the loop must not lose the news of one going (its descriptor would then
// look waiting after reuse).
constexpr int kMonitorQueue = 100000;

std::string MonitorEndpoint() {
    static std::atomic<int> next{0};
    return "inproc://rayfarm-connection-gate-" + std::to_string(next++);
}

// The inode of the socket on `fd`; 0 when `fd` holds no socket (its connection is gone).
ino_t SocketInode(int fd) {
    struct stat file {};
    const util::ForeignDescriptorScope libzmqs;
    if (::fstat(fd, &file) != 0 || !S_ISSOCK(file.st_mode)) return 0;
    return file.st_ino;
}

}  // namespace

ConnectionGate::ConnectionGate(zmq::context_t& context, zmq::socket_t& socket, GateRules rules)
    : socket_(socket), rules_(rules), monitor_(context, zmq::socket_type::pair) {
    const std::string endpoint = MonitorEndpoint();
    if (zmq_socket_monitor(socket_.handle(), endpoint.c_str(), kWatchedEvents) != 0) {
        throw zmq::error_t();
    }
    monitor_.set(zmq::sockopt::linger, 0);
    monitor_.set(zmq::sockopt::rcvhwm, kMonitorQueue);
    monitor_.connect(endpoint);
}

ConnectionGate::~ConnectionGate() {
    if (socket_.handle() != nullptr) zmq_socket_monitor(socket_.handle(), nullptr, 0);
}

void ConnectionGate::Update(Clock::time_point now) {
    ReadEvents(now);
    for (auto it = waiting_.begin(); it != waiting_.end();) {
        if (SecondsBetween(it->second.since, now) <= rules_.introduceWithinSeconds) {
            ++it;
            continue;
        }
        const int fd = it->first;
        const Newcomer newcomer = it->second;
        it = waiting_.erase(it);
        if (Close(fd, newcomer)) ++counters_.closedSilent;
    }
    // Only now, with every event of the batch read: a descriptor reported gone later in the
    // batch must not be taken for one still waiting.
    CloseLongestWaiting(rules_.maxWaiting, rules_.chanceSeconds, now);
    CloseLongestWaiting(rules_.hardMaxWaiting, 0, now);
}

void ConnectionGate::ReadEvents(Clock::time_point now) {
    std::vector<zmq::message_t> parts;
    while (true) {
        parts.clear();
        zmq::recv_result_t got;
        try {
            got =
                zmq::recv_multipart(monitor_, std::back_inserter(parts), zmq::recv_flags::dontwait);
        } catch (const zmq::error_t&) {
            return;
        }
        if (!got) return;
        // Frame 1: a 16-bit event and a 32-bit value (the descriptor); frame 2: the endpoint.
        if (parts.empty() || parts[0].size() < 6) continue;
        uint16_t event = 0;
        int32_t fd = -1;
        std::memcpy(&event, parts[0].data(), sizeof event);
        std::memcpy(&fd, static_cast<const char*>(parts[0].data()) + 2, sizeof fd);
        closed_.erase(fd);  // gone, or reused by a new connection: not ours to ignore any more
        peers_.erase(fd);
        if (event == ZMQ_EVENT_ACCEPTED) {
            ++counters_.accepted;
            waiting_[fd] = Newcomer{now, arrivals_++, SocketInode(fd)};
        } else {
            waiting_.erase(fd);
        }
    }
}

// Those that have had the longest to say hello go: silent peers that hold their slots are the
// likeliest hostile, and a real worker arriving in a flood still gets its round trip.
void ConnectionGate::CloseLongestWaiting(size_t bound, double minimumAge, Clock::time_point now) {
    std::vector<std::pair<uint64_t, int>> old;  // (arrival, fd), of those older than minimumAge
    for (const auto& [fd, newcomer] : waiting_) {
        if (SecondsBetween(newcomer.since, now) >= minimumAge)
            old.emplace_back(newcomer.arrival, fd);
    }
    if (old.size() <= bound) return;
    std::sort(old.begin(), old.end());
    for (size_t i = 0; i < old.size() - bound; ++i) {
        const auto it = waiting_.find(old[i].second);
        const Newcomer newcomer = it->second;
        waiting_.erase(it);
        if (Close(old[i].second, newcomer)) ++counters_.closedExcess;
    }
}

void ConnectionGate::Introduced(int fd, Clock::time_point now) {
    if (fd < 0) return;
    // The hello may have overtaken the news of its connection: read the news first.
    ReadEvents(now);
    if (closed_.count(fd) > 0) return;
    const auto it = waiting_.find(fd);
    if (it == waiting_.end()) return;
    peers_.insert_or_assign(fd, it->second);
    waiting_.erase(it);
    ++counters_.introduced;
}

void ConnectionGate::HangUp(int fd, Clock::time_point now) {
    if (fd < 0) return;
    ReadEvents(now);  // it may be gone already, its descriptor another connection's
    const auto it = peers_.find(fd);
    if (it == peers_.end()) return;
    const Newcomer peer = it->second;
    peers_.erase(it);
    if (Close(fd, peer)) ++counters_.hungUp;
}

bool ConnectionGate::Closed(int fd, Clock::time_point now) {
    if (fd < 0 || closed_.count(fd) == 0) return false;
    // Our descriptor may have gone and come back with a new connection since.
    ReadEvents(now);
    return closed_.count(fd) > 0;
}

bool ConnectionGate::Close(int fd, const Newcomer& newcomer) {
    const ino_t inode = SocketInode(fd);
    if (inode == 0 || inode != newcomer.inode) return false;  // gone: its news is on the way
    closed_.insert(fd);
    const util::ForeignDescriptorScope libzmqs;
    ::shutdown(fd, SHUT_RDWR);
    return true;
}

}  // namespace rayfarm::net

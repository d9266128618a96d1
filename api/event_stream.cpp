#include "api/event_stream.h"

#include <charconv>

#include "api/job_json.h"
#include "api/json_body.h"

namespace rayfarm::api {
namespace {

constexpr size_t kEventsPerWrite = 256;

// An event's kind comes from the loop; a newline in it would end the field, so only [a-z_]
// passes (anything else is sent as "message", EventSource's default).
std::string SafeKind(std::string_view kind) {
    if (kind.empty() || kind.size() > 32) return "message";
    for (char c : kind) {
        if (!((c >= 'a' && c <= 'z') || c == '_')) return "message";
    }
    return std::string(kind);
}

}  // namespace

std::string FormatEvent(const service::FarmEvent& event) {
    // DumpJson escapes control bytes, so the data is one line; bad UTF-8 is replaced, not thrown.
    return "id: " + std::to_string(event.sequence) + "\nevent: " + SafeKind(event.kind) +
           "\ndata: " + DumpJson(EventToJson(event)) + "\n\n";
}

std::string FormatResync(uint64_t after) {
    return "event: resync\ndata: {\"after\":" + std::to_string(after) + "}\n\n";
}

std::optional<uint64_t> ParseEventNumber(std::string_view text) {
    uint64_t value = 0;
    const char* end = text.data() + text.size();
    auto [ptr, ec] = std::from_chars(text.data(), end, value);
    if (text.empty() || ec != std::errc() || ptr != end) return std::nullopt;
    return value;
}

EventStream::EventStream(const service::FarmStatusBoard& board, uint64_t after)
    : board_(board), after_(after), lastWrite_(std::chrono::steady_clock::now()) {}

bool EventStream::WriteNext(const std::function<bool(std::string_view)>& write,
                            std::chrono::milliseconds wait) {
    service::EventBatch batch = board_.EventsAfter(after_, kEventsPerWrite, wait);
    if (batch.closed) return false;
    std::string text;
    if (batch.missed) text += FormatResync(after_);
    for (const service::FarmEvent& event : batch.events) {
        text += FormatEvent(event);
        after_ = event.sequence;
    }
    const auto now = std::chrono::steady_clock::now();
    if (text.empty() && now - lastWrite_ >= std::chrono::seconds(kKeepAliveSeconds)) {
        text = kKeepAliveComment;
    }
    if (text.empty()) return true;
    lastWrite_ = now;
    return write(text);
}

bool StreamSlots::TryTake() {
    int open = open_.load();
    while (open < limit_) {
        if (open_.compare_exchange_weak(open, open + 1)) return true;
    }
    return false;
}

void StreamSlots::Give() { open_.fetch_sub(1); }

}  // namespace rayfarm::api

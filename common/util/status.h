#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

#include "common/util/check.h"

namespace rayfarm {

// The outcome of an operation that can fail for expected reasons (bad files, bad input,
// bad messages). The message is meant for a person and should name where the problem is.
class [[nodiscard]] Status {
public:
    Status() = default;
    static Status Ok() { return Status(); }
    static Status Error(std::string message) { return Status(std::move(message)); }

    bool ok() const { return !message_.has_value(); }
    const std::string& message() const {
        static const std::string kEmpty;
        return message_ ? *message_ : kEmpty;
    }

private:
    explicit Status(std::string message) : message_(std::move(message)) {}
    std::optional<std::string> message_;
};

// A value or the Status explaining why there is none.
template <typename T>
class [[nodiscard]] Expected {
public:
    Expected(T value) : state_(std::move(value)) {}        // NOLINT: implicit by design
    Expected(Status status) : state_(std::move(status)) {  // NOLINT: implicit by design
        RAYFARM_CHECK(!std::get<Status>(state_).ok());
    }

    bool ok() const { return std::holds_alternative<T>(state_); }
    explicit operator bool() const { return ok(); }
    const Status& status() const {
        static const Status kOk;
        return ok() ? kOk : std::get<Status>(state_);
    }
    T& value() {
        RAYFARM_CHECK(ok());
        return std::get<T>(state_);
    }
    const T& value() const {
        RAYFARM_CHECK(ok());
        return std::get<T>(state_);
    }
    T& operator*() { return value(); }
    const T& operator*() const { return value(); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }

private:
    std::variant<T, Status> state_;
};

}  // namespace rayfarm

// Returns the Status of `expr` from the enclosing function when it is an error.
#define RAYFARM_RETURN_IF_ERROR(expr)       \
    do {                                    \
        ::rayfarm::Status status_ = (expr); \
        if (!status_.ok()) return status_;  \
    } while (false)

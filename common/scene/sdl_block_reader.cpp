#include <cctype>
#include <cmath>

#include "common/scene/sdl_file_parser.h"
#include "common/scene/suggest.h"

namespace rayfarm::scene::sdl {

Status FileParser::Unexpected(const Token& got, const std::string& what) {
    return ErrorAt(got.loc, "expected " + what + ", got " + DescribeToken(got));
}

Status FileParser::ReadNumber(const std::string& what, Token& out) {
    const Token& token = Next();
    if (token.kind == TokenKind::kNumber) {
        out = token;
        return Status::Ok();
    }
    if (token.kind == TokenKind::kIdentifier) {
        std::string lower;
        for (char c : token.text)
            lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        if (lower == "nan" || lower == "inf" || lower == "infinity") {
            return Unexpected(token, "a finite number");
        }
    }
    return Unexpected(token, what);
}

Status FileParser::ParseBlock(const Token& keyword, std::span<const ParamSpec> specs, Params& out) {
    const std::string& block = keyword.text;
    const Token& open = Next();
    if (open.kind != TokenKind::kOpenBrace) return Unexpected(open, "'{' after " + block);
    std::vector<std::string> names;
    for (const ParamSpec& spec : specs) names.emplace_back(spec.name);
    for (;;) {
        const Token& key = Next();
        if (key.kind == TokenKind::kCloseBrace) break;
        if (key.kind == TokenKind::kEnd) {
            return Unexpected(key, "'}' to close the " + block + " opened at " + LocText(open.loc));
        }
        // A '}' forgotten in the middle of a file shows up at the next block's '{' or
        // keyword; name the block that is still open, and where it opened.
        const std::string unclosed =
            ": the " + block + " opened at " + LocText(open.loc) + " is missing its '}'";
        if (key.kind == TokenKind::kOpenBrace) {
            return ErrorAt(key.loc, "unexpected '{' inside a " + block + unclosed);
        }
        if (key.kind != TokenKind::kIdentifier) {
            return Unexpected(key, "a parameter name of " + block + " or '}'");
        }
        const ParamSpec* spec = nullptr;
        for (const ParamSpec& s : specs) {
            if (key.text == s.name) spec = &s;
        }
        if (spec == nullptr && IsTopLevelKeyword(key.text)) {
            return ErrorAt(key.loc, "'" + key.text + "' begins a statement, not a parameter of " +
                                        block + unclosed);
        }
        if (spec == nullptr) {
            return ErrorAt(key.loc, "unknown parameter '" + key.text + "' in " + block +
                                        DidYouMean(key.text, names));
        }
        if (const ParamValue* first = out.Find(key.text)) {
            return ErrorAt(key.loc, "duplicate parameter '" + key.text + "' in " + block +
                                        " (first given at " + LocText(first->keyLoc) + ")");
        }
        ParamValue value;
        value.keyLoc = key.loc;
        RAYFARM_RETURN_IF_ERROR(ParseValue(*spec, value));
        out.values().emplace(key.text, std::move(value));
    }
    for (const ParamSpec& spec : specs) {
        if (spec.required && !out.Has(spec.name)) {
            return ErrorAt(keyword.loc,
                           "missing parameter '" + std::string(spec.name) + "' in " + block);
        }
    }
    return Status::Ok();
}

Status FileParser::ParseValue(const ParamSpec& spec, ParamValue& value) {
    const std::string name = std::string("'") + spec.name + "'";
    Token token;
    switch (spec.type) {
        case ParamType::kNumbers:
            for (int i = 0; i < spec.count; ++i) {
                const std::string what = spec.count == 1
                                             ? "a number for " + name
                                             : "number " + std::to_string(i + 1) + " of " +
                                                   std::to_string(spec.count) + " for " + name;
                RAYFARM_RETURN_IF_ERROR(ReadNumber(what, token));
                value.values.push_back(token);
            }
            return Status::Ok();
        case ParamType::kOneOrThree:
            RAYFARM_RETURN_IF_ERROR(ReadNumber("a number for " + name, token));
            value.values.push_back(token);
            // A second number means the RGB (or XYZ) form: then a third must follow.
            if (Peek().kind != TokenKind::kNumber) return Status::Ok();
            for (int i = 2; i <= 3; ++i) {
                RAYFARM_RETURN_IF_ERROR(
                    ReadNumber("number " + std::to_string(i) + " of 3 for " + name, token));
                value.values.push_back(token);
            }
            return Status::Ok();
        case ParamType::kInteger: {
            RAYFARM_RETURN_IF_ERROR(ReadNumber("an integer for " + name, token));
            const double v = token.number;
            if (v != std::floor(v) || std::abs(v) > 2e9) {
                return Unexpected(token, "an integer for " + name);
            }
            value.values.push_back(token);
            return Status::Ok();
        }
        case ParamType::kBool: {
            const Token& t = Next();
            if (t.kind != TokenKind::kIdentifier || (t.text != "true" && t.text != "false")) {
                return Unexpected(t, "true or false for " + name);
            }
            value.values.push_back(t);
            return Status::Ok();
        }
        case ParamType::kString: {
            const Token& t = Next();
            if (t.kind != TokenKind::kString) {
                return Unexpected(t, "a quoted file name for " + name);
            }
            if (t.text.empty()) return ErrorAt(t.loc, "empty file name for " + name);
            value.values.push_back(t);
            return Status::Ok();
        }
        case ParamType::kName: {
            const Token& t = Next();
            if (t.kind != TokenKind::kIdentifier) return Unexpected(t, "a name for " + name);
            value.values.push_back(t);
            return Status::Ok();
        }
    }
    return Status::Ok();
}

}  // namespace rayfarm::scene::sdl

#pragma once

// The parameters of an SDL block: what a block accepts (ParamSpec), what the file gave
// (ParamValue, Params), and the value checks, each pointing at the exact value it rejects.

#include <map>
#include <string>
#include <vector>

#include "common/geometry/vec.h"
#include "common/scene/file_loc.h"
#include "common/scene/sdl_tokenizer.h"
#include "common/util/check.h"
#include "common/util/status.h"

namespace rayfarm::scene::sdl {

// "file:line:column", as messages quote an earlier definition.
std::string LocText(const FileLoc& loc);

// Shortest round-trip text of a value for messages ("-1", "0.5").
std::string NumberText(double value);

enum class ParamType {
    kNumbers,     // exactly `count` numbers
    kOneOrThree,  // one number (grey / uniform) or three
    kInteger,
    kBool,    // true | false
    kString,  // a quoted file name
    kName,    // an identifier (material name, enumeration value)
};

struct ParamSpec {
    const char* name;
    ParamType type;
    int count = 1;  // for kNumbers
    bool required = false;
};

// A parameter as written: the key's location and the value tokens, so every check can point
// at the exact value it rejects.
struct ParamValue {
    FileLoc keyLoc;
    std::vector<Token> values;

    const FileLoc& loc(size_t i = 0) const { return values[i].loc; }
    double number(size_t i = 0) const { return values[i].number; }
    const std::string& text() const { return values[0].text; }
    Vec3d vec3() const {
        if (values.size() == 1) return Vec3d(values[0].number);
        return Vec3d(values[0].number, values[1].number, values[2].number);
    }
    Vec2d vec2() const { return Vec2d(values[0].number, values[1].number); }
    bool boolean() const { return values[0].text == "true"; }
};

class Params {
public:
    const ParamValue* Find(const std::string& name) const {
        auto it = values_.find(name);
        return it == values_.end() ? nullptr : &it->second;
    }
    bool Has(const std::string& name) const { return Find(name) != nullptr; }
    // A parameter ParseBlock has checked is present (ParamSpec::required).
    const ParamValue& Required(const std::string& name) const {
        const ParamValue* value = Find(name);
        RAYFARM_CHECK(value != nullptr);
        return *value;
    }
    std::map<std::string, ParamValue>& values() { return values_; }

private:
    std::map<std::string, ParamValue> values_;
};

// Each number of `v` within the interval from `low` to `high`, either end open or closed; the
// message names `what` and the interval. CheckAtLeast and CheckAbove pass a missing value.
Status CheckRange(const ParamValue& v, const std::string& what, double low, bool lowOpen,
                  double high, bool highOpen);
Status CheckAtLeast(const ParamValue* v, const std::string& what, double low);
Status CheckAbove(const ParamValue* v, const std::string& what, double low);
// `v` as a vector in `out`, refused if zero-length.
Status CheckNonZeroVector(const ParamValue& v, const std::string& what, Vec3d& out);

}  // namespace rayfarm::scene::sdl

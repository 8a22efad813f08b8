#include "scene_json.h"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include <volren/core/error.h>

#include "io_common.h"

namespace volren::scene_json {

using nlohmann::json;

namespace {
// Errors are one line: control characters from the document (a "\n" or "\u0000" inside a JSON string; a NUL
// would also cut the message short) or from a --set argument are escaped by the loaders' one_line.
using io::one_line;

std::string describe(double v) {
    std::ostringstream out;
    out << std::setprecision(12) << v;
    return out.str();
}
}  // namespace

std::string Reader::join(std::string_view key) const {
    if (prefix_.empty()) return std::string(key);
    if (key.empty()) return prefix_;
    return prefix_ + "." + std::string(key);
}

void Reader::fail(std::string_view key, const std::string& problem) const {
    const std::string where = join(key);
    throw Error(one_line(file_ + ": " + (where.empty() ? std::string("scene") : where) + ": " + problem));
}

void Reader::require_object(const json& value) const {
    if (!value.is_object()) fail("", "must be an object");
}

void Reader::check_keys(const json& object, std::initializer_list<std::string_view> allowed) const {
    for (const auto& [key, value] : object.items()) {
        bool known = false;
        for (std::string_view name : allowed)
            known = known || key == name;
        if (!known) {
            std::string list;
            for (std::string_view name : allowed)
                list += (list.empty() ? "" : ", ") + std::string(name);
            fail(key, "unknown key (expected one of: " + list + ")");
        }
    }
}

std::string Reader::string(const json& object, std::string_view key, std::string_view fallback) const {
    const auto it = object.find(key);
    if (it == object.end()) return std::string(fallback);
    if (!it->is_string()) fail(key, "must be a string");
    return it->get<std::string>();
}

double Reader::number(const json& object, std::string_view key, double fallback, double lo, double hi,
                      bool lo_inclusive, bool hi_inclusive) const {
    const auto it = object.find(key);
    if (it == object.end()) return fallback;
    if (!it->is_number()) fail(key, "must be a number");
    const double v = it->get<double>();
    const bool above = lo_inclusive ? v >= lo : v > lo;
    const bool below = hi_inclusive ? v <= hi : v < hi;
    if (!std::isfinite(v) || !above || !below)
        fail(key, describe(v) + " is out of range " + (lo_inclusive ? "[" : "(") + describe(lo) + ", " + describe(hi) +
                      (hi_inclusive ? "]" : ")"));
    return v;
}

bool Reader::boolean(const json& object, std::string_view key, bool fallback) const {
    const auto it = object.find(key);
    if (it == object.end()) return fallback;
    if (!it->is_boolean()) fail(key, "must be true or false");
    return it->get<bool>();
}

int Reader::integer(const json& object, std::string_view key, int fallback, int lo, int hi) const {
    const auto it = object.find(key);
    if (it == object.end()) return fallback;
    if (!it->is_number()) fail(key, "must be an integer");
    const double v = it->get<double>();
    if (v != std::floor(v)) fail(key, "must be an integer, got " + describe(v));
    if (v < lo || v > hi) fail(key, describe(v) + " is out of range [" + describe(lo) + ", " + describe(hi) + "]");
    return static_cast<int>(v);
}

glm::dvec3 Reader::vec3(const json& object, std::string_view key, glm::dvec3 fallback) const {
    const auto it = object.find(key);
    if (it == object.end()) return fallback;
    if (!it->is_array() || it->size() != 3) fail(key, "must be an array of 3 numbers");
    glm::dvec3 v;
    for (int n = 0; n < 3; ++n) {
        if (!(*it)[n].is_number()) fail(key, "must be an array of 3 numbers");
        v[n] = (*it)[n].get<double>();
        if (!std::isfinite(v[n])) fail(key, "must be finite");
    }
    return v;
}

glm::dvec3 Reader::positive_vec3(const json& object, std::string_view key, glm::dvec3 fallback) const {
    const glm::dvec3 v = vec3(object, key, fallback);
    for (int n = 0; n < 3; ++n)
        if (!(v[n] > 0.0)) fail(key, "every component must be positive, got " + describe(v[n]));
    return v;
}

glm::dvec3 Reader::unit_vec3(const json& object, std::string_view key, glm::dvec3 fallback) const {
    const glm::dvec3 v = vec3(object, key, fallback);
    for (int n = 0; n < 3; ++n)
        if (v[n] < 0.0 || v[n] > 1.0) fail(key, "every component must be in [0, 1], got " + describe(v[n]));
    return v;
}

glm::ivec3 Reader::dims(const json& object, std::string_view key, std::optional<glm::ivec3> fallback) const {
    const auto it = object.find(key);
    if (it == object.end()) {
        if (!fallback) fail(key, "is required");
        return *fallback;
    }
    if (!it->is_array() || it->size() != 3) fail(key, "must be an array of 3 positive integers");
    glm::ivec3 dims;
    for (int n = 0; n < 3; ++n) {
        const json& component = (*it)[n];
        if (!component.is_number()) fail(key, "must be an array of 3 positive integers");
        const double v = component.get<double>();
        if (v != std::floor(v) || v < 1 || v > 1e9) fail(key, "must be positive integers, got " + describe(v));
        dims[n] = static_cast<int>(v);
    }
    return dims;
}

void apply_override(json& document, const std::string& assignment, const std::string& file) {
    const auto equals = assignment.find('=');
    if (equals == std::string::npos || equals == 0)
        throw Error(one_line(file + ": --set '" + assignment + "': expected key.path=value"));
    const std::string path = assignment.substr(0, equals);
    const std::string text = assignment.substr(equals + 1);
    json value = json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (value.is_discarded()) value = text;  // a bare word such as sobel or perspective

    json* node = &document;
    std::size_t start = 0;
    while (true) {
        const auto dot = path.find('.', start);
        const std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        if (part.empty()) throw Error(one_line(file + ": --set '" + assignment + "': empty key in the path"));
        if (node->is_array()) {
            std::size_t index = 0;
            if (part.empty() || part.find_first_not_of("0123456789") != std::string::npos)
                throw Error(one_line(file + ": --set '" + assignment + "': '" + part + "' is not an array index"));
            try {
                std::size_t used = 0;
                index = std::stoul(part, &used);
                if (used != part.size()) throw std::invalid_argument(part);
            } catch (const std::exception&) {
                throw Error(one_line(file + ": --set '" + assignment + "': '" + part + "' is not an array index"));
            }
            if (index >= node->size())
                throw Error(
                    one_line(file + ": --set '" + assignment + "': index " + part + " is past the end of the array"));
            node = &(*node)[index];
        } else {
            // A key that holds a non-object (e.g. "shading": "none") becomes an object when a sub-key is set.
            if (!node->is_object()) *node = json::object();
            node = &(*node)[part];
        }
        if (dot == std::string::npos) break;
        start = dot + 1;
    }
    *node = value;
}

}  // namespace volren::scene_json

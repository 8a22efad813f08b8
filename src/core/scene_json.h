#pragma once
// Internal: strict reading of scene JSON, every error naming the file and the key path.

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

namespace volren::scene_json {

class Reader {
public:
    Reader(std::string file, std::string prefix) : file_(std::move(file)), prefix_(std::move(prefix)) {}

    /// A reader for the member `key` of the current object: errors then name "prefix.key".
    Reader child(std::string_view key) const { return Reader(file_, join(key)); }

    [[noreturn]] void fail(std::string_view key, const std::string& problem) const;
    void require_object(const nlohmann::json& value) const;
    /// Fails naming the first key of object that is not in allowed.
    void check_keys(const nlohmann::json& object, std::initializer_list<std::string_view> allowed) const;

    std::string string(const nlohmann::json& object, std::string_view key, std::string_view fallback) const;
    /// A finite number in [lo, hi]; each bound inclusive or exclusive.
    double number(const nlohmann::json& object, std::string_view key, double fallback, double lo, double hi,
                  bool lo_inclusive = true, bool hi_inclusive = true) const;
    bool boolean(const nlohmann::json& object, std::string_view key, bool fallback) const;
    int integer(const nlohmann::json& object, std::string_view key, int fallback, int lo, int hi) const;
    glm::dvec3 vec3(const nlohmann::json& object, std::string_view key, glm::dvec3 fallback) const;
    glm::dvec3 positive_vec3(const nlohmann::json& object, std::string_view key, glm::dvec3 fallback) const;
    glm::dvec3 unit_vec3(const nlohmann::json& object, std::string_view key, glm::dvec3 fallback) const;
    /// Three positive integers; required when fallback is nullopt.
    glm::ivec3 dims(const nlohmann::json& object, std::string_view key, std::optional<glm::ivec3> fallback) const;

private:
    std::string join(std::string_view key) const;
    std::string file_;
    std::string prefix_;
};

/// Applies "key.path=value" to document: value parsed as JSON, or taken as a string when it is not JSON.
/// Numeric path parts index arrays. Throws volren::Error naming the assignment when the path cannot be set.
void apply_override(nlohmann::json& document, const std::string& assignment, const std::string& file);

}  // namespace volren::scene_json

#include "viewer_script.h"

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <volren/core/error.h>

namespace volren::viewer {

namespace {

using nlohmann::json;

struct ActionReader {
    const json& object;
    std::string where;

    [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
        throw Error(where + (key.empty() ? "" : "." + key) + ": " + problem);
    }
    void keys(std::initializer_list<const char*> allowed) const {
        for (const auto& [key, value] : object.items()) {
            bool known = key == "action" || key == "at";
            for (const char* name : allowed)
                known = known || key == name;
            if (!known) fail(key, "unknown key for action '" + object["action"].get<std::string>() + "'");
        }
    }
    double number(const char* key, std::optional<double> fallback = std::nullopt) const {
        if (!object.contains(key)) {
            if (!fallback) fail(key, "is required");
            return *fallback;
        }
        if (!object[key].is_number()) fail(key, "must be a number");
        return object[key].get<double>();
    }
    std::optional<double> optional_number(const char* key) const {
        if (!object.contains(key)) return std::nullopt;
        return number(key);
    }
    std::string string(const char* key, bool required = true) const {
        if (!object.contains(key)) {
            if (required) fail(key, "is required");
            return "";
        }
        if (!object[key].is_string()) fail(key, "must be a string");
        return object[key].get<std::string>();
    }
    glm::dvec2 point(const char* key) const {
        if (!object.contains(key)) fail(key, "is required");
        const json& v = object[key];
        if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) fail(key, "must be [x, y]");
        return {v[0].get<double>(), v[1].get<double>()};
    }
    int button() const {
        const std::string name = string("button");
        if (name == "left") return 0;
        if (name == "right") return 1;
        if (name == "middle") return 2;
        fail("button", "must be \"left\", \"right\" or \"middle\"");
    }
    bool flag(const char* key) const {
        if (!object.contains(key)) return false;
        if (!object[key].is_boolean()) fail(key, "must be true or false");
        return object[key].get<bool>();
    }
    std::optional<glm::dvec3> rgb() const {
        if (!object.contains("rgb")) return std::nullopt;
        const json& v = object["rgb"];
        if (!v.is_array() || v.size() != 3) fail("rgb", "must be [r, g, b]");
        glm::dvec3 c;
        for (int n = 0; n < 3; ++n) {
            if (!v[n].is_number() || v[n].get<double>() < 0 || v[n].get<double>() > 1) fail("rgb", "must be in [0, 1]");
            c[n] = v[n].get<double>();
        }
        return c;
    }
};

}  // namespace

std::vector<ScriptAction> read_script(const std::filesystem::path& path) {
    std::ifstream file(path, std::ios::binary);
    if (!file) throw Error(path.string() + ": cannot open script file");
    std::stringstream text;
    text << file.rdbuf();
    json document;
    try {
        document = json::parse(text.str(), nullptr, true, /*ignore_comments=*/true);
    } catch (const json::exception& e) {
        throw Error(path.string() + ": invalid JSON: " + e.what());
    }
    if (!document.is_array()) throw Error(path.string() + ": a script is a JSON array of actions");
    std::vector<ScriptAction> actions;
    for (std::size_t n = 0; n < document.size(); ++n) {
        const ActionReader r{document[n], path.string() + ": [" + std::to_string(n) + "]"};
        if (!r.object.is_object()) r.fail("", "must be an object");
        ScriptAction a;
        a.action = r.string("action");
        if (r.object.contains("at")) {
            a.at = r.number("at");
            if (*a.at < 0) r.fail("at", "must not be negative");
        }
        const std::string& name = a.action;
        if (name == "orbit") {
            r.keys({"azimuth", "elevation"});
            a.a = r.number("azimuth", 0.0);
            a.b = r.number("elevation", 0.0);
        } else if (name == "zoom") {
            r.keys({"factor"});
            a.a = r.number("factor");
            if (!(a.a > 0)) r.fail("factor", "must be positive");
        } else if (name == "pan") {
            r.keys({"right", "up"});
            a.a = r.number("right", 0.0);
            a.b = r.number("up", 0.0);
        } else if (name == "wait") {
            r.keys({"seconds"});
            a.a = r.number("seconds");
        } else if (name == "set_tf_point" || name == "add_tf_point" || name == "delete_tf_point") {
            if (name == "delete_tf_point") r.keys({"index"});
            else if (name == "add_tf_point") r.keys({"value", "rgb", "alpha"});
            else r.keys({"index", "value", "rgb", "alpha"});
            if (name != "add_tf_point") a.index = int(r.number("index"));
            a.value = name == "add_tf_point" ? std::optional<double>(r.number("value")) : r.optional_number("value");
            a.alpha = r.optional_number("alpha");
            if (a.alpha && (*a.alpha < 0 || *a.alpha > 1)) r.fail("alpha", "must be in [0, 1]");
            a.rgb = r.rgb();
        } else if (name == "renderer" || name == "classification") {
            r.keys({"name"});
            a.text = r.string("name");
        } else if (name == "shading" || name == "help") {
            r.keys({"on"});
            if (!r.object.contains("on") || !r.object["on"].is_boolean()) r.fail("on", "is required (true or false)");
            a.on = r.object["on"].get<bool>();
        } else if (name == "set") {
            r.keys({"key", "value"});
            a.text = r.string("key");
            if (!r.object.contains("value")) r.fail("value", "is required");
            a.json_value = r.object["value"].dump();
        } else if (name == "load_scene" || name == "screenshot" || name == "screenshot_window" ||
                   name == "save_scene") {
            r.keys({"path"});
            a.text = r.string("path");
        } else if (name == "import_preset" || name == "export_preset") {
            r.keys({"path", "name"});
            a.text = r.string("path");
            a.name = r.string("name", false);
        } else if (name == "resize") {
            r.keys({"width", "height"});
            a.width = int(r.number("width"));
            a.height = int(r.number("height"));
            if (a.width < 64 || a.height < 64 || a.width > 8192 || a.height > 8192)
                r.fail("width", "the window must be 64..8192 units on each side");
        } else if (name == "drag") {
            r.keys({"button", "from", "to", "frames", "shift"});
            a.button = r.button();
            a.from = r.point("from");
            a.to = r.point("to");
            a.frames = int(r.number("frames", 10.0));
            if (a.frames < 1 || a.frames > 1000) r.fail("frames", "must be 1..1000");
            a.shift = r.flag("shift");
        } else if (name == "click") {
            r.keys({"button", "position", "double"});
            a.button = r.button();
            a.from = r.point("position");
            a.double_click = r.flag("double");
        } else if (name == "key") {
            r.keys({"key", "ctrl", "shift"});
            const std::string key = r.string("key");
            // GLFW's key codes: letters are their upper-case ASCII codes.
            if (key.size() == 1 && key[0] >= 'A' && key[0] <= 'Z') a.key = key[0];
            else if (key == "Tab") a.key = 258;     // GLFW_KEY_TAB
            else if (key == "Escape") a.key = 256;  // GLFW_KEY_ESCAPE
            else if (key == "F1") a.key = 290;      // GLFW_KEY_F1
            else r.fail("key", "must be A..Z, Tab, Escape or F1");
            a.ctrl = r.flag("ctrl");
            a.shift = r.flag("shift");
        } else if (name == "expect_error") {
            r.keys({"contains"});
            a.text = r.string("contains");
        } else if (name == "reset_view" || name == "quit") {
            r.keys({});
        } else {
            r.fail("action", "unknown action '" + name + "'");
        }
        actions.push_back(std::move(a));
    }
    return actions;
}

}  // namespace volren::viewer

#pragma once
// The viewer's mouse and key bindings: one table, printed by `volren view --help` and shown in the help panel.

#include <span>
#include <string>

namespace volren::viewer {

struct Binding {
    const char* input;   ///< "Left drag", "R", ...
    const char* action;  ///< what it does
};

std::span<const Binding> bindings();

/// The table as aligned text lines, for --help.
std::string bindings_text();

}  // namespace volren::viewer
